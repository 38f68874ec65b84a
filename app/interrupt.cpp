#include "app/interrupt.hpp"

#include <csignal>

namespace talus::app {

namespace {
volatile std::sig_atomic_t received = 0;

extern "C" void on_signal(int signal) { received = signal; }

struct sigaction previous_int {}, previous_term {};

void install(int signal, struct sigaction& previous) {
  struct sigaction action {};
  action.sa_handler = on_signal;
  sigemptyset(&action.sa_mask);
  action.sa_flags = SA_RESETHAND;  // the second signal takes the default action: the process ends
  sigaction(signal, &action, &previous);
}
}  // namespace

InterruptGuard::InterruptGuard() {
  received = 0;
  install(SIGINT, previous_int);
  install(SIGTERM, previous_term);
}

InterruptGuard::~InterruptGuard() {
  sigaction(SIGINT, &previous_int, nullptr);
  sigaction(SIGTERM, &previous_term, nullptr);
}

int InterruptGuard::signal_received() { return received; }

const char* InterruptGuard::name(int signal) {
  return signal == SIGINT ? "SIGINT" : signal == SIGTERM ? "SIGTERM" : "a signal";
}

}  // namespace talus::app
