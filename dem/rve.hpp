// The adaptive periodic DEM RVE under the evolutionary periodic boundary (EPB).
// A self-contained value: no global or static state, copyable, so thousands can
// live on one MPI rank (one per material point). Conventions: ../shared/design.md.
#pragma once

#include <atomic>
#include <cstdint>
#include <stdexcept>
#include <string>
#include <vector>

#include "dem/contact/contact_model.hpp"
#include "dem/contact/contact_params.hpp"
#include "dem/lattice.hpp"
#include "dem/neighbour_list.hpp"
#include "dem/particles.hpp"
#include "dem/rve_frame.hpp"  // FrameStep: the frame phase of a step

namespace talus::dem {

struct Drift;        // dem/integrator.hpp: what the drift of a step saw
struct KickOptions;  // dem/integrator.hpp: the effects the kicks apply

enum class DampingReference {
  mean_flow,  // c_d c': damps the peculiar velocity, fluctuations about the imposed flow (default)
  rest,       // c_d (c' + U' x'): the paper's literal Eq. 14 in the RVE frame
};

struct RveParams {
  ContactParams contact;
  double damping = 20.0;  // global viscous coefficient c, N s/m
  DampingReference damping_reference = DampingReference::mean_flow;
  double skin = 0.0;      // Verlet skin, m; 0 = 0.1 × smallest diameter
  bool rotation = true;         // particles rotate (false: torques do not turn them; lab spins stay as they start)
  bool reynolds_stress = true;  // σ_R is summed into the stress (false: σ = σ_c, sr_ columns zero)
  // Book the energy ledger's per-contact terms (energy()): a diagnostic that
  // costs ~20 % of the force loop, so only an output or a test asks for it.
  bool energy_ledger = false;
};

// Tangential spring of one contact, keyed by the particle pair (i < j); it
// survives wraps and ghost rebuilds because a pair touches through one image.
struct TangentialHistory {
  std::uint32_t i = 0, j = 0;
  Vec3 force = Vec3::Zero();  // tangential force on i from j, N (lab components of the RVE frame)
};

// Scratch of the neighbour search (ghosts, cell grid) and of the spring
// carry-over at a rebuild: nothing of it outlives a rebuild, so every Rve of a
// thread shares one (Rve::workspace(); thousands of RVEs per rank).
struct RveWorkspace {
  NeighbourSearch search;
  PairList pairs;  // the new list, built here and copied to the Rve at its own size
  // The caller's stop request (a signal handler's flag), or none: advance() checks
  // it once per substep and, when nonzero, resets the RVE and throws RveCancelled.
  const std::atomic<int>* cancel = nullptr;
  std::size_t memory_bytes() const;
};

// Energy ledger of an RVE since its first step, J. Balance (issue 6 §3):
//   imposed_work = (kinetic − kinetic0) + (stored − stored0) + friction + dashpot + damping,
// closed by the integrator to O(dt²) (residual()). imposed_work is the work of
// U' on the contacts, Σ f·U'l, of the frame spin on their tangential forces,
// Σ (r_i + r_j) w'·(n × f_t), and of the drift on the fluctuations,
// −Σ m c'·U'c' (the drift's exact change of ½ m |c'|²).
// A new grad v between advance() calls adds the change of ½ Σ I |ω' + w'|² its
// frame spin w' makes (the spins are kept relative to the frame).
struct EnergyLedger {
  double imposed_work = 0.0;
  double kinetic = 0.0;   // now: ½ Σ m |c|² + ½ Σ I |ω|² (peculiar translation, lab spin)
  double stored = 0.0;    // now: normal springs (Hertz ⅖ k_n δ^{5/2}, linear ½ k_n δ²) + tangential |f_t|²/2k_t
  double friction = 0.0;  // Σ f_t·v_t dt − Δ(spring energy) − tangential dashpot, and springs released as contacts open
  double dashpot = 0.0;   // normal dashpot, and tangential while sticking
  double damping = 0.0;   // global damping, and the removal of the net fluctuation momentum
  double kinetic0 = 0.0, stored0 = 0.0;  // at the first step
  // Work of the rolling torques on the pairs' relative rotation, −Σ M_r·(ω'_i − ω'_j) dt, elastic
  // part included: the rolling spring is no potential (its k_r follows the Hertz overlap), so
  // `stored` leaves it out and this term holds all the spins lose to rolling resistance.
  double rolling = 0.0;
  double residual() const {
    return imposed_work - (kinetic - kinetic0) - (stored - stored0) - friction - dashpot - damping - rolling;
  }
};

// Which substeps of an advance() call sum their stress (Σ l fᵀ, the velocity moments):
// `mean` every substep (StressAverage's means and scatter over the call, what `talus rve`
// and any output of the means read), `last` only the call's last one (the coupled point
// hands back `last`; the means then hold the last substep's values and the scatter 0).
enum class SubstepStress { mean, last };

// Stress and counters averaged over the DEM steps of one advance() call
// (over its last step alone with SubstepStress::last).
struct StressAverage {
  Mat3 contact = Mat3::Zero();   // σ_c, Pa, tension positive, lab frame (Q σ Qᵀ)
  Mat3 reynolds = Mat3::Zero();  // σ_R, Pa, lab frame
  Mat3 scatter = Mat3::Zero();   // standard deviation of (σ_c + σ_R) over the substeps, Pa
  Mat3 last = Mat3::Zero();      // σ_c + σ_R of the last step (the end of the call), Pa, lab frame
  double kinetic_energy = 0.0;   // J, ½ Σ m |c|² (peculiar velocities), at the last step
  std::size_t contacts = 0;      // at the last step
  int steps = 0;
  // Largest displacement of a particle relative to the imposed flow in one
  // step, |c| dt, over the substeps, m (advance() stops past
  // Rve::flow_step_limit r_min).
  double largest_flow_step = 0.0;
};

// Motion (design.md "Motion", "RVE frame"): SLLOD in the RVE frame. The state
// of particle i is x' (frame position), c' = Qᵀc (peculiar velocity c = v − G x,
// frame components; Particles::v holds it) and ω' = Qᵀω − w' (the spin relative
// to the frame, w' the axial vector of W'; Particles::omega holds it):
//   ẋ' = c' + U' x',   m ċ' = f' − m (U' + 2 W') c' − c_d c',   I ω̇' = T' − I w' × ω' − I ẇ',
// the exact transformation of the lab ẋ = c + G x, m ċ = f − m G c − c_d c,
// I ω̇ = T. Contacts see ω', so a pair turning rigidly with the frame does not
// slip. A free particle with c = 0 follows the mean flow exactly. When grad_v
// changes between advance() calls, c and ω' are kept (the affine flow and the
// frame's spin follow the new grad_v at once: a reversal is no kick); the lab
// spin is kept across wraps and re-bases (coordinate changes).
class Rve {
 public:
  // `L0` upper triangular (columns = lattice vectors); particles inside the box,
  // in RVE-frame components (positions, peculiar velocities c', spins Qᵀω).
  // `Q0` the initial frame (RVE frame → lab), a rotation: a packing started
  // with Q0 = R is the rotated copy R x' of the same packing.
  // Throws std::invalid_argument on unknown contact law names or bad params.
  Rve(RveParams params, Particles particles, const Mat3& L0, const Mat3& Q0 = Mat3::Identity());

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
  // Drift of each step (kick, drift, kick; second order): x' ← (I + U dt) x' +
  // dt Rᵀ c' and c' ← Rᵀ e^{−G' dt} c' (R the frame increment of the step),
  // the lab flow of ẋ = c + G x, ċ = −G c for constant G: exact in c, O(dt³) in x.
  // `sums`: which substeps sum their stress (SubstepStress; `last` leaves StressAverage::last
  // bitwise the same and saves the sums of the other substeps). A non-finite force of a
  // substep that does not sum is caught by the next substep's state check instead.
  StressAverage advance(const Mat3& grad_v, double dt, int n_steps, SubstepStress sums = SubstepStress::mean);

  // One rollback copy (design.md: an RVE plus at most one copy). mark_rollback()
  // marks the state now (the coupling: at the start of an MPM step);
  // rollback() restores it (a failed MPM step), and may be repeated. The copy
  // itself is taken lazily, by the first call that changes the RVE after the
  // mark (advance(), measure(), rebase(), set_at_rest_in_lab()): until then the
  // live state is the mark, so an RVE that does not change (a sleeping point, a
  // step failing before its update) copies nothing and rolls back to itself, and
  // one that advances copies its state as that advance() starts, when the same
  // data comes into cache for its first substep. While a mark is set advance()
  // keeps no copy of its own: a failing advance() then resets the RVE to the
  // mark (the same as the start of that advance() when the mark was taken just
  // before it); a second advance() after one mark takes no second copy. Without
  // a mark, advance() saves its start. rollback() without a mark throws
  // std::logic_error.
  void mark_rollback();
  void rollback();
  bool has_rollback_mark() const { return marked_; }

  // Puts every particle at rest in the lab under `grad_v` (1/s): c' = −G' x'
  // (G' = Qᵀ G Q), lab spin 0. The seed's initial condition: a packing at rest
  // that the loading starts to shear (LAMMPS starts from v = 0 the same way);
  // its collisions with the sliding images are what loads a perfect lattice.
  void set_at_rest_in_lab(const Mat3& grad_v);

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
  // critical_safety × 2/ω (√(1+ζ²) − ζ) of two lightest spheres, normal
  // ω² = k/m* (m* = m/2, Hertz k = 1.5 k_n √δ_ref at δ_ref = 5 % of the smallest
  // diameter; ζ the normal dashpot ratio) and tangential ω² = 7 k_t / m (sliding
  // + rolling). advance() refuses a larger dt, and stops once an overlap deeper
  // than δ_ref makes dt exceed the critical step at that overlap.
  double critical_time_step() const;
  // The two-body estimate is the stiffest mode of one pair; a dense packing's
  // network has stiffer modes and went unstable at 0.93 of it (issue 6, seed-like
  // dense packing): 0.8 keeps a margin below that.
  static constexpr double critical_safety = 0.8;
  // Overlap guard: advance() stops (reset to its start) once a contact's overlap
  // exceeds this fraction of the smaller radius, spheres on their way through
  // each other, or the porosity leaves (0, 1). Not an accuracy bound (Hertz is
  // a small-overlap law): shear at 100x the seed rate reaches 0.25 and runs.
  static constexpr double overlap_limit = 0.5;

  const RveParams& params() const { return params_; }
  const Particles& particles() const { return particles_; }
  const Mat3& lattice() const { return kept_.L; }          // current basis (deformation history: deformation_gradient())
  const Mat3& rotation() const { return kept_.Q; }         // RVE frame → lab frame
  const Mat3& initial_rotation() const { return kept_.Q0; }  // Q0 of the constructor
  // F of the lab frame since the start (dimensionless): F = Q L B⁻¹ L0⁻¹ Q0ᵀ,
  // with B the product of the re-bases so far (A_lab = Q L = F Q0 L0 B).
  Mat3 deformation_gradient() const;
  const IMat3& basis_change() const { return kept_.basis; }    // B, integer, det +1
  const Mat3& reference_lattice() const { return kept_.L0; }  // L0 of the constructor
  std::uint64_t rebases() const { return kept_.rebases; }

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

  double volume() const { return kept_.L(0, 0) * kept_.L(1, 1) * kept_.L(2, 2); }  // det L (upper triangular), m^3
  double time() const { return kept_.time; }
  std::uint64_t steps() const { return kept_.steps; }
  std::size_t contact_count() const;
  std::size_t pair_count() const { return pairs_.size(); }  // listed neighbour pairs (candidates)
  double porosity() const;
  double coordination() const;     // 2 × contacts / particles
  // Heap footprint of this RVE, bytes (particles, pair list, rollback copy;
  // not the shared workspace), for the benchmark report.
  std::size_t memory_bytes() const;
  // memory_bytes() by part (the benchmark prints them: where the bytes are).
  struct MemoryParts {
    std::size_t particles = 0, build = 0, pairs = 0, springs = 0, rollback_particles = 0, rollback_build = 0,
                rollback_springs = 0, other = 0;
    // Radius, mass, inertia: shared by the RVEs of one packing, so this RVE's share
    // (constants_whole / holders) is what memory_bytes() counts.
    std::size_t constants = 0, constants_whole = 0;
  };
  MemoryParts memory_parts() const;
  // The workspace of the calling thread, shared by every Rve it advances.
  static RveWorkspace& workspace();
  double cutoff() const { return rc_; }      // r_c = 2 r_max + skin, m
  double skin() const { return skin_; }      // Verlet skin, m
  std::uint64_t neighbour_builds() const { return kept_.neighbour_builds; }
  // Wall time this object spent in neighbour-list builds, s (summary.json's phase times; not state).
  double neighbour_seconds() const { return search_seconds_; }
  const EnergyLedger& energy() const { return kept_.energy; }  // since the first step (State carries it)

  // Whole state for checkpoints: restoring it continues bitwise identically,
  // the energy ledger included. particles.v is the peculiar velocity c' and
  // particles.omega the spin relative to the frame ω' = Qᵀω − w', both RVE-frame
  // components (state version 3; before: v' = ẋ'; before December 2026 omega
  // held Qᵀω, the same for every state without a turning frame, W' = 0, such as
  // prepared packings). Its fields are described once in dem/rve_state_fields.hpp
  // (name, unit, shape, invariant, the version that added them): files, byte
  // images, checks and the rollback copy follow that table.
  // The fields of State the Rve keeps just as they are stored (Rve::kept_): the
  // state, its restore and the rollback copy take them as one, so a new one is a
  // line here and its line in the field table. The particles and the springs
  // (kept in the pair list) are the rest of State.
  struct LatticeAndCounters {
    Mat3 L = Mat3::Identity(), Q = Mat3::Identity();  // lattice (current basis), frame (RVE frame → lab)
    Mat3 L0 = Mat3::Identity();          // lattice at the start (constructor)
    Mat3 Q0 = Mat3::Identity();          // frame at the start (constructor)
    IMat3 basis = IMat3::Identity();     // B of deformation_gradient(): product of the re-bases
    std::uint64_t rebases = 0;
    Mat3 L_at_build = Mat3::Identity();  // lattice when the neighbour list was built
    std::vector<Vec3> x_at_build;        // positions when the neighbour list was built
    double time = 0.0;
    std::uint64_t steps = 0;
    std::uint64_t neighbour_builds = 0;
    EnergyLedger energy;
    // w' of the last step's end frame (rad/s): a new grad v books the change of
    // the lab spins' energy against it (version 4; unknown in a version-3 state).
    Vec3 frame_spin = Vec3::Zero();
    bool frame_spin_known = false;       // frame_spin is that of the last step (not after construction)
  };
  struct State : LatticeAndCounters {
    Particles particles;
    std::vector<TangentialHistory> history;
    // Rolling spring M_r (torque on i, N m) of each history entry, same order; empty without
    // rolling resistance (so the seed's laws keep nothing more per contact).
    std::vector<Vec3> rolling;
  };
  State state() const;
  static Rve restore(RveParams params, const State& state);

 private:
  // Implementation fields are the dem core's to choose (ghosts, cells, Verlet list...).
  RveParams params_;
  Particles particles_;
  LatticeAndCounters kept_;          // L, Q, L0, Q0, B, rebases, L and x at the build, time, steps, builds, ledger, w'

  contact::ContactModel model_;      // the laws params_.contact names, as types
  double skin_ = 0.0, rc_ = 0.0, dt_critical_ = 0.0, r_min_ = 0.0;  // m, m, s, m
  double m_star_min_ = 0.0, delta_ref_ = 0.0;  // lightest pair's reduced mass (kg), overlap of the start-up check (m)
  double deepest_ = 0.0;             // largest overlap of the last force evaluation, m
  double overlap_excess_ = -1.0;     // > 0: a contact of the last force evaluation is deeper than overlap_limit allows
  double solid_volume_ = 0.0;        // Σ 4/3 π r³, m³
  Mat3 U_ = Mat3::Zero();            // U' of the current frame Q, 1/s (contacts, damping)
  Mat3 W_ = Mat3::Zero();            // W' of the current frame, 1/s (U_, W_ and w' = kept_.frame_spin set together)
  double gate_volume_ = -1.0, gate_ = 0.0;  // rebase_gate V^(1/3) of the volume gate_volume_ (a cache), m
  LatticeReduction reduction_;       // imaging basis chosen at the last build
  Mat3 Lr_ = Mat3::Identity();       // imaging lattice: reduced_lattice(kept_.L, reduction_)
  Mat3 Lr_build_ = Mat3::Identity();  // imaging lattice of the last build
  std::vector<Image> wraps_;         // x = (continuous trajectory) + Lr wraps, since the build
  PairList pairs_;
  bool built_ = false;
  double search_seconds_ = 0.0;      // wall time in rebuild(), s
  std::size_t contacts_ = 0;
  State rollback_;                   // the one rollback copy (without radius, mass, inertia: constant; springs below)
  // Its springs by their place in the pair list of the mark, which restore() rebuilds from
  // x_at_build bit for bit: a bit per listed pair, the loaded ones' values in list order (24 B a
  // spring, State::history's (i, j, f_t) 32 B).
  std::vector<std::uint64_t> rollback_loaded_;
  std::vector<Vec3> rollback_springs_, rollback_rolling_;
  std::size_t rollback_pairs_ = 0;   // listed pairs at the mark
  bool marked_ = false;              // rollback_ is the caller's mark (mark_rollback())
  bool copy_due_ = false;            // marked, the copy not yet taken: the live state is the mark
  bool build_in_copy_ = false;       // rollback_.x_at_build is kept_.x_at_build (no rebuild since the copy)
  void take_due_copy();              // before the first change after a lazy mark: save_rollback()
  double kinetic_energy() const;     // ½ Σ m |c|² + ½ Σ I |ω|², J

  // Phases of advance() (rve.cpp; the frame step itself: step_frame, rve_frame.hpp), in the order a step runs them.
  // The integrator (kicks, drift, damping: dem/integrator.hpp) and the guards'
  // messages (dem/rve_guards.hpp) are free functions; these members book their results.
  struct StressSums;  // stress sums and scatter over the steps of one advance()
  void start_forces(const Mat3& grad_v);
  // `rates_known`: U_, W_ are the rates of grad_v in the frame kept_.Q already (a later step of one call).
  FrameStep frame_step(const Mat3& grad_v, const FlowExponentials& flow, double dt, bool rates_known);
  bool rebase_due();  // min L_ii < rebase_gate V^(1/3): rebase() may change the state
  KickOptions kick_options() const;  // the params' damping, rotation and ledger, for the kicks
  void guard_flow_step(const Drift& d, double dt);
  void commit_frame(const Mat3& grad_v, const FrameStep& f, double dt);
  Mat3 set_frame_rates(const Mat3& grad_v);  // U_, kept_.frame_spin of the current Q; returns W'
  double spin_energy(const Vec3& w) const;   // ½ Σ I |ω' + w|², J: the lab spins' energy for the frame spin w
  void guard_forces(const Drift& d, const Mat3& lf, double dt);
  void accumulate_stress(const Mat3& lf, StressSums& sums);  // and the kinetic energy of the ledger
  // Resets the RVE to the start of advance() and throws RveError(what + where it reset to).
  [[noreturn]] void fail(const std::string& what);
  [[noreturn]] void cancelled();  // the same reset, then RveCancelled

  bool box_fits(const Mat3& L) const;  // every L_ii >= 2 r_c
  void check_box(const Mat3& L) const;  // throws RveError naming the axis unless box_fits(L)
  double normal_critical_step(double delta) const;  // of the lightest pair at overlap delta, s
  void rebuild();
  bool wants_rebuild(double largest_displacement) const;
  void compute_wraps();
  std::size_t count_contacts() const;
  void save_state(State& s) const;
  void save_lattice_and_counters(State& s) const;  // all of State but the particles
  void save_rollback();      // the moving part of the state into rollback_ (no allocation once warm)
  // pairs_' loaded springs into rollback_loaded_, rollback_springs_ (rolling_); `refit`: stores fitted exactly.
  void save_rollback_springs(bool refit);
  void install_rollback_springs();  // and back, onto the pair list restore() rebuilt
  void reset_to_rollback();  // the RVE as rollback_ holds it; keeps the copy and the mark
  // Loaded springs of pairs_ (and their rolling springs when rolling resistance is on).
  void collect_springs(std::vector<TangentialHistory>& out, std::vector<Vec3>& rolling) const;
  // Puts each spring on its pair of pairs_; returns false if a pair is missing.
  bool install_springs(const std::vector<TangentialHistory>& springs, const std::vector<Vec3>& rolling);
  void adopt_pairs(PairList& built);  // pairs_ = built (its springs set from pairs_ by pair)
  // contact_forces() on this RVE, its results booked; Σ l fᵀ only with `stress` (else left 0).
  void forces(double dt, Mat3& branch_force_sum, bool stress = true);
};

class RveError : public std::runtime_error {
 public:
  using std::runtime_error::runtime_error;
};

// advance() stopped at RveWorkspace::cancel, the RVE reset as for an RveError. Not a
// runtime_error, so no handler of numerical trouble mistakes it for one.
class RveCancelled : public std::exception {
 public:
  const char* what() const noexcept override { return "RVE advance cancelled by the caller"; }
};

}  // namespace talus::dem
