#include "mpm/grid_mode_guard.hpp"

#include <algorithm>
#include <sstream>

#include "text/number_text.hpp"

namespace talus::mpm {

void GridModeGuard::reset() {
  steps_ = 0;
  hidden_ = kinetic_ = 0.0;
  windows_ = 0;
}

void GridModeGuard::add(double hidden, double kinetic) {
  hidden_ += hidden;
  kinetic_ += kinetic;
  ++steps_;
}

std::string GridModeGuard::close_window(double hidden_sum, double kinetic_sum, double t) {
  std::rotate(mean_.begin(), mean_.begin() + 1, mean_.end());
  std::rotate(end_.begin(), end_.begin() + 1, end_.end());
  mean_.back() = hidden_sum / static_cast<double>(kWindowSteps);
  end_.back() = t;
  windows_ = std::min(windows_ + 1, kWindows + 1);
  steps_ = 0;
  hidden_ = kinetic_ = 0.0;
  if (!on() || windows_ <= kWindows) return "";
  for (int i = 1; i <= kWindows; ++i)
    if (!(mean_[std::size_t(i)] > mean_[std::size_t(i - 1)])) return "";
  const double grew = mean_.back() / mean_.front();
  const double share = kinetic_sum > 0 ? hidden_sum / kinetic_sum : 0.0;
  if (!(grew >= growth_) || !(share >= kHiddenShare)) return "";
  using text::number_text;
  std::ostringstream m;
  m << "a grid-scale mode is growing: the points' kinetic energy that the grid does not carry (the part of their "
       "velocities that FLIP keeps and only the PIC share 1 - mpm.flip damps) grew x"
    << number_text(grew, 3) << " over the last " << kWindows * kWindowSteps << " steps (t = " << number_text(end_.front(), 4)
    << " to " << number_text(t, 4) << " s) and is " << number_text(100 * share, 3)
    << " % of their kinetic energy: the time step is unstable for this material on this grid "
       "(docs/studies/slope_1cm_growth.md). Restart from the checkpoint with a smaller time.cfl (half: the PIC "
       "share then damps twice as fast per second), or run afresh with a smaller mpm.flip; "
       "mpm.grid_mode_guard = 0 turns this check off";
  return m.str();
}

}  // namespace talus::mpm
