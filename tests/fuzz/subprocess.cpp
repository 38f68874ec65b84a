#include "tests/fuzz/subprocess.hpp"

#include <chrono>
#include <csignal>
#include <cstring>
#include <fstream>
#include <sstream>
#include <stdexcept>
#include <thread>

#include <fcntl.h>
#include <sys/wait.h>
#include <unistd.h>

namespace talus::fuzz {

std::string Outcome::describe() const {
  std::ostringstream s;
  if (timed_out) s << "hang (killed at the time limit)";
  else if (signal != 0) s << "signal " << signal << " (" << strsignal(signal) << ")";
  else s << "exit " << exit_code;
  return s.str();
}

Outcome run_with_limit(const std::vector<std::string>& argv, const std::filesystem::path& stderr_file,
                       double limit_seconds) {
  std::vector<char*> args;
  for (const auto& a : argv) args.push_back(const_cast<char*>(a.c_str()));
  args.push_back(nullptr);
  const pid_t pid = fork();
  if (pid < 0) throw std::runtime_error("fork failed: " + std::string(std::strerror(errno)));
  if (pid == 0) {
    // Child: its own process group, so a hang is killed with whatever it started (orted, ...).
    setpgid(0, 0);
    const int null = open("/dev/null", O_RDWR);
    const int err = open(stderr_file.c_str(), O_WRONLY | O_CREAT | O_TRUNC, 0644);
    if (null < 0 || err < 0) _exit(126);
    dup2(null, STDIN_FILENO);
    dup2(null, STDOUT_FILENO);
    dup2(err, STDERR_FILENO);
    // One process: a singleton MPI without its orted daemon or network transports starts
    // twice as fast (a caller's own settings win).
    setenv("OMPI_MCA_ess_singleton_isolated", "1", 0);
    setenv("OMPI_MCA_pml", "ob1", 0);
    setenv("OMPI_MCA_btl", "self", 0);
    execv(args[0], args.data());
    _exit(127);
  }
  setpgid(pid, pid);  // also from the parent: no race with the kill below
  Outcome out;
  const auto deadline = std::chrono::steady_clock::now() + std::chrono::duration<double>(limit_seconds);
  int status = 0;
  while (waitpid(pid, &status, WNOHANG) == 0) {
    if (std::chrono::steady_clock::now() > deadline) {
      kill(-pid, SIGKILL);
      waitpid(pid, &status, 0);
      out.timed_out = true;
      break;
    }
    std::this_thread::sleep_for(std::chrono::milliseconds(5));
  }
  if (!out.timed_out) {
    if (WIFSIGNALED(status)) out.signal = WTERMSIG(status);
    else out.exit_code = WEXITSTATUS(status);
  }
  std::ifstream in(stderr_file);
  std::stringstream text;
  text << in.rdbuf();
  out.stderr_text = text.str();
  return out;
}

}  // namespace talus::fuzz
