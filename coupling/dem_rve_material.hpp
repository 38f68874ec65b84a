// The RVE-backed MPM material "dem_rve": each material point owns a periodic DEM
// RVE (dem::Rve) that turns the point's velocity gradient into its Cauchy stress
// (design.md, Coupling conventions). In an MPM step of dt the RVE advances dt/s of
// its own time under s ∇v (s = time_scale >= 1; s = 1 is the same rate at both
// scales) in n_sub = ceil(dt / (s Δt_DEM)) equal substeps, and hands back the
// lab stress Q (σ_c + σ_R) Qᵀ of the last substep: the end of the step (the substeps'
// mean lags the strain by half a step: docs/studies/slope_oscillation.md).
#pragma once

#include <memory>
#include <optional>
#include <string>

#include "coupling/prepared_packing.hpp"
#include "coupling/rve_sleep.hpp"
#include "coupling/rve_statistics.hpp"
#include "dem/rve.hpp"
#include "mpm/material.hpp"

namespace talus::coupling {

struct DemRveSettings {
  double dt_dem = 0.0;          // DEM step, s (> 0; checked against the packing's critical step)
  double time_scale = 1.0;      // s >= 1: the RVE runs s times faster than the MPM (same strain increments)
  bool random_rotation = false; // each point's RVE starts in a random frame Q0 (seeded by the point id)
  // A box about to become too thin to be periodic (design.md Validity; large
  // extension): stop (the paper's limit), or restart the RVE from the prepared
  // packing scaled to its current volume (fabric and contact history lost).
  enum class ThinBox { stop, reset };
  ThinBox thin_box = ThinBox::stop;
  // Quiescent points keep their stress without stepping DEM (coupling/rve_sleep.hpp).
  bool sleep = false;
  SleepTolerances sleep_tolerances;
};

// One point's heavy state: its RVE and what the last update measured.
class RvePointState final : public mpm::MaterialState {
 public:
  // dt_dem: the material's DEM step, bounding the rates an unpacked image may hold (0: no bound).
  RvePointState(std::shared_ptr<const PreparedPacking> packing, dem::Rve rve, double dt_dem = 0.0);

  std::unique_ptr<mpm::MaterialState> clone() const override;
  bool copy_from(const mpm::MaterialState& other) override;
  void pack(std::vector<std::byte>& out) const override;
  void unpack(std::span<const std::byte>& in) override;
  // The RVE keeps the one rollback copy of a step itself (no clone by the solver).
  bool rolls_back_itself() const override { return true; }
  void mark_step_start() override;
  void roll_back_step() override;

  const dem::Rve& rve() const { return rve_; }
  dem::Rve& rve() { return rve_; }
  // Heap bytes of the RVE and its rollback copy.
  std::size_t memory_bytes() const;

  // Of the last update (per-point output):
  double inertial_number = 0.0;   // I = γ̇ d̄ sqrt(ρ_s / p) with the RVE's rate s γ̇
  double pressure = 0.0;          // Pa, substep average
  int substeps = 0;               // DEM substeps of the last MPM step
  double particle_steps = 0.0;    // particle-steps spent since the run started (cumulative)
  // Lab stresses averaged over the substeps, their scatter (standard deviation), the
  // contacts and kinetic energy at the last substep (rve_point_<id>/stress.csv).
  dem::StressAverage average;
  int resets = 0;                 // thin-box resets so far (DemRveSettings::ThinBox::reset)
  bool reset_due = false;         // the box is near its thin limit: reset at the start of the next step
  // Of this point since the run started (packed with it: a restart's summary.json holds the
  // whole run): updates and the inertial numbers they reached (seconds and particle_steps unused).
  RveStatistics run;
  // Sleep (DemRveSettings::sleep): the point's sleep state, the strain increment norm(grad v) dt of
  // its last update and the equilibrium measures of its last stepped one (NaN or inf: undefined).
  SleepState sleep;
  double strain_increment = 0.0, unbalanced_force = 0.0, kinetic_ratio = 0.0;

 private:
  // An image read back (migration, restart) must be a state of this packing with
  // values a run could have made (dem/state_check.hpp). Throws std::runtime_error.
  void check_against_packing(const dem::Rve::State& s) const;
  void unpack_sleep(std::span<const std::byte>& in);  // the image's sleep record, if it has one

  std::shared_ptr<const PreparedPacking> packing_;
  dem::Rve rve_;
  double dt_dem_ = 0.0;
  int resets_at_mark_ = 0;
  bool reset_due_at_mark_ = false;
  RveStatistics run_at_mark_;
  SleepState sleep_at_mark_;
  dem::StressAverage average_at_mark_;
  double pressure_at_mark_ = 0.0;
  friend class DemRve;
};

class DemRve final : public mpm::Material {
 public:
  DemRve(std::shared_ptr<const PreparedPacking> packing, const DemRveSettings& settings);
  // Reads materials.N.rve.* (loads rve.packing_file, or prepares the packing).
  static std::unique_ptr<mpm::Material> from_scene(const scene::Scene& scene, const std::string& path);

  std::string_view type() const override { return "dem_rve"; }
  mpm::Matrix3d update(const mpm::Matrix3d& grad_v, double dt, const mpm::Matrix3d& stress,
                       mpm::StateRef state) const override;
  // c_p = sqrt(M / ρ), M the packing's measured constrained modulus, stiffened
  // with the RVE's pressure as p^(1/3) for Hertz contacts (never below M0).
  double wave_speed(double density, const mpm::StateRef& state) const override;
  // Measured work: particle-steps of the last MPM step weighted by the contact
  // count, in units of a phenomenological point (~100 ns).
  double cost(const mpm::StateRef& state) const override;
  std::unique_ptr<mpm::MaterialState> make_state() const override;
  void init_state(mpm::StateRef state) const override;
  std::vector<mpm::OutputField> output_fields() const override;
  void output_values(const mpm::StateRef& state, std::span<double> out) const override;
  std::optional<mpm::Matrix3d> initial_stress(const mpm::StateRef& state) const override;
  std::optional<double> bulk_density() const override { return packing_->bulk_density(); }
  // An unread step's RVEs sum the stress of their last substep only (dem::SubstepStress::last):
  // the point gets StressAverage::last either way; the substeps' means (stress_scatter, an
  // rve_points row, the sleep test) are summed on read steps and always with sleep on.
  void set_step_end_read(bool read) const override { step_end_read_ = read; }
  // time_scale when it has moved this RVE out of the quasi-static regime the flow itself is in.
  std::string trouble_cause(const mpm::StateRef& state) const override;
  // The RVE image of a restarted point against the point: its mass ρ_s (1 − n0) V0, V/V0
  // against the RVE's det L over the packing's, F against the RVE's, Q0 against the
  // point id's random_rotation, L0 against the packing, the clock and counters, the springs
  // against the contact laws at the point's last grad v.
  std::string restored_disagreement(const mpm::StateRef& state, const mpm::RestoredPoint& point) const override;

  const PreparedPacking& packing() const { return *packing_; }
  const DemRveSettings& settings() const { return settings_; }
  // The RVE that replaces a thin one: `packing` at rest, scaled to its volume.
  static dem::Rve thin_box_reset(const PreparedPacking& packing, const dem::Rve& thin);
  // The box is within 20 % of its thin limit (min L_ii < 1.2 x 2 r_c).
  static bool near_thin_limit(const dem::Rve& rve);
  // thin_box = reset applies: near the limit, and no more than kResetVolumeLoss below
  // the packing's volume (thin by stretching, not small by compression).
  bool reset_is_due(const dem::Rve& rve) const;
  static constexpr double kResetVolumeLoss = 0.01;
  // Substeps of one MPM step of dt (s).
  int substeps(double dt) const;
  // CPU time of one RVE particle-step at coordination Z, ns: the measured cost model
  // (51 + 9 Z, docs/benchmarks.md section `substep`) that cost() and the run's projection use.
  static double particle_step_ns(double coordination) { return 51.0 + 9.0 * coordination; }
  // Of this rank's points since the material was built (the material table is per rank).
  const RveStatistics& statistics() const { return stats_; }

 private:
  double volume_ratio(const dem::Rve& rve) const;  // V / V of the packing
  dem::Mat3 initial_frame(std::uint64_t point_id) const;  // Q0 of a point's RVE
  // The RVE's springs against the laws at the rate of the point's last step (dem::check_state_springs).
  std::string springs_disagreement(const RvePointState& s, const mpm::RestoredPoint& pt) const;
  // Restart checks: products of the same doubles agree to round-off. The point's F (forward
  // Euler per MPM step) and the RVE's lattice and frame (per substep) differ by second-order
  // terms, at most (strain per step) x (total strain): measured 1.8e-6 after the 153 steps of
  // the small column's geostatic stage; 0.1 allows a strain of 100 at 1e-3 per step, and is
  // far below an edit (lattice x1.5: ln J off by 1.2; F_xx = 2: 0.69).
  static constexpr double kRestoredRoundOff = 1e-12;
  static constexpr double kRestoredKinematics = 0.1;
  std::string not_reset_note(const dem::Rve& rve) const;  // why a stopped RVE was not reset ("" if n/a)
  // A sleeping point's update: true (and its counters advanced) while it stays asleep under
  // grad_v; false when grad_v wakes it (or sleep is off), its sleep then ended.
  bool stays_asleep(RvePointState& s, const mpm::Matrix3d& grad_v, double dt, int substeps) const;
  // After a stepped update: the equilibrium measures, and whether the point falls asleep.
  void judge_sleep(RvePointState& s, const mpm::Matrix3d& grad_v, double dt) const;
  // One more update of the point: its inertial number of its RVE's rate G (= time_scale grad v) and pressure, counted.
  void record_update(RvePointState& s, const dem::Mat3& G) const;

  std::shared_ptr<const PreparedPacking> packing_;
  DemRveSettings settings_;
  double mean_diameter_ = 0.0;
  // The packing's normal law is Hertz (wave_speed, every point every step: not by its name each time).
  bool hertz_ = false;

  // Counted by update(), which is const to the solver; one writer per rank (not
  // yet threaded: a threaded point loop needs one per thread).
  mutable RveStatistics stats_;
  mutable bool step_end_read_ = true;  // set_step_end_read: the coming step's end is read
};

// Adds "dem_rve" to mpm's material factory (mpm/ never sees dem/). Idempotent.
void register_dem_rve();

}  // namespace talus::coupling
