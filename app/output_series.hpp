// A series of files written on a fixed interval of simulated time (talus run's ParaView
// outputs, its interval checkpoints). Two things a restart must keep apart: the files are
// numbered one after the other (the next number is stored in the checkpoint), while the times
// fall on the multiples of the interval from t = 0. A restart that changes the interval so goes
// on at the new interval's times after the restart time, as a fresh run at that interval would,
// numbered after the last file written. In a run that keeps its interval the two coincide.
#pragma once

#include <cstdint>

#include "mpm/time_reached.hpp"

namespace talus::app {

class OutputSeries {
 public:
  // `number`: the next file's number; the next time is the first multiple of `every` after `t`.
  OutputSeries(std::uint64_t number, double t, double every) : number_(number), every_(every) { schedule_after(t); }

  std::uint64_t number() const { return number_; }
  // Is a file due at time `t` (s)? Never with every = 0.
  bool due(double t) const { return every_ > 0 && mpm::time_reached(t, static_cast<double>(slot_) * every_); }
  // A file numbered number() was written at `t`: the next one is due at the next multiple after it.
  void written(double t) {
    ++number_;
    schedule_after(t);
  }

 private:
  void schedule_after(double t) {
    if (every_ > 0) slot_ = mpm::next_index_after(t, every_);
  }
  std::uint64_t number_;
  double every_;
  std::uint64_t slot_ = 1;  // the next time is slot_ * every_
};

}  // namespace talus::app
