// The adaptive periodic DEM RVE under the evolutionary periodic boundary (EPB).
// A self-contained value: no global or static state, copyable, so thousands can
// live on one MPI rank (one per material point). Conventions: ../shared/design.md.
#pragma once

#include <cstdint>
#include <stdexcept>
#include <string>
#include <vector>

#include "dem/contact/contact_laws.hpp"
#include "dem/lattice.hpp"
#include "dem/neighbour_list.hpp"
#include "dem/particles.hpp"

namespace talus::dem {

// Contact parameters (per material, fixed after set-up), kept apart from history.
struct ContactParams {
  std::string normal = "hertz";         // registered normal law: "hertz" | "linear"
  double kn = 2.0e7;                    // N/m^1.5 for hertz (f = kn δ^1.5), N/m for linear
  std::string tangential = "history";   // registered tangential law: "history" | "none"
  double kt = 2.0e6;                    // N/m, incremental tangential spring
  double friction = 0.3;                // Coulomb μ: |f_t| ≤ μ |f_n|
  double normal_damping = 0.0;          // N s/m, normal dashpot (0 = none)
  double tangential_damping = 0.0;      // N s/m, tangential dashpot (0 = none)
};

enum class DampingReference {
  mean_flow,  // c (v − U x): damps fluctuations about the imposed flow (default)
  rest,       // c v: the paper's literal Eq. 14
};

struct RveParams {
  ContactParams contact;
  double damping = 20.0;  // global viscous coefficient c, N s/m
  DampingReference damping_reference = DampingReference::mean_flow;
  double skin = 0.0;      // Verlet skin, m; 0 = 0.1 × smallest diameter
};

// Tangential spring of one contact, keyed by the particle pair (i < j); it
// survives wraps and ghost rebuilds because a pair touches through one image.
struct TangentialHistory {
  std::uint32_t i = 0, j = 0;
  Vec3 force = Vec3::Zero();  // tangential force on i from j, N (lab components of the RVE frame)
};

// Stress and counters averaged over the DEM steps of one advance() call.
struct StressAverage {
  Mat3 contact = Mat3::Zero();   // σ_c, Pa, tension positive, lab frame (Q σ Qᵀ)
  Mat3 reynolds = Mat3::Zero();  // σ_R, Pa, lab frame
  Mat3 scatter = Mat3::Zero();   // standard deviation of (σ_c + σ_R) over the substeps, Pa
  double kinetic_energy = 0.0;   // J, of fluctuations about U x, at the last step
  std::size_t contacts = 0;      // at the last step
  int steps = 0;
  // Largest displacement of a particle relative to the imposed flow in one
  // step, |v − U x| dt, over the substeps, m (advance() stops past
  // Rve::flow_step_limit r_min).
  double largest_flow_step = 0.0;
};

class Rve {
 public:
  // `L0` upper triangular (columns = lattice vectors); particles inside the box.
  // Throws std::invalid_argument on unknown contact law names or bad params.
  Rve(RveParams params, Particles particles, const Mat3& L0);

  // Advances `n_steps` DEM steps of `dt` (s) under the lab-frame velocity
  // gradient `grad_v` (1/s, G_ij = ∂v_i/∂x_j). A box grown thin is first
  // re-based (rebase() below; lower-triangle shear needs it near γ = 0.88).
  // Throws RveError when the box becomes thinner than 2 r_c along an axis
  // even so (naming it; e.g. extreme compression), the state turns NaN,
  // a Hertz overlap grows so deep that dt exceeds the critical step at that
  // overlap (unstable), or a particle moves more than flow_step_limit r_min
  // relative to the imposed flow U x in one step (naming it, its speed and a
  // time step that would resolve it). Only the box check leaves the RVE at its
  // last good step; the others reset it to the start of this advance() call.
  StressAverage advance(const Mat3& grad_v, double dt, int n_steps);

  // Largest displacement relative to the imposed flow in one step, as a
  // fraction of the smallest radius. Two neighbours then close by at most
  // 0.5 r_min per step (plus the affine |U| |l| dt), so a contact lasts several
  // steps before the spheres could pass through each other. The four seed
  // cases, full duration, peak at 3.4e-3 r_min (simple_shear_1372): 1/74 of it.
  static constexpr double flow_step_limit = 0.25;

  // Contact forces and stress of the current configuration without advancing
  // time (tests, diagnostics): fills particles().force/torque; tangential
  // springs act but are not incremented. `grad_v` as in advance(), for the
  // image velocities (dashpots) and σ_R. Returns steps = 0, scatter = 0.
  StressAverage measure(const Mat3& grad_v);

  // Largest stable Δt of the stiffest contact (s), for the start-up check:
  // 2/ω (√(1+ζ²) − ζ) of two lightest spheres, normal ω² = k/m* (m* = m/2, Hertz
  // k = 1.5 k_n √δ_ref at δ_ref = 5 % of the smallest diameter; ζ the normal
  // dashpot ratio) and tangential ω² = 7 k_t / m (sliding + rolling). advance()
  // refuses a larger dt, and stops once an overlap deeper than δ_ref makes dt
  // exceed the critical step at that overlap.
  double critical_time_step() const;

  const RveParams& params() const { return params_; }
  const Particles& particles() const { return particles_; }
  const Mat3& lattice() const { return L_; }          // current basis (deformation history: deformation_gradient())
  const Mat3& rotation() const { return Q_; }         // RVE frame → lab frame
  // F of the lab frame since the start (dimensionless): F = Q L B⁻¹ L0⁻¹, with B
  // the product of the re-bases so far (A_lab = Q L = F L0 B).
  Mat3 deformation_gradient() const;
  const IMat3& basis_change() const { return B_; }    // B, integer, det +1
  const Mat3& reference_lattice() const { return L0_; }  // L0 of the constructor
  std::uint64_t rebases() const { return rebases_; }

  // Re-basis of a thin box (LAMMPS UEF style; design.md Conventions): when the
  // QR of a reduced basis L B of the same lattice has a smallest diagonal more
  // than `gain` × min(Lxx, Lyy, Lzz), the RVE is re-expressed in the frame of
  // that basis: positions, velocities (frame-relative: the frame rate changes),
  // angular velocities, forces and tangential springs rotated, positions
  // re-wrapped into the new box with the velocity jump U''·a of each wrap, the
  // neighbour list rebuilt. Physics unchanged (lab stress, contacts). `grad_v`
  // as in advance() (1/s), for the frame rates. Returns whether it re-based.
  // advance() calls it before a step once min L_ii < rebase_gate V^(1/3), with rebase_gain.
  bool rebase(const Mat3& grad_v, double gain = rebase_gain);
  // A box thinner than 0.75 of a cube of its volume is worth checking; a gain of
  // 25 % keeps the re-basis from flickering between two near-equal bases.
  static constexpr double rebase_gate = 0.75;
  static constexpr double rebase_gain = 1.25;

  double volume() const { return L_(0, 0) * L_(1, 1) * L_(2, 2); }  // det L (upper triangular), m^3
  double time() const { return time_; }
  std::uint64_t steps() const { return steps_; }
  std::size_t contact_count() const;
  double porosity() const;
  double coordination() const;     // 2 × contacts / particles
  std::size_t memory_bytes() const;  // heap footprint, for the benchmark report
  double cutoff() const { return rc_; }      // r_c = 2 r_max + skin, m
  double skin() const { return skin_; }      // Verlet skin, m
  std::uint64_t neighbour_builds() const { return builds_; }

  // Whole state for checkpoints: restoring it continues bitwise identically.
  struct State {
    Particles particles;
    Mat3 L, Q;
    Mat3 L0 = Mat3::Identity();          // lattice at the start (constructor)
    IMat3 basis = IMat3::Identity();     // B of deformation_gradient(): product of the re-bases
    std::uint64_t rebases = 0;
    Mat3 L_at_build;                     // lattice when the neighbour list was built
    std::vector<Vec3> x_at_build;        // positions when the neighbour list was built
    std::vector<TangentialHistory> history;
    double time = 0.0;
    std::uint64_t steps = 0;
    std::uint64_t neighbour_builds = 0;
  };
  State state() const;
  static Rve restore(RveParams params, const State& state);

 private:
  // Implementation fields are the dem core's to choose (ghosts, cells, Verlet list...).
  RveParams params_;
  Particles particles_;
  Mat3 L_, Q_;
  Mat3 L0_;
  IMat3 B_ = IMat3::Identity();
  std::uint64_t rebases_ = 0;
  double time_ = 0.0;
  std::uint64_t steps_ = 0;

  contact::NormalLaw normal_ = contact::NormalLaw::hertz;
  contact::TangentialLaw tangential_ = contact::TangentialLaw::history;
  double skin_ = 0.0, rc_ = 0.0, dt_critical_ = 0.0, r_min_ = 0.0;  // m, m, s, m
  double m_star_min_ = 0.0, delta_ref_ = 0.0;  // lightest pair's reduced mass (kg), overlap of the start-up check (m)
  double deepest_ = 0.0;             // largest overlap of the last force evaluation, m
  Mat3 U_ = Mat3::Zero();            // RVE-frame rate of the current step, 1/s
  LatticeReduction reduction_;       // imaging basis chosen at the last build
  Mat3 Lr_ = Mat3::Identity();       // imaging lattice: reduced_lattice(L_, reduction_)
  Mat3 L_build_ = Mat3::Identity(), Lr_build_ = Mat3::Identity();
  std::vector<Vec3> x_build_;        // positions at the last build
  std::vector<Image> wraps_;         // x = (continuous trajectory) + Lr wraps, since the build
  PairList pairs_, old_pairs_;
  NeighbourSearch search_;
  bool built_ = false;
  std::uint64_t builds_ = 0;
  std::size_t contacts_ = 0;
  State rollback_;                   // state at the start of advance(), for a NaN stop

  // Phases of advance() (defined in rve.cpp), in the order a step runs them.
  struct FrameStep;   // lattice, imaging lattice and frame at the end of a step
  struct Drift;       // what the drift saw: largest move, fastest particle, escapes
  struct StressSums;  // stress sums and scatter over the steps of one advance()
  void start_forces(const Mat3& grad_v);
  FrameStep frame_step(const Mat3& grad_v, double dt);
  Drift kick_drift_wrap(const FrameStep& f, double dt);
  void guard_flow_step(const Drift& d, double dt);
  void commit_frame(const FrameStep& f, double dt);
  void guard_forces(const Drift& d, const Mat3& lf, double dt);
  void half_kick(double h);
  void remove_drift();
  void accumulate_stress(const Mat3& lf, StressSums& sums) const;
  // Resets the RVE to the start of advance() and throws RveError(what + where it reset to).
  [[noreturn]] void fail(const std::string& what);

  void check_box(const Mat3& L) const;
  double normal_critical_step(double delta) const;  // of the lightest pair at overlap delta, s
  void rebuild();
  bool wants_rebuild(double largest_displacement) const;
  void compute_wraps();
  std::size_t count_contacts() const;
  void save_state(State& s) const;
  void forces(double dt, Mat3& branch_force_sum);
  template <class Normal, class Tangential>
  void forces_with(const Normal& normal, const Tangential& tangential, double dt, Mat3& branch_force_sum);
};

class RveError : public std::runtime_error {
 public:
  using std::runtime_error::runtime_error;
};

}  // namespace talus::dem
