#include "coupling/rve_step_stress.hpp"

#include <algorithm>

namespace talus::coupling {

using dem::Mat3;
using dem::StressAverage;

StepStress advance_step(dem::Rve& rve, const Mat3& grad_v, double h, int n) {
  const int first = n / 2;
  const StressAverage a = first > 0 ? rve.advance(grad_v, h, first) : StressAverage{};
  return combine_halves(a, rve.advance(grad_v, h, n - first));
}

StepStress combine_halves(const StressAverage& first, const StressAverage& second) {
  StepStress out{second, second.contact + second.reynolds};
  if (first.steps == 0) return out;
  const double n1 = first.steps, n2 = second.steps, n = n1 + n2;
  StressAverage& m = out.average;
  m.steps = first.steps + second.steps;
  m.contact = (n1 * first.contact + n2 * second.contact) / n;
  m.reynolds = (n1 * first.reynolds + n2 * second.reynolds) / n;
  m.largest_flow_step = std::max(first.largest_flow_step, second.largest_flow_step);
  // Pooled (population) variance: each half's own plus its mean's offset from the whole's.
  const Mat3 mean = m.contact + m.reynolds, mean1 = first.contact + first.reynolds, mean2 = out.end;
  const Mat3 var = (n1 * (first.scatter.cwiseAbs2() + (mean1 - mean).cwiseAbs2()) +
                    n2 * (second.scatter.cwiseAbs2() + (mean2 - mean).cwiseAbs2())) / n;
  m.scatter = var.cwiseSqrt();
  // Substep k ends at k = 1..n: the halves' means sit at their centres c1, c2; the end at n.
  const double c1 = 0.5 * (n1 + 1), c2 = n1 + 0.5 * (n2 + 1);
  out.end = mean2 + (mean2 - mean1) * ((n - c2) / (c2 - c1));
  return out;
}

}  // namespace talus::coupling
