// The stress an RVE hands back for one MPM step: its value at the end of the step,
// read off the substeps' linear trend, with the substeps' mean and scatter beside it.
// The mean belongs to the middle of the step: handed back as the end-of-step stress
// (the MPM pairs it with the strain of the whole step) it lags the strain by half an
// MPM step, a negative viscosity -M dt/2 that made every undamped RVE-backed body
// oscillate with a growing amplitude (docs/studies/slope_oscillation.md). The trend's
// end value follows the strain as a phenomenological material does and keeps most of
// the mean's noise suppression: its scatter is about sqrt(5/n) of one substep's
// (the mean's 1/sqrt(n)), where the last substep alone would keep all of it.
#pragma once

#include "dem/rve.hpp"

namespace talus::coupling {

struct StepStress {
  dem::StressAverage average;  // over all substeps of the step (counters of the last, as dem::Rve::advance)
  dem::Mat3 end = dem::Mat3::Zero();  // σ_c + σ_R at the last substep, Pa, lab frame, from the trend
};

// Advances `rve` by n substeps of h under grad_v in two advance() calls (the first
// n/2 substeps, then the rest) and combines them. Without a rollback mark on `rve`,
// a failure in the second call leaves it at the middle of the step.
StepStress advance_step(dem::Rve& rve, const dem::Mat3& grad_v, double h, int n);

// `first` (over n1 substeps) followed by `second` (n2 >= 1): their mean, pooled scatter, and
// the value at the last substep of the line through the two halves' means at their centres
// (exact for a stress linear in time). With n1 = 0, `second` alone (its mean is its end).
StepStress combine_halves(const dem::StressAverage& first, const dem::StressAverage& second);

}  // namespace talus::coupling
