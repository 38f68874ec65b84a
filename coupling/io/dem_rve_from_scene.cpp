// Building a dem_rve material from its [materials.rve] table: the packing every
// point starts from (a prepared file, or prepared now), the DEM step, the shortcuts.
#include <cmath>
#include <memory>

#include "coupling/dem_rve_material.hpp"
#include "coupling/io/prepared_packing_hdf5.hpp"
#include "coupling/preparation_keys.hpp"
#include "coupling/rve_keys.hpp"
#include "coupling/rve_preparation.hpp"
#include "scene/number_text.hpp"

namespace talus::coupling {

namespace {

// The packing file read and checked against the scene: a SceneError names the key otherwise.
PreparedPacking checked_packing(const scene::Scene& sc, const std::string& prefix, const std::string& file) {
  PreparedPacking p;
  try {
    p = io::read_prepared_packing(file);
  } catch (const std::exception& e) {
    sc.fail(prefix + "packing_file", e.what());
  }
  check_packing_matches(p, sc, prefix, file);
  // The keys it records agree; so must the parameters it holds (an edited /rve/params).
  if (const std::string d = rve_params_difference(p.params, read_rve_params(sc, prefix), prefix, "the packing file");
      !d.empty())
    sc.fail(prefix + "packing_file", "'" + file + "': " + d + " (the file was edited or is corrupt)");
  return p;
}

std::shared_ptr<const PreparedPacking> packing_of(const scene::Scene& sc, const std::string& prefix) {
  const std::string file = sc.string(prefix + "packing_file");
  if (!file.empty()) return std::make_shared<const PreparedPacking>(checked_packing(sc, prefix, file));
  // No file (`talus run` always names one: it prepares and caches it first): prepare in memory.
  try {
    PreparedPacking p = prepare_packing(read_packing(sc, prefix), read_rve_params(sc, prefix),
                                        read_preparation(sc, prefix), [](const std::string&) {});
    p.keys = packing_keys(sc, prefix);
    return std::make_shared<const PreparedPacking>(std::move(p));
  } catch (const PreparationError& e) {
    sc.fail(prefix + e.key, std::string("cannot prepare the packing: ") + e.what());
  }
}

}  // namespace

std::string io::packing_misfit(const scene::Scene& sc, const std::string& prefix, const std::string& path) {
  try {
    checked_packing(sc, prefix, path);
    return "";
  } catch (const scene::SceneError& e) {
    return e.what();
  }
}

std::unique_ptr<mpm::Material> DemRve::from_scene(const scene::Scene& sc, const std::string& path) {
  const std::string prefix = path + ".rve.";
  std::shared_ptr<const PreparedPacking> packing = packing_of(sc, prefix);
  const double critical = dem::Rve::restore(packing->params, packing->state).critical_time_step();
  DemRveSettings s;
  s.dt_dem = sc.real(prefix + "dt");
  if (s.dt_dem == 0) s.dt_dem = sc.real(prefix + "dt_fraction") * critical;
  else if (s.dt_dem > critical)
    sc.fail(prefix + "dt", scene::number_text(s.dt_dem) + " s exceeds the packing's critical step " +
                               scene::upper_limit_text(critical) + " s; use at most that, or dt = 0 and dt_fraction");
  s.time_scale = sc.real(prefix + "time_scale");
  s.random_rotation = sc.boolean(prefix + "random_rotation");
  if (sc.string(prefix + "thin_box") == "reset") s.thin_box = DemRveSettings::ThinBox::reset;
  s.sleep = sc.boolean(prefix + "sleep");
  if (s.sleep) {
    s.sleep_tolerances = {.strain_increment = sc.real(prefix + "sleep_strain_increment"),
                          .strain = sc.real(prefix + "sleep_strain"),
                          .unbalanced_force = sc.real(prefix + "sleep_unbalanced_force"),
                          .kinetic_energy = sc.real(prefix + "sleep_kinetic_energy")};
    if (s.sleep_tolerances.strain_increment > s.sleep_tolerances.strain)
      sc.fail(prefix + "sleep_strain_increment",
              "is above " + prefix + "sleep_strain: a point would fall asleep under a loading that wakes it");
  }
  return std::make_unique<DemRve>(std::move(packing), s);
}

void register_dem_rve() {
  for (const std::string& t : mpm::material_types())
    if (t == "dem_rve") return;
  mpm::register_material_type("dem_rve", &DemRve::from_scene);
}

}  // namespace talus::coupling
