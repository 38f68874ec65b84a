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
  s.add({.path = "mpm.scheme", .kind = Kind::string,
         .help = "update scheme: update stress first / last / modified last", .default_value = "\"musl\"",
         .choices = {"usf", "usl", "musl"}});
  s.add({.path = "mpm.flip", .kind = Kind::real,
         .help = "FLIP fraction of the point velocity update (1 = FLIP, 0 = PIC)", .default_value = "0.99",
         .min = 0, .max = 1});
  s.add({.path = "mpm.gravity", .kind = Kind::real_list, .unit = "m/s^2",
         .help = "gravity, one value per dimension (absent: [0, -9.81] in 2D, [0, 0, -9.81] in 3D)"});
  s.add({.path = "mpm.damping", .kind = Kind::real,
         .help = "local (Cundall) damping coefficient for quasi-static phases, 0 = off", .default_value = "0.0",
         .min = 0, .max = 1, });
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
  // boundary conditions, one table per face
  for (const char* face : {"x_min", "x_max", "y_min", "y_max", "z_min", "z_max"}) {
    const std::string f = face;
    s.add({.path = "boundary." + f + ".type", .kind = Kind::string,
           .help = "wall on the " + f + " face: free, fixed (no-slip), slip (free-slip), friction (Coulomb)",
           .default_value = "\"slip\"", .choices = {"free", "fixed", "slip", "friction"}});
    s.add({.path = "boundary." + f + ".friction", .kind = Kind::real,
           .help = "Coulomb friction coefficient of a friction wall on the " + f + " face", .default_value = "0.0",
           .min = 0});
  }
  // materials
  s.add({.path = "materials[].name", .kind = Kind::string, .help = "name bodies refer to", .required = true});
  s.add({.path = "materials[].type", .kind = Kind::string,
         .help = "constitutive model: linear_elastic, drucker_prager", .required = true});
  s.add({.path = "materials[].youngs_modulus", .kind = Kind::real, .unit = "Pa", .help = "Young's modulus E",
         .min = 0, .min_exclusive = true});
  s.add({.path = "materials[].poisson_ratio", .kind = Kind::real, .help = "Poisson's ratio", .min = -0.999,
         .max = 0.499});
  s.add({.path = "materials[].friction_angle", .kind = Kind::real, .unit = "deg",
         .help = "drucker_prager: Mohr-Coulomb friction angle the cone is fitted to", .min = 0, .max = 89});
  s.add({.path = "materials[].dilatancy_angle", .kind = Kind::real, .unit = "deg",
         .help = "drucker_prager: dilatancy angle of the plastic potential (non-associated flow; absent = 0)",
         .min = 0, .max = 89});
  s.add({.path = "materials[].cohesion", .kind = Kind::real, .unit = "Pa",
         .help = "drucker_prager: cohesion (absent = 0)", .min = 0});
  s.add({.path = "materials[].tension_cutoff", .kind = Kind::real, .unit = "Pa",
         .help = "drucker_prager: largest mean stress (tension positive; absent = the cone's apex)"});
  s.add({.path = "materials[].cone", .kind = Kind::string,
         .help = "drucker_prager: Mohr-Coulomb fit of the cone (absent = plane_strain)",
         .choices = {"plane_strain", "compression", "extension"}});
  // bodies
  s.add({.path = "bodies[].shape", .kind = Kind::string, .help = "box (2D/3D) or polygon (2D)",
         .default_value = "\"box\"", .choices = {"box", "polygon"}});
  s.add({.path = "bodies[].min", .kind = Kind::real_list, .unit = "m", .help = "box: lower corner"});
  s.add({.path = "bodies[].max", .kind = Kind::real_list, .unit = "m", .help = "box: upper corner"});
  s.add({.path = "bodies[].vertices", .kind = Kind::real_list, .unit = "m",
         .help = "polygon: vertices x0, y0, x1, y1, ... in order (either sense)"});
  s.add({.path = "bodies[].material", .kind = Kind::string, .help = "name of a [[materials]] entry",
         .required = true});
  s.add({.path = "bodies[].density", .kind = Kind::real, .unit = "kg/m^3", .help = "mass density",
         .required = true, .min = 0, .min_exclusive = true});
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
