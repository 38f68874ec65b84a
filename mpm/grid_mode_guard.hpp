// Guard against a growing grid-scale mode: the kinetic energy of the points that the grid does
// not carry, sum_p m_p |v_p - v_pic,p|^2 / 2 (v_pic the velocity interpolated from the nodes).
// FLIP keeps that part of a point's velocity from step to step and only the PIC share damps it
// (by flip^2 per step when nothing feeds it), so a material that feeds it faster than 1 - flip
// per step grows a mode that the grid, and the CFL step, never see: the RVE-backed slope on the
// 1 cm grid at cfl 0.4 (docs/studies/slope_1cm_growth.md). Watched over windows of steps, after
// the geostatic stage; the run stops (numerical trouble) when it has grown in each of the last
// kWindows windows, by `growth` in all, while being a quarter or more of the points' kinetic energy.
#pragma once

#include <array>
#include <cstdint>
#include <string>

namespace talus::mpm {

class GridModeGuard {
 public:
  // 100 steps: the PIC share alone damps an unfed mode by 0.99^200 = 0.13 over a window, so a
  // standing mode's noise does not rise through four of them (the 2 cm slope's windows at cfl 0.4:
  // 1.81, 1.66, 1.57, 1.58 mJ/m); the 1 cm slope at cfl 0.4 rose x1.14-1.27 per window.
  static constexpr int kWindowSteps = 100;
  static constexpr int kWindows = 4;
  // A mode the grid carries is a wave or a flow, the CFL step's business, not this guard's: the
  // default column's collapse raises the unseen energy x28 over 8 windows at a share of 0.2-1 %;
  // the 1 cm slope's growing mode is 32-49 % unseen, the 2 cm slope's standing one 65-70 %.
  static constexpr double kHiddenShare = 0.25;

  explicit GridModeGuard(double growth = 2.0) : growth_(growth) {}
  bool on() const { return growth_ > 0; }
  double growth() const { return growth_; }
  // Forget the windows so far (the geostatic stage has ended, or the guard starts).
  void reset();
  // One step's sums over this rank's points: hidden and total kinetic energy (J; 2D: J/m).
  void add(double hidden, double kinetic);
  bool window_full() const { return steps_ == kWindowSteps; }
  double hidden_sum() const { return hidden_; }
  double kinetic_sum() const { return kinetic_; }
  // Ends the window with its sums over all ranks, at time t (s). Returns why the run must stop
  // (the growth, the share, the times), or "" when it need not.
  std::string close_window(double hidden_sum, double kinetic_sum, double t);

 private:
  double growth_;
  int steps_ = 0;
  double hidden_ = 0.0, kinetic_ = 0.0;
  // Mean hidden energy per step of the last kWindows + 1 windows (oldest first) and their end times.
  std::array<double, kWindows + 1> mean_{};
  std::array<double, kWindows + 1> end_{};
  int windows_ = 0;  // closed since reset(), at most kWindows + 1 counted
};

}  // namespace talus::mpm
