#include "mpm/build_solver.hpp"

#include <algorithm>
#include <cctype>
#include <cmath>
#include <numbers>
#include <optional>
#include <sstream>

#include "mpm/point_generation.hpp"
#include "mpm/schemes/prescribed_motion.hpp"
#include "scene/budget.hpp"
#include "scene/number_text.hpp"

namespace talus::mpm {

namespace {

template <int D>
Eigen::Matrix<double, D, 1> vec_of(const scene::Scene& sc, const std::string& path) {
  const auto v = sc.reals(path);
  if (v.size() != std::size_t(D))
    sc.fail(path, "expected " + std::to_string(D) + " values (grid.dimension = " + std::to_string(D) + "), got " +
                      std::to_string(v.size()));
  Eigen::Matrix<double, D, 1> out;
  for (int d = 0; d < D; ++d) out[d] = v[std::size_t(d)];
  return out;
}

// A material name names files (packing_<name>.h5, per-point folders): letters, digits
// and _ - + . only, so that no name reaches outside the output folder or breaks a
// quoted command line.
void check_material_name(const scene::Scene& sc, const std::string& key) {
  const std::string name = sc.string(key);
  const bool allowed = std::all_of(name.begin(), name.end(), [](char c) {
    return std::isalnum(static_cast<unsigned char>(c)) || c == '_' || c == '-' || c == '+' || c == '.';
  });
  if (name.empty() || name.size() > 64 || !allowed || name.front() == '.' || name.front() == '-' ||
      name.find("..") != std::string::npos)
    sc.fail(key, "'" + name + "' is not a name: use 1 to 64 letters, digits, '_', '-', '+' or '.', starting with a "
                 "letter or digit (it names files such as packing_<name>.h5)");
}

// Estimates for the memory check (bytes): a grid node holds mass, momentum, force,
// two velocities and an active flag, and the reduction of the node sums over ranks
// copies the transfer block (mass, momentum, force) twice more.
double grid_bytes_per_node(int D) { return 8.0 * (3 * (1 + 2 * D) + 2 * D) + 4; }
// A material point: its fields (MaterialPoints) four times over: the points, the
// solver's step backup, the packed image of checkpoints and migration, and the output buffers.
double point_bytes(int D) {
  const double fields = 8.0 * (1 + 3 + 2 * D + D * D + 9 + 9 + 1 + 4 + 1) + 4;
  return 4 * fields;
}

template <int D>
Grid<D> grid_of(const scene::Scene& sc) {
  const auto origin = vec_of<D>(sc, "grid.origin");
  Eigen::Matrix<double, D, 1> h;
  const auto hs = sc.reals("grid.spacing");
  if (hs.size() == 1) h.setConstant(hs[0]);
  else h = vec_of<D>(sc, "grid.spacing");
  const auto c = vec_of<D>(sc, "grid.cells");
  typename Grid<D>::Index cells{};
  double nodes = 1;
  for (int d = 0; d < D; ++d) {
    if (c[d] != std::floor(c[d]) || c[d] > 1e6) sc.fail("grid.cells", "cell counts must be integers up to 1e6");
    cells[d] = int(c[d]);
    nodes *= c[d] + 1 + 2 * Grid<D>::kGhost;
  }
  scene::check_memory(sc, "grid.cells", nodes * grid_bytes_per_node(D),
                      "the grid of " + scene::number_text(nodes) + " nodes");
  return Grid<D>(origin, h, cells);
}

template <int D>
Walls<D> walls_of(const scene::Scene& sc) {
  Walls<D> w;
  for (int f = 0; f < 2 * D; ++f) {
    const std::string p = std::string("boundary.") + face_name(f);
    w[std::size_t(f)].kind = wall_kind(sc.string(p + ".type"));
    if (w[std::size_t(f)].kind == Wall::Kind::friction) w[std::size_t(f)].friction = sc.real(p + ".friction");
  }
  return w;
}

// The region of body `p` ("bodies.N"): its bounding box and who is inside; refused
// (naming the key) when it is no region or extends outside the grid.
template <int D>
struct BodyShape {
  Eigen::Matrix<double, D, 1> lo, hi;
  std::function<bool(const Eigen::Matrix<double, D, 1>&)> inside;
};

template <int D>
BodyShape<D> body_shape(const scene::Scene& sc, const std::string& p, const Grid<D>& grid) {
  using Vec = Eigen::Matrix<double, D, 1>;
  Vec lo, hi;
  std::function<bool(const Vec&)> inside;
  const std::string shape = sc.string(p + ".shape");
  if (shape == "box") {
    lo = vec_of<D>(sc, p + ".min");
    hi = vec_of<D>(sc, p + ".max");
    for (int d = 0; d < D; ++d)
      if (!(hi[d] > lo[d])) sc.fail(p + ".max", "max must exceed min in every direction");
    inside = [](const Vec&) { return true; };
  } else {
    if (D != 2) sc.fail(p + ".shape", "polygons are 2D only; use boxes in 3D");
    const auto v = sc.reals(p + ".vertices");
    if (v.size() < 6 || v.size() % 2) sc.fail(p + ".vertices", "need at least 3 (x, y) pairs");
    if (const std::string defect = polygon_defect(v); !defect.empty())
      sc.fail(p + ".vertices", "not a simple polygon with an area: " + defect);
    lo.setConstant(std::numeric_limits<double>::infinity());
    hi = -lo;
    for (std::size_t i = 0; i < v.size(); ++i) {
      lo[int(i % 2)] = std::min(lo[int(i % 2)], v[i]);
      hi[int(i % 2)] = std::max(hi[int(i % 2)], v[i]);
    }
    inside = [v](const Vec& x) { return inside_polygon(v, x[0], x[1]); };
  }
  for (int d = 0; d < D; ++d)
    if (lo[d] < grid.origin()[d] || hi[d] > grid.upper()[d])
      sc.fail(p + ".shape", "body extends outside the grid");
  return {lo, hi, inside};
}

// The material points of every body: lattice positions inside it, where bodies
// overlap the first one owns the space; refused (naming the key) when a body holds
// none or the points could not fit in memory. The geometry alone: no material is built.
template <int D>
struct BodyPoints {
  std::vector<Eigen::Matrix<double, D, 1>> positions;
  double cell_volume = 1.0;  // of each point, m^D
  BodyShape<D> shape;
};

template <int D>
std::vector<BodyPoints<D>> body_points(const scene::Scene& sc, const Grid<D>& grid) {
  using Vec = Eigen::Matrix<double, D, 1>;
  const std::size_t n = sc.count("bodies");
  if (n == 0) sc.fail("bodies", "a scene needs at least one [[bodies]] entry");
  std::vector<BodyPoints<D>> bodies;
  double made_so_far = 0;
  for (std::size_t b = 0; b < n; ++b) {
    const std::string p = "bodies." + std::to_string(b);
    BodyPoints<D> body{{}, 1.0, body_shape<D>(sc, p, grid)};
    const Vec &lo = body.shape.lo, &hi = body.shape.hi;
    const int ppc = int(sc.integer(p + ".points_per_cell"));
    double bound = 1.0;  // sub-cells of the bounding box, >= the points made
    for (int d = 0; d < D; ++d) {
      body.cell_volume *= grid.spacing()[d] / ppc;
      bound *= std::ceil((hi[d] - lo[d]) / (grid.spacing()[d] / ppc)) + 1;
    }
    scene::check_memory(sc, p + ".points_per_cell", (made_so_far + bound) * point_bytes(D),
                        "up to " + scene::number_text(bound) + " material points of body " + std::to_string(b));
    for (const Vec& x : lattice_points<D>(grid, lo, hi, ppc, body.shape.inside)) {
      bool taken = false;  // overlapping bodies: the first one owns the space
      for (const BodyPoints<D>& e : bodies) {
        bool in = e.shape.inside(x);
        for (int d = 0; d < D; ++d) in = in && x[d] > e.shape.lo[d] && x[d] < e.shape.hi[d];
        taken = taken || in;
      }
      if (!taken) body.positions.push_back(x);
    }
    if (body.positions.empty()) sc.fail(p + ".shape", "body holds no material points (smaller than a sub-cell?)");
    made_so_far += static_cast<double>(body.positions.size());
    bodies.push_back(std::move(body));
  }
  return bodies;
}

template <int D>
void add_bodies(const scene::Scene& sc, const Grid<D>& grid, const MaterialTable& materials, MaterialPoints<D>& pts) {
  using Vec = Eigen::Matrix<double, D, 1>;
  const std::vector<BodyPoints<D>> bodies = body_points<D>(sc, grid);
  std::uint64_t next_id = 0;
  for (std::size_t b = 0; b < bodies.size(); ++b) {
    const std::string p = "bodies." + std::to_string(b);
    // Material by name.
    const std::string mname = sc.string(p + ".material");
    int mat = -1;
    for (std::size_t m = 0; m < materials.size(); ++m)
      if (materials[m]->name() == mname) mat = int(m);
    if (mat < 0) sc.fail(p + ".material", "no [[materials]] entry is named '" + mname + "'");
    const Vec &lo = bodies[b].shape.lo, &hi = bodies[b].shape.hi;
    // A material that implies its density (an RVE: ρ_s (1 − n0)) sets it; the key would be ignored.
    const std::optional<double> implied = materials[std::size_t(mat)]->bulk_density();
    if (implied && sc.has(p + ".density"))
      sc.fail(p + ".density", "material '" + mname + "' sets the bulk density itself (" + scene::number_text(*implied) +
                                  " kg/m^3); remove this key");
    if (!implied && !sc.has(p + ".density")) sc.fail(p + ".material", "material '" + mname + "' needs " + p + ".density");
    const double rho = implied ? *implied : sc.real(p + ".density");
    Vec v0 = Vec::Zero();
    if (sc.has(p + ".velocity")) v0 = vec_of<D>(sc, p + ".velocity");
    const bool sine = sc.string(p + ".velocity_profile") == "quarter_sine_x";
    if (sine && sc.string(p + ".shape") != "box") sc.fail(p + ".velocity_profile", "quarter_sine_x needs a box");
    for (const Vec& x : bodies[b].positions) {
      typename MaterialPoints<D>::Init init;
      init.id = next_id++;
      init.volume = bodies[b].cell_volume;
      init.mass = rho * bodies[b].cell_volume;
      init.position = x;
      init.velocity = sine ? Vec(v0 * std::sin(0.5 * std::numbers::pi * (x[0] - lo[0]) / (hi[0] - lo[0]))) : v0;
      init.material = mat;
      pts.append(init, materials);
    }
  }
}

}  // namespace

int scene_dimension(const scene::Scene& sc) { return int(sc.integer("grid.dimension")); }

// [[motion.stages]] of a prescribed motion; in plane strain G's z row and column must be zero.
template <int D>
std::vector<MotionStage> motion_stages(const scene::Scene& sc) {
  std::vector<MotionStage> stages;
  const std::size_t n = sc.count("motion.stages");
  if (n == 0) sc.fail("mpm.motion", "prescribed needs at least one [[motion.stages]] (duration, velocity_gradient)");
  for (std::size_t k = 0; k < n; ++k) {
    const std::string at = "motion.stages." + std::to_string(k) + ".";
    MotionStage stage;
    stage.duration = sc.real(at + "duration");
    const scene::Matrix3 m = sc.matrix3(at + "velocity_gradient");
    for (int i = 0; i < 3; ++i)
      for (int j = 0; j < 3; ++j) {
        stage.G(i, j) = m[std::size_t(i)][std::size_t(j)];
        if ((i >= D || j >= D) && stage.G(i, j) != 0)
          sc.fail(at + "velocity_gradient", "has a non-zero z entry in a 2D (plane strain) scene");
      }
    stages.push_back(stage);
  }
  return stages;
}

// The solver's settings (time, output, scheme, geostatic stage and gate), checked.
template <int D>
SolverSettings settings_of(const scene::Scene& sc, const Grid<D>& grid) {
  SolverSettings st;
  st.duration = sc.real("time.duration");
  st.dt_max = sc.real("time.dt_max");
  st.cfl = sc.real("time.cfl");
  st.output_every = sc.real("output.every");
  st.checkpoint_every = sc.real("output.checkpoint_every");
  st.volume_change_limit = sc.real("mpm.volume_change_limit");
  st.min_volume_ratio = sc.real("mpm.min_volume_ratio");
  st.volumetric_smoothing =
      sc.string("mpm.volumetric_smoothing") == "nodal" ? VolumetricSmoothing::nodal : VolumetricSmoothing::none;
  st.gravity.setZero();
  st.with_gravity = false;  // prescribed motion: no force acts (the momentum balance reads effects.gravity)
  if (sc.string("mpm.motion") == "prescribed") {
    st.grid_mode_guard = 0.0;  // the nodes' velocity is imposed: no mode of the points can grow
    return st;
  }
  st.flip = sc.real("mpm.flip");
  st.grid_mode_guard = sc.real("mpm.grid_mode_guard");
  st.damping = sc.real("mpm.damping");
  st.release_time = sc.real("geostatic.duration");
  st.geostatic_damping = sc.real("geostatic.damping");
  if (sc.has("geostatic.gate_x")) {
    st.gate_x = sc.real("geostatic.gate_x");
    if (!(st.gate_x > grid.origin()[0] && st.gate_x < grid.upper()[0]))
      sc.fail("geostatic.gate_x", "lies outside the grid's x range");
    if (!(st.release_time > 0)) sc.fail("geostatic.gate_x", "a gate needs geostatic.duration > 0");
    // A gate holds a body at its face; one through a body would cut it in two.
    const double slack = 1e-9 * grid.spacing()[0];
    for (std::size_t b = 0; b < sc.count("bodies"); ++b) {
      const BodyShape<D> shape = body_shape<D>(sc, "bodies." + std::to_string(b), grid);
      if (shape.lo[0] < st.gate_x - slack && shape.hi[0] > st.gate_x + slack)
        sc.fail("geostatic.gate_x", scene::number_text(st.gate_x) + " m lies inside body " + std::to_string(b) +
                                        " (x from " + scene::number_text(shape.lo[0]) + " to " +
                                        scene::number_text(shape.hi[0]) + " m): put the gate at a face of the body");
    }
  }
  st.with_gravity = sc.boolean("effects.gravity");
  if (!st.with_gravity) st.gravity.setZero();
  else if (sc.has("mpm.gravity")) st.gravity.template head<D>() = vec_of<D>(sc, "mpm.gravity");
  else st.gravity[D - 1] = -9.81;
  return st;
}

template <int D>
std::unique_ptr<Solver<D>> build_solver_of(const scene::Scene& sc) {
  if (scene_dimension(sc) != D) sc.fail("grid.dimension", "does not match the solver being built");
  Grid<D> grid = grid_of<D>(sc);
  MaterialTable materials;
  const std::size_t nm = sc.count("materials");
  if (nm == 0) sc.fail("materials", "a scene needs at least one [[materials]] entry");
  for (std::size_t m = 0; m < nm; ++m) {
    const std::string p = "materials." + std::to_string(m);
    check_material_name(sc, p + ".name");
    for (std::size_t k = 0; k < m; ++k)
      if (materials[k]->name() == sc.string(p + ".name")) sc.fail(p + ".name", "material name used twice");
    materials.push_back(make_material(sc, p));
  }
  MaterialPoints<D> points;
  add_bodies<D>(sc, grid, materials, points);

  const SolverSettings st = settings_of<D>(sc, grid);
  if (sc.string("mpm.motion") == "prescribed")
    return std::make_unique<Solver<D>>(std::move(grid), std::move(points), std::move(materials),
                                       make_shape_function(sc.string("mpm.shape_function")),
                                       std::make_unique<PrescribedMotion<D>>(motion_stages<D>(sc)), walls_of<D>(sc),
                                       st);
  return std::make_unique<Solver<D>>(std::move(grid), std::move(points), std::move(materials),
                                     make_shape_function(sc.string("mpm.shape_function")),
                                     make_scheme<D>(sc.string("mpm.scheme")), walls_of<D>(sc), st);
}

template <int D>
std::map<std::string, std::size_t> check_scene_before_materials_of(const scene::Scene& sc) {
  const Grid<D> grid = grid_of<D>(sc);
  const std::size_t nm = sc.count("materials");
  if (nm == 0) sc.fail("materials", "a scene needs at least one [[materials]] entry");
  std::map<std::string, std::size_t> count;
  for (std::size_t m = 0; m < nm; ++m) {
    const std::string p = "materials." + std::to_string(m) + ".name";
    check_material_name(sc, p);
    if (count.count(sc.string(p))) sc.fail(p, "material name used twice");
    count[sc.string(p)] = 0;
  }
  const std::vector<BodyPoints<D>> bodies = body_points<D>(sc, grid);
  for (std::size_t b = 0; b < bodies.size(); ++b) {
    const std::string p = "bodies." + std::to_string(b) + ".material";
    const auto m = count.find(sc.string(p));
    if (m == count.end()) sc.fail(p, "no [[materials]] entry is named '" + sc.string(p) + "'");
    m->second += bodies[b].positions.size();
  }
  settings_of<D>(sc, grid);
  if (sc.string("mpm.motion") == "prescribed") motion_stages<D>(sc);
  return count;
}

std::map<std::string, std::size_t> check_scene_before_materials(const scene::Scene& sc) {
  return scene_dimension(sc) == 2 ? check_scene_before_materials_of<2>(sc) : check_scene_before_materials_of<3>(sc);
}

AnySolver build_solver(const scene::Scene& sc) {
  if (scene_dimension(sc) == 2) return build_solver_of<2>(sc);
  return build_solver_of<3>(sc);
}

template <int D>
std::uint64_t run_serial(Solver<D>& solver, double until, std::uint64_t max_steps) {
  std::uint64_t n = 0;
  while (solver.time() < until && n < max_steps) {
    solver.step();
    ++n;
  }
  return n;
}

template std::unique_ptr<Solver<2>> build_solver_of<2>(const scene::Scene&);
template std::unique_ptr<Solver<3>> build_solver_of<3>(const scene::Scene&);
template std::uint64_t run_serial<2>(Solver<2>&, double, std::uint64_t);
template std::uint64_t run_serial<3>(Solver<3>&, double, std::uint64_t);

}  // namespace talus::mpm
