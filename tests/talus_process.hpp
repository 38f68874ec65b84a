// Runs the talus executable from a test through the shell and captures how it
// ended and what it printed, or signals it once it has started: the helpers of the end-to-end tests (the fuzz
// tests use tests/fuzz/subprocess.hpp instead: argv without a shell, a time
// limit and a process-group kill for hangs).
#pragma once

#include <signal.h>
#include <sys/wait.h>
#include <unistd.h>

#include <cstdio>
#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <sstream>
#include <string>
#include <vector>

namespace talus::test {

struct TalusResult {
  int exit_code = -1;  // -1: ended by a signal
  std::string output;  // stdout and stderr together
};

inline std::string text_of(const std::filesystem::path& file) {
  std::ifstream in(file);
  std::stringstream s;
  s << in.rdbuf();
  return s.str();
}

// Runs `'exe' args` (args as shell words, quoted by the caller) in `cwd` (the
// current directory when empty), stdout and stderr into `log`, which it returns.
inline TalusResult run_talus(const std::string& exe, const std::string& args, const std::filesystem::path& log,
                             const std::filesystem::path& cwd = {}) {
  std::filesystem::create_directories(log.parent_path());
  const std::string cd = cwd.empty() ? "" : "cd '" + cwd.string() + "' && ";
  const std::string cmd = cd + "'" + exe + "' " + args + " > '" + log.string() + "' 2>&1";
  const int status = std::system(cmd.c_str());
  return {WIFEXITED(status) ? WEXITSTATUS(status) : -1, text_of(log)};
}

// The shell words that start `exe` on `ranks` MPI ranks through `mpiexec` (the launcher
// line, e.g. TALUS_MPIEXEC), or `exe` alone for ranks = 0.
inline std::string launch_words(const std::string& mpiexec, int ranks, const std::string& exe) {
  return (ranks > 0 ? mpiexec + " -n " + std::to_string(ranks) + " " : std::string()) + "'" + exe + "'";
}

// Starts `argv` (execvp; stdout and stderr into `log`) in its own process group, waits
// until `watch` (default: the log) shows `ready` (at most 120 s), lets it run `settle_us` more, sends
// `signal` to the group (as Ctrl-C reaches mpiexec and every rank) and returns the exit
// status: -1 if a signal ended it, or if it still ran 120 s later (then it is killed).
inline int signal_when_logged(const std::vector<std::string>& argv, const std::filesystem::path& log,
                              const std::string& ready, int signal, useconds_t settle_us,
                              const std::filesystem::path& watch = {}) {
  std::filesystem::remove(log);  // a previous run's log would show `ready` before the child truncates it
  const std::filesystem::path shows = watch.empty() ? log : watch;
  const pid_t pid = fork();
  if (pid == 0) {
    setpgid(0, 0);
    if (std::freopen(log.c_str(), "w", stderr) == nullptr || dup2(fileno(stderr), fileno(stdout)) < 0) _exit(99);
    std::vector<char*> args;
    for (const std::string& a : argv) args.push_back(const_cast<char*>(a.c_str()));
    args.push_back(nullptr);
    execvp(args[0], args.data());
    _exit(98);
  }
  setpgid(pid, pid);
  for (int k = 0; k < 6000 && text_of(shows).find(ready) == std::string::npos; ++k) usleep(20000);
  usleep(settle_us);
  kill(-pid, signal);
  int status = 0;
  for (int k = 0; k < 1200; ++k) {  // 120 s
    if (waitpid(pid, &status, WNOHANG) == pid) return WIFEXITED(status) ? WEXITSTATUS(status) : -1;
    usleep(100000);
  }
  kill(-pid, SIGKILL);
  waitpid(pid, &status, 0);
  return -1;
}

}  // namespace talus::test
