// The contact force loop of an RVE: every listed pair that touches gets the
// force of the material's laws (contact::ContactModel), on both particles,
// into the stress sum Σ l fᵀ. Instantiated per set of laws and diagnostics
// (one std::visit per call), so nothing in the pair loop tests a scene option.
#pragma once

#include <cstddef>
#include <cstdint>
#include <vector>

#include "dem/contact/contact_model.hpp"
#include "dem/neighbour_list.hpp"
#include "dem/particles.hpp"

namespace talus::dem {

// What the loop reads besides the particles and the pairs.
struct ContactInputs {
  Mat3 U;    // U' of the frame, upper triangular, 1/s (image velocities)
  Vec3 w;    // w', the frame spin, rad/s (imposed work of the ledger)
  Mat3 Lr;   // imaging lattice
  double dt; // s; 0: springs act but are not incremented (a measurement)
  double overlap_limit;  // fraction of the smaller radius the overlap guard allows
  bool ledger;           // book the energy ledger's contact terms (a diagnostic)
  bool stress = true;    // sum Σ l fᵀ (ContactResult::lf; else left 0: a substep whose stress nobody reads)
};

struct ContactResult {
  Mat3 lf = Mat3::Zero();  // Σ l f_iᵀ over the contacts, N m
  std::size_t contacts = 0;
  double deepest = 0.0;    // largest overlap, m
  // Largest δ − overlap_limit min(r_i, r_j), m: > 0 once a contact is deeper
  // than the guard allows (deepest_overlap() then names it). Two max() per
  // contact instead of a tracked pair: the guard holds at every step.
  double overlap_excess = -1.0;
  // Energy ledger terms (with ContactInputs::ledger only, else 0), J; W for power.
  double stored = 0.0, power = 0.0, dashpot = 0.0, friction = 0.0;
  double rolling = 0.0;  // work of the rolling torques on the relative spins (EnergyLedger::rolling), J
};

// Sets p.force and p.torque to the contact forces and torques; updates the
// pairs' springs when dt > 0. `wraps[i]`: particle i's wraps since the build.
ContactResult contact_forces(const contact::ContactModel& model, const ContactInputs& in, Particles& p,
                             PairList& pairs, const std::vector<Image>& wraps);

// Pair q's branch vector from particle i to its partner through the pair's image, as the
// force loop forms it (x_j − Lr wraps_j + Lr n − (x_i − Lr wraps_i)), so every reader of
// the pairs sees the overlaps the forces saw.
Vec3 pair_branch(const Particles& p, const PairList& pairs, const std::vector<Image>& wraps, const Mat3& Lr,
                 std::uint32_t i, std::uint32_t q);

// The pair with the largest overlap relative to its smaller radius (for the
// overlap guard's message; a scan of the pairs, off the time loop's path).
struct DeepestOverlap {
  double ratio = 0.0;  // δ / min(r_i, r_j)
  std::uint32_t i = 0, j = 0;
};
DeepestOverlap deepest_overlap(const Particles& p, const PairList& pairs, const std::vector<Image>& wraps,
                               const Mat3& Lr);

}  // namespace talus::dem
