#include "mpm/scene_keys.hpp"

namespace talus::mpm {

using scene::Key;
using scene::Kind;

void add_scene_keys(scene::Schema& s) {
  // time
  s.add({.path = "time.duration", .kind = Kind::real, .unit = "s", .help = "simulated time of the run",
         .default_value = "1.0", .min = 0, .min_exclusive = true});
  s.add({.path = "time.dt_max", .kind = Kind::real, .unit = "s",
         .help = "cap on the time step (the step is min(dt_max, CFL limit))", .default_value = "1.0", .min = 0,
         .min_exclusive = true});
  s.add({.path = "time.cfl", .kind = Kind::real,
         .help = "Courant number: dt = cfl * h_min / max_p(c_p + |v_p|), c_p the P-wave speed",
         .default_value = "0.5", .min = 0, .max = 1, .min_exclusive = true});
  // output (read by `talus run`)
  s.add({.path = "output.every", .kind = Kind::real, .unit = "s",
         .help = "simulated time between ParaView outputs (0 = first and last only)", .default_value = "0.1",
         .min = 0});
  s.add({.path = "output.checkpoint_every", .kind = Kind::real, .unit = "s",
         .help = "simulated time between HDF5 checkpoints (0 = none)", .default_value = "0.0", .min = 0});
  // grid
  s.add({.path = "grid.dimension", .kind = Kind::integer, .help = "2 (plane strain) or 3", .default_value = "2",
         .min = 2, .max = 3});
  s.add({.path = "grid.origin", .kind = Kind::real_list, .unit = "m",
         .help = "lower corner of the grid, one value per dimension", .required = true});
  s.add({.path = "grid.spacing", .kind = Kind::real_list, .unit = "m",
         .help = "cell size: one value (square cells) or one per dimension", .required = true, .min = 0,
         .min_exclusive = true});
  s.add({.path = "grid.cells", .kind = Kind::real_list,
         .help = "number of cells per dimension (integers)", .required = true, .min = 1});
  // method
  s.add({.path = "mpm.shape_function", .kind = Kind::string, .help = "grid shape function",
         .default_value = "\"bspline2\"", .choices = {"linear", "ugimp", "bspline2"}});
  s.add({.path = "mpm.motion", .kind = Kind::string,
         .help = "momentum: the grid moves by the momentum balance (a normal run); prescribed: every node moves "
                 "with v = G(t) x from [[motion.stages]], so each point's grad v is G (an element test of its "
                 "material; forces, gravity and walls do not act)",
         .default_value = "\"momentum\"", .choices = {"momentum", "prescribed"}});
  const std::vector<std::string> momentum{"momentum"}, prescribed{"prescribed"};
  s.add({.path = "motion.stages[].duration", .kind = Kind::real, .unit = "s",
         .help = "how long this stage's velocity gradient holds (stages follow each other from t = 0; the grid "
                 "rests after the last)",
         .required = true, .min = 0, .min_exclusive = true, .type_key = "mpm.motion", .for_types = prescribed});
  s.add({.path = "motion.stages[].velocity_gradient", .kind = Kind::matrix3, .unit = "1/s",
         .help = "lab velocity gradient of the stage, row i holds dv_i/dx_j (2D: the z row and column are zero)",
         .required = true, .type_key = "mpm.motion", .for_types = prescribed});
  s.add({.path = "mpm.scheme", .kind = Kind::string,
         .help = "update scheme: update stress first / last / modified last", .default_value = "\"musl\"",
         .choices = {"usf", "usl", "musl"}, .type_key = "mpm.motion", .for_types = momentum});
  s.add({.path = "mpm.flip", .kind = Kind::real,
         .help = "FLIP fraction of the point velocity update (1 = FLIP, 0 = PIC)", .default_value = "0.99",
         .min = 0, .max = 1, .type_key = "mpm.motion", .for_types = momentum});
  s.add({.path = "mpm.grid_mode_guard", .kind = Kind::real,
         .help = "the run stops (numerical trouble, exit 3, with a checkpoint) when the points' kinetic energy that "
                 "the grid does not carry (FLIP's grid-scale mode, damped only by the PIC share 1 - mpm.flip per "
                 "step) grows through 4 windows of 100 steps after the geostatic stage, by this factor in all, while "
                 "it is a quarter or more of the points' kinetic energy: a step too long for the material on this grid "
                 "(docs/studies/slope_1cm_growth.md); 0 = off",
         .default_value = "2.0", .min = 0, .type_key = "mpm.motion", .for_types = momentum});
  // Effects (design.md "Effects a scene declares"): gravity here; wall friction is declared per face by
  // boundary.<face>.type = "friction", volumetric smoothing by mpm.volumetric_smoothing = "nodal".
  s.add({.path = "effects.gravity", .kind = Kind::boolean,
         .help = "gravity acts on the material (false: no body force is computed, mpm.gravity is refused)",
         .default_value = "true", .type_key = "mpm.motion", .for_types = momentum});
  s.add({.path = "mpm.gravity", .kind = Kind::real_list, .unit = "m/s^2",
         .help = "gravity, one value per dimension (absent: [0, -9.81] in 2D, [0, 0, -9.81] in 3D)",
         .type_key = "mpm.motion", .for_types = momentum, .switch_key = "effects.gravity", .switched_on = {"true"}});
  s.add({.path = "mpm.damping", .kind = Kind::real,
         .help = "local (Cundall) damping coefficient for quasi-static phases: a force against each node's motion, "
                 "this fraction of the unbalanced force the points see; 0 = off", .default_value = "0.0",
         .min = 0, .max = 1, .type_key = "mpm.motion", .for_types = momentum});
  s.add({.path = "mpm.volumetric_smoothing", .kind = Kind::string,
         .help = "volumetric rate a point's material sees: its own (none) or the mass-weighted nodal average of "
                 "the points' tr(grad v) interpolated back (nodal; CB-Geo's pressure smoothing, on the rate), "
                 "which removes the checkerboard of the pressure",
         .default_value = "\"none\"", .choices = {"none", "nodal"}});
  s.add({.path = "mpm.volume_change_limit", .kind = Kind::real,
         .help = "the run stops when a point's volume changes by more than this fraction in one step "
                 "(|dJ/J|; the column collapse and slope stay below 1e-3)",
         .default_value = "0.1", .min = 0, .max = 1, .min_exclusive = true});
  s.add({.path = "mpm.min_volume_ratio", .kind = Kind::real,
         .help = "the run stops when a point's volume falls below this fraction of its initial volume (det F)",
         .default_value = "0.1", .min = 0, .max = 1, .min_exclusive = true});
  // geostatic stage: the material settles under gravity behind a gate, then is released
  s.add({.path = "geostatic.duration", .kind = Kind::real, .unit = "s",
         .help = "length of the geostatic stage from t = 0: the gate holds the material and mpm.damping is replaced "
                 "by geostatic.damping; the release is at t = geostatic.duration (0 = no stage)",
         .default_value = "0.0", .min = 0, .type_key = "mpm.motion", .for_types = momentum});
  s.add({.path = "geostatic.gate_x", .kind = Kind::real, .unit = "m",
         .help = "position of a frictionless vertical gate during the stage (material on the low-x side; "
                 "absent = no gate)", .type_key = "mpm.motion", .for_types = momentum});
  s.add({.path = "geostatic.damping", .kind = Kind::real,
         .help = "local (Cundall) damping coefficient during the stage (as mpm.damping)", .default_value = "0.0", .min = 0, .max = 1, .type_key = "mpm.motion", .for_types = momentum});
  // boundary conditions, one table per face; the z faces exist in 3D only
  for (const char* face : {"x_min", "x_max", "y_min", "y_max", "z_min", "z_max"}) {
    const std::string f = face;
    const bool z = f[0] == 'z';
    s.add({.path = "boundary." + f + ".type", .kind = Kind::string,
           .help = "wall on the " + f + " face: free, fixed (no-slip), slip (free-slip), friction (Coulomb)",
           .default_value = "\"slip\"", .choices = {"free", "fixed", "slip", "friction"},
           .type_key = z ? "grid.dimension" : "", .for_types = z ? std::vector<std::string>{"3"} : std::vector<std::string>{}});
    s.add({.path = "boundary." + f + ".friction", .kind = Kind::real,
           .help = "Coulomb friction coefficient of a friction wall on the " + f + " face", .default_value = "0.0",
           .min = 0, .type_key = z ? "grid.dimension" : "",
           .for_types = z ? std::vector<std::string>{"3"} : std::vector<std::string>{}, .switch_key = "type",
           .switched_on = {"friction"}});
  }
  // materials: each type declares the keys it takes
  const std::vector<std::string> phenomenological = {"linear_elastic", "drucker_prager"};
  const std::vector<std::string> dp = {"drucker_prager"};
  s.add({.path = "materials[].name", .kind = Kind::string, .help = "name bodies refer to: letters, digits, _ - + . (it names files: packing_<name>.h5)", .required = true});
  s.add({.path = "materials[].type", .kind = Kind::string,
         .help = "constitutive model: linear_elastic, drucker_prager, dem_rve (an RVE-backed point)", .required = true});
  s.add({.path = "materials[].youngs_modulus", .kind = Kind::real, .unit = "Pa", .help = "Young's modulus E",
         .required = true, .min = 0, .min_exclusive = true, .type_key = "type", .for_types = phenomenological});
  s.add({.path = "materials[].poisson_ratio", .kind = Kind::real, .help = "Poisson's ratio", .required = true,
         .min = -0.999, .max = 0.499, .type_key = "type", .for_types = phenomenological});
  s.add({.path = "materials[].friction_angle", .kind = Kind::real, .unit = "deg",
         .help = "Mohr-Coulomb friction angle the cone is fitted to", .required = true, .min = 0, .max = 89,
         .type_key = "type", .for_types = dp});
  s.add({.path = "materials[].dilatancy_angle", .kind = Kind::real, .unit = "deg",
         .help = "dilatancy angle of the plastic potential (non-associated flow)", .default_value = "0.0",
         .min = 0, .max = 89, .type_key = "type", .for_types = dp});
  s.add({.path = "materials[].cohesion", .kind = Kind::real, .unit = "Pa", .help = "cohesion",
         .default_value = "0.0", .min = 0, .type_key = "type", .for_types = dp});
  s.add({.path = "materials[].tension_cutoff", .kind = Kind::real, .unit = "Pa",
         .help = "largest mean stress (tension positive; absent = the cone's apex)", .type_key = "type",
         .for_types = dp});
  s.add({.path = "materials[].cone", .kind = Kind::string, .help = "Mohr-Coulomb fit of the cone",
         .default_value = "\"plane_strain\"", .choices = {"plane_strain", "compression", "extension"},
         .type_key = "type", .for_types = dp});
  // bodies: each shape declares its geometry keys
  s.add({.path = "bodies[].shape", .kind = Kind::string, .help = "box (2D/3D) or polygon (2D)",
         .default_value = "\"box\"", .choices = {"box", "polygon"}});
  s.add({.path = "bodies[].min", .kind = Kind::real_list, .unit = "m", .help = "lower corner", .required = true,
         .type_key = "shape", .for_types = {"box"}});
  s.add({.path = "bodies[].max", .kind = Kind::real_list, .unit = "m", .help = "upper corner", .required = true,
         .type_key = "shape", .for_types = {"box"}});
  s.add({.path = "bodies[].vertices", .kind = Kind::real_list, .unit = "m",
         .help = "vertices x0, y0, x1, y1, ... in order (either sense) of a simple polygon", .required = true,
         .type_key = "shape", .for_types = {"polygon"}});
  s.add({.path = "bodies[].material", .kind = Kind::string, .help = "name of a [[materials]] entry",
         .required = true});
  s.add({.path = "bodies[].density", .kind = Kind::real, .unit = "kg/m^3",
         .help = "mass density (required, except for a material that sets it: dem_rve uses rho_s (1 - n0))",
         .min = 0, .min_exclusive = true});
  s.add({.path = "bodies[].points_per_cell", .kind = Kind::integer,
         .help = "material points per grid cell per direction", .default_value = "2", .min = 1, .max = 8});
  s.add({.path = "bodies[].velocity", .kind = Kind::real_list, .unit = "m/s",
         .help = "initial velocity, one value per dimension (absent = at rest)"});
  s.add({.path = "bodies[].velocity_profile", .kind = Kind::string,
         .help = "uniform, or quarter_sine_x: velocity * sin(pi/2 (x - min_x)/(max_x - min_x)), the first "
                 "axial mode of a bar fixed at min_x and free at max_x (box only)",
         .default_value = "\"uniform\"", .choices = {"uniform", "quarter_sine_x"}});
}

const scene::Schema& scene_schema() {
  static const scene::Schema schema = [] {
    scene::Schema s("MPM scenes (`talus run`)");
    add_scene_keys(s);
    return s;
  }();
  return schema;
}

}  // namespace talus::mpm
