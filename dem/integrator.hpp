// The integrator's phases of a DEM step (design.md "Motion"): velocity Verlet's
// force kicks around the frame's exactly integrated linear drift (FrameStep),
// the global damping, the wrap into the box, and the removal of the net
// fluctuation momentum. Free functions over the particles, each dispatched once
// per call on what the step declares (a turning frame, the damping reference,
// rotation, the energy ledger), so no particle loop tests a scene option.
#pragma once

#include <cstddef>
#include <vector>

#include "dem/lattice.hpp"
#include "dem/particles.hpp"
#include "dem/rve_frame.hpp"

namespace talus::dem {

// The effects the kicks apply (RveParams' choices for the step).
struct KickOptions {
  double damping = 0.0;    // global viscous coefficient c_d, N s/m
  bool from_rest = false;  // damp c' + U' x' (DampingReference::rest) instead of c'
  bool rotation = true;    // torques turn the particles
  bool ledger = false;     // book the damping and imposed work (the energy ledger, a diagnostic)
};

// What the drift saw, for the guards and the Verlet check.
struct Drift {
  double largest_move = 0.0;  // largest displacement since the neighbour build, m
  double speed = 0.0;         // largest |c| after the first half kick, m/s
  double flow_step = 0.0;     // speed × dt, m
  std::size_t fastest = 0;    // the particle of that speed
  bool lost = false;          // a particle needed more than 4 wraps along an axis
  double check = 0.0;         // sum of positions and peculiar velocities: NaN/inf shows here
  double damping = 0.0;       // work of the drag in the kick, J (with KickOptions::ledger)
  double imposed = 0.0;       // the drift's exact change of Σ ½ m |c'|², J (with KickOptions::ledger)
  bool intact() const;
};

// Σ ½ m |c'|² and the upper six sums Σ (m c'_a) c'_b (the Reynolds stress is
// −1/V of their symmetric matrix), over the particles' peculiar velocities.
struct VelocityMoments {
  double kinetic = 0.0;  // J
  double spin = 0.0;     // Σ I |ω' + w'|² (twice the lab spins' energy, J), summed only for the energy ledger
  double s00 = 0.0, s01 = 0.0, s02 = 0.0, s11 = 0.0, s12 = 0.0, s22 = 0.0;  // kg m²/s²
  Mat3 matrix() const;   // Σ m c' c'ᵀ
};

// The last step's second half kick, left to the next step's pass (one walk over
// the particles instead of two, the same arithmetic): `due` set by the caller,
// `moments` (of the kicked velocities, the six sums `with_reynolds`; with the
// ledger the spins' energy for the frame spin w'_0 of the step, the last step's end frame)
// filled by the pass.
struct DeferredKick {
  bool due = false;
  bool with_reynolds = true;
  bool with_moments = true;  // false: nobody reads this call's deferred moments (left 0 without the ledger)
  VelocityMoments moments;
};
// One pass over the particles: the deferred half kick by dt/2 of `k` (when k.due;
// the forces of the last step; it clears k.due), the first half kick by dt/2
// (forces, drag), the drift of `f` over dt (x' ← x' + dt (U x' + Rᵀ c'), c' ← C c',
// ω' ← Rᵀ (ω' + w'_0) − w'_1), then the wrap z, y, x (a wrap keeps c'; `wraps`
// counts it). `U_flow` is U' of the frame at the step's start (the drag from rest);
// `x_build` the positions of the last neighbour build (Drift::largest_move). One
// form, compiled per declared set (turning frame, drag from rest, rotation, ledger,
// deferred kick): no particle loop tests an option.
Drift kick_drift_wrap(Particles& p, std::vector<Image>& wraps, const std::vector<Vec3>& x_build, const FrameStep& f,
                      const Mat3& U_flow, double dt, const KickOptions& o, DeferredKick& k);

// Heap bytes of the calling thread's scratch of kick_drift_wrap (per-particle terms, sized to
// the largest RVE it advanced; RveWorkspace::memory_bytes counts it).
std::size_t kick_scratch_bytes();

// The moments of p.v; the six sums only `with_reynolds` (else 0).
VelocityMoments velocity_moments(const Particles& p, bool with_reynolds);

struct HalfKick {
  double damping = 0.0;      // the drag's work, J (with KickOptions::ledger, else 0)
  VelocityMoments moments;   // of the kicked velocities (velocity_moments, in the same pass)
};
// Second half kick by h = dt/2 with the new forces; U' of the new frame for
// the drag from rest, `w` its frame spin w' (the ledger's spin energy); the
// moments' six sums `with_reynolds`.
HalfKick half_kick(Particles& p, const Mat3& U, const Vec3& w, double h, const KickOptions& o, bool with_reynolds);

// Removes the net fluctuation momentum (contact forces sum to zero, but
// round-off and damping leave a drift a long periodic run would integrate).
// Returns the kinetic energy it removes, ½ M |drift|², J.
double remove_drift(Particles& p);

}  // namespace talus::dem
