#include "app/interrupt.hpp"

#include <atomic>
#include <csignal>

#include "dem/rve.hpp"

namespace talus::app {

namespace {
// Lock-free, so the handler may store into it; the RVE substep loop reads it
// (dem::RveWorkspace::cancel), so even one long advance() ends within a substep.
std::atomic<int> received{0};
static_assert(std::atomic<int>::is_always_lock_free);

extern "C" void on_signal(int signal) { received.store(signal); }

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
  dem::Rve::workspace().cancel = &received;
}

InterruptGuard::~InterruptGuard() {
  dem::Rve::workspace().cancel = nullptr;
  sigaction(SIGINT, &previous_int, nullptr);
  sigaction(SIGTERM, &previous_term, nullptr);
}

int InterruptGuard::signal_received() { return received.load(); }

const char* InterruptGuard::name(int signal) {
  return signal == SIGINT ? "SIGINT" : signal == SIGTERM ? "SIGTERM" : "a signal";
}

}  // namespace talus::app
