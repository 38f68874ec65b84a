#include "coupling/dem_rve_keys.hpp"

#include "coupling/preparation_keys.hpp"
#include "coupling/rve_keys.hpp"

namespace talus::coupling {

using scene::Kind;

void add_dem_rve_keys(scene::Schema& s) {
  const KeyScope scope{kDemRvePrefix, "materials[].type", {"dem_rve"}};
  auto add = [&](scene::Key k) {
    k.path = scope.prefix + k.path;
    k.type_key = scope.type_key;
    k.for_types = scope.for_types;
    s.add(std::move(k));
  };
  add({.path = "packing_file", .kind = Kind::string,
       .help = "prepared packing (talus prepare) every point starts from; \"\" = out/<scene stem>/packing_<name>.h5, "
               "which talus run prepares from the packing, contact and preparation keys when it is missing (a cache)",
       .default_value = "\"\""});
  add({.path = "dt", .kind = Kind::real, .unit = "s",
       .help = "DEM time step; 0 = dt_fraction x the packing's critical step", .default_value = "0.0", .min = 0.0});
  add({.path = "dt_fraction", .kind = Kind::real,
       .help = "DEM time step as a fraction of the packing's critical step (used when dt = 0)",
       .default_value = "0.3", .min = 0.0, .max = 1.0, .min_exclusive = true});
  add({.path = "time_scale", .kind = Kind::real,
       .help = "shortcut s >= 1: in an MPM step dt the RVE advances dt/s under s grad v (same strain increment, "
               "s times fewer substeps, s times the inertial number); 1 = same rate at both scales",
       .default_value = "1.0", .min = 1.0, .max = 1e6});
  add({.path = "random_rotation", .kind = Kind::boolean,
       .help = "start each point's RVE in a random frame (seeded by the point id), so the body is not one crystal",
       .default_value = "false"});
  add({.path = "thin_box", .kind = Kind::string,
       .help = "an RVE box about to become thinner than 2 r_c (large extension; a pair could touch through two "
               "images): stop the run (the method's limit), or reset: restart that RVE from the prepared packing "
               "at rest, scaled to its current volume (its fabric and contact history are lost; counted in "
               "rve_resets and summary.json); reset applies only to a box made thin by stretching: one that lost "
               "more than 1 % of its packing's volume (compression) stops as with stop",
       .default_value = "\"stop\"", .choices = {"stop", "reset"}});
  // Quiescent RVEs (coupling/rve_sleep.hpp): the switch and its tolerances (dimensionless).
  const std::vector<std::string> on{"true"};
  add({.path = "sleep", .kind = Kind::boolean,
       .help = "a point whose loading is negligible and whose RVE is in equilibrium keeps its stress without "
               "stepping DEM (its RVE frozen) until its loading wakes it; exact under rollback and restart",
       .default_value = "false"});
  add({.path = "sleep_strain_increment", .kind = Kind::real,
       .help = "to fall asleep: the step's strain increment norm(grad v) dt (Frobenius, rotation included) at most "
               "this; a steady creep below it is skipped (at most this per step), so keep it far below sleep_strain",
       .default_value = "1.0e-7", .min = 0.0, .max = 1e-2, .min_exclusive = true, .switch_key = "sleep",
       .switched_on = on});
  add({.path = "sleep_strain", .kind = Kind::real,
       .help = "the most strain a sleep skips: a point wakes (and steps) once the sum of norm(grad v) dt over its "
               "sleeping steps would pass this (the stress it misses: about the packing's modulus x this; the stiff "
               "default column's M = 5.7e6 Pa makes 1e-6 about 0.6 % of p0)",
       .default_value = "1.0e-6", .min = 0.0, .max = 1e-2, .min_exclusive = true, .switch_key = "sleep",
       .switched_on = on});
  add({.path = "sleep_unbalanced_force", .kind = Kind::real,
       .help = "equilibrium to fall asleep: mean net force on the RVE's particles over the mean contact normal "
               "force (Yade's unbalancedForce; as preparation.unbalanced_ratio)",
       .default_value = "1.0e-3", .min = 0.0, .max = 1.0, .min_exclusive = true, .switch_key = "sleep",
       .switched_on = on});
  add({.path = "sleep_kinetic_energy", .kind = Kind::real,
       .help = "equilibrium to fall asleep: the RVE's fluctuation kinetic energy over p V (the Reynolds stress "
               "against the pressure)",
       .default_value = "1.0e-6", .min = 0.0, .max = 1.0, .min_exclusive = true, .switch_key = "sleep",
       .switched_on = on});
  add_rve_keys(s, scope);
  add_preparation_keys(s, scope);
  // Looking inside material points: their RVE particles as a .vtu series.
  s.add({.path = "output.rve_points", .kind = Kind::real_list,
         .help = "ids of RVE-backed points whose RVE particles are written (DIR/rve_point_<id>/rve.pvd)",
         .min = 0});
  s.add({.path = "output.rve_near", .kind = Kind::real_list, .unit = "m",
         .help = "positions (D values each): the RVE-backed point nearest to each at the start is written too"});
}

}  // namespace talus::coupling
