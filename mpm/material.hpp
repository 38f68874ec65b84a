// The constitutive interface of the MPM: one call maps the point's full velocity
// gradient over a step to its new Cauchy stress (CB-Geo `material.update(grad_v, dt,
// state)`). A DEM RVE is "just another material" (next issue); linear elastic is its
// test double.
#pragma once

#include <array>
#include <cstddef>
#include <cstdint>
#include <memory>
#include <optional>
#include <span>
#include <string>
#include <string_view>
#include <vector>

#include <Eigen/Dense>

namespace talus::scene { class Scene; }

namespace talus::mpm {

using Matrix3d = Eigen::Matrix3d;

// Small per-point state every material may use without allocation (plastic strain,
// flags). Stored inline in MaterialPoints, kStateValues doubles per point.
inline constexpr int kStateValues = 4;

// Heavy per-point state (a whole DEM RVE). Owned by its material point, moved with it
// on compaction, packed with it on migration and checkpoint. Phenomenological
// materials do not use it (the point holds a null pointer).
class MaterialState {
 public:
  virtual ~MaterialState() = default;
  virtual std::unique_ptr<MaterialState> clone() const = 0;
  // Copies `other`'s content into this state without allocating, when both are of the
  // same type; returns false when not supported (the solver's start-of-step backup then
  // falls back to clone()).
  virtual bool copy_from(const MaterialState& /*other*/) { return false; }
  // Appends a self-contained byte image of the state to `out`.
  virtual void pack(std::vector<std::byte>& out) const = 0;
  // Reads the image written by pack() from the front of `in`, advancing `in` past it.
  virtual void unpack(std::span<const std::byte>& in) = 0;

  // A state that keeps its own start-of-step copy (an RVE's rollback buffer) answers
  // true: the solver's step backup then calls mark_step_start() instead of cloning it,
  // and roll_back_step() when the step is undone (failed here or on another rank).
  virtual bool rolls_back_itself() const { return false; }
  virtual void mark_step_start() {}
  virtual void roll_back_step() {}
};

// What update() sees of one point's state.
struct StateRef {
  std::span<double, kStateValues> values;  // inline state, zero-initialised by init_state()
  MaterialState* object = nullptr;         // heavy state, null unless make_state() returns one
  std::uint64_t point_id = 0;              // global id (messages, RVE seeds)
};

// A point read back from a checkpoint, as the heavy state it carries must agree with.
struct RestoredPoint {
  std::uint64_t id = 0;
  Matrix3d F = Matrix3d::Identity();  // deformation gradient (2D: F_zz = 1)
  Matrix3d grad_v = Matrix3d::Zero(); // 1/s, the last step's full grad v (what its update was given)
  double mass = 0, volume = 0, volume0 = 0;  // kg, m^3
  double time = 0;                   // s, of the checkpoint
  std::uint64_t steps = 0;           // MPM steps of the checkpoint
};

// A named per-point output field a material declares (written to the .pvtu).
struct OutputField {
  std::string name;
  int components = 1;
};

class Material {
 public:
  virtual ~Material() = default;

  // Registered type name ("linear_elastic", "drucker_prager", ...).
  virtual std::string_view type() const = 0;
  // Cauchy stress (Pa, tension positive) at the end of a step of length dt (s) under
  // the full velocity gradient grad_v (1/s, G_ij = dv_i/dx_j; plane strain has a zero
  // third row and column), starting from `stress`. May modify `state`. Throws
  // std::runtime_error to report that this point failed (the solver names the point,
  // stops the step after its point loop and restores the step's start).
  virtual Matrix3d update(const Matrix3d& grad_v, double dt, const Matrix3d& stress, StateRef state) const = 0;
  // Fastest elastic (P-) wave speed (m/s) of a point at mass density `density`
  // (kg/m^3) in state `state`, for the CFL limit (phenomenological materials ignore the state).
  virtual double wave_speed(double density, const StateRef& state) const = 0;
  // Relative computational cost of one point per step (1 = a phenomenological point);
  // used for load balancing.
  virtual double cost(const StateRef&) const { return 1.0; }
  // Heavy per-point state for a new or unpacked point; nullptr when not needed.
  virtual std::unique_ptr<MaterialState> make_state() const { return nullptr; }
  // Initialises the inline state of a new point (default: zeros are already set).
  virtual void init_state(StateRef) const {}
  // Stress a new point starts with when the material knows it (an RVE's measured
  // stress); nullopt = the point's given initial stress (zero).
  virtual std::optional<Matrix3d> initial_stress(const StateRef&) const { return std::nullopt; }
  // A restart read `point` and its state: "" when the state belongs to the point (a heavy
  // state can be checked against its point's F, volume, id, clock), else what disagrees.
  virtual std::string restored_disagreement(const StateRef& /*state*/, const RestoredPoint& /*point*/) const {
    return "";
  }
  // A setting of the material that drives this point's failure and that a shorter step does
  // not cure, naming the key to change ("" = none: the step length is then the likely cause).
  virtual std::string trouble_cause(const StateRef& /*state*/) const { return ""; }
  // Mass density (kg/m^3) the material itself implies (an RVE: ρ_s (1 − n0));
  // nullopt = the body's `density` key gives it.
  virtual std::optional<double> bulk_density() const { return std::nullopt; }
  // Named per-point output fields of this material (beside the solver's fixed ones).
  virtual std::vector<OutputField> output_fields() const { return {}; }
  // Writes the values of output_fields() for one point into `out` (sum of components doubles, in order).
  virtual void output_values(const StateRef& /*state*/, std::span<double> /*out*/) const {}
  // Called by Solver::step before each step's updates: whether anything reads the points'
  // states at the step's end besides the next step (an output or the run's end lands there;
  // true unless the solver steps on the run's schedule). A material may then skip what only
  // such a reader needs (an RVE its substeps' stress means); the stress it returns is the same.
  virtual void set_step_end_read(bool /*read*/) const {}

  // User-given name from the scene ([[materials]] name = ...).
  const std::string& name() const { return name_; }
  void set_name(std::string name) { name_ = std::move(name); }

 private:
  std::string name_;
};

// Materials of a scene; a point's `material` index addresses this table.
using MaterialTable = std::vector<std::unique_ptr<Material>>;

// Builds the material declared at scene path `path` (e.g. "materials.0") from its
// `type` key via the factory table; throws scene::SceneError naming the key on bad
// or missing parameters.
std::unique_ptr<Material> make_material(const scene::Scene& scene, const std::string& path);

// Registered material type names, in table order.
std::vector<std::string> material_types();

// Adds a type to the factory table (coupling/ registers "dem_rve" this way with an
// explicit call at start-up; mpm/ itself never sees dem/). Throws on a duplicate name.
using MaterialMaker = std::unique_ptr<Material> (*)(const scene::Scene& scene, const std::string& path);
void register_material_type(const std::string& type, MaterialMaker make);

}  // namespace talus::mpm
