// SIGINT and SIGTERM during a time loop: the first one only raises a flag, so the
// loop ends cleanly at its next safe point (a final checkpoint, summary.json status
// "interrupted", the restart command printed, exit 128 + signal); a second one
// kills the process as usual. The flag also cancels the RVE advance() running on
// this thread (dem::RveCancelled, the RVE reset), so one long step or output
// interval is no wait: the loop rolls it back and checkpoints the last finished one.
#pragma once

namespace talus::app {

// Catches SIGINT and SIGTERM from now on (until the handle is destroyed).
class InterruptGuard {
 public:
  InterruptGuard();
  ~InterruptGuard();
  InterruptGuard(const InterruptGuard&) = delete;
  InterruptGuard& operator=(const InterruptGuard&) = delete;
  // The signal received so far (SIGINT, SIGTERM), 0 for none.
  static int signal_received();
  // The conventional exit status of a process ended by `signal`: 128 + signal (130, 143).
  static int exit_code(int signal) { return 128 + signal; }
  static const char* name(int signal);
};

}  // namespace talus::app
