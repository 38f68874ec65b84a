#include "coupling/preparation_keys.hpp"

#include <algorithm>

namespace talus::coupling {

using scene::Kind;

void add_preparation_keys(scene::Schema& s, const KeyScope& scope) {
  auto add = [&](scene::Key k) {
    k.path = scope.prefix + "preparation." + k.path;
    k.type_key = scope.type_key;
    k.for_types = scope.for_types;
    s.add(std::move(k));
  };
  add({.path = "pressure", .kind = Kind::real, .unit = "Pa",
       .help = "prepare: isotropic pressure p0 the packing is compacted to and relaxed at (contact + Reynolds)",
       .default_value = "1000.0", .min = 0.0, .min_exclusive = true});
  add({.path = "friction", .kind = Kind::real,
       .help = "prepare: Coulomb friction while compacting; sets the density (0 densest, 0.5 loose); the run's "
               "contact.friction takes over for the relaxation",
       .default_value = "0.1", .min = 0.0});
  add({.path = "inertial_number", .kind = Kind::real,
       .help = "prepare: largest compaction rate as an inertial number, |strain rate| d_mean sqrt(rho_s / p0) "
               "(slower compaction lets friction act: a looser packing)",
       .default_value = "0.01", .min = 0.0, .max = 1.0, .min_exclusive = true});
  add({.path = "unbalanced_ratio", .kind = Kind::real,
       .help = "prepare: relaxed once mean |net force| / mean contact normal force is below this",
       .default_value = "1.0e-3", .min = 0.0, .max = 1.0, .min_exclusive = true});
  add({.path = "pressure_tolerance", .kind = Kind::real,
       .help = "prepare: and once |p - p0| <= this x p0 (p averaged over 10 contact times)", .default_value = "0.02",
       .min = 0.0, .max = 0.5, .min_exclusive = true});
  add({.path = "dt", .kind = Kind::real, .unit = "s", .help = "prepare: DEM time step; 0 = dt_fraction x critical step",
       .default_value = "0.0", .min = 0.0});
  add({.path = "dt_fraction", .kind = Kind::real,
       .help = "prepare: DEM time step as a fraction of the packing's critical step (when dt = 0)",
       .default_value = "0.2", .min = 0.0, .max = 1.0, .min_exclusive = true});
  add({.path = "max_time", .kind = Kind::real, .unit = "s",
       .help = "prepare: DEM time (compaction + relaxation) after which an unconverged preparation stops (exit 3)",
       .default_value = "1.0", .min = 0.0, .min_exclusive = true});
  add({.path = "probe_strain", .kind = Kind::real,
       .help = "prepare: uniaxial strain of the probe that measures the constrained modulus M",
       .default_value = "1.0e-4", .min = 0.0, .max = 0.01, .min_exclusive = true});
}

PreparationSettings read_preparation(const scene::Scene& s, const std::string& prefix) {
  auto key = [&](const char* k) { return prefix + "preparation." + k; };
  PreparationSettings p;
  p.pressure = s.real(key("pressure"));
  p.friction = s.real(key("friction"));
  p.inertial_number = s.real(key("inertial_number"));
  p.unbalanced_ratio = s.real(key("unbalanced_ratio"));
  p.pressure_tolerance = s.real(key("pressure_tolerance"));
  p.dt = s.real(key("dt"));
  p.dt_fraction = s.real(key("dt_fraction"));
  p.max_time = s.real(key("max_time"));
  p.probe_strain = s.real(key("probe_strain"));
  return p;
}

namespace {

// The keys a packing depends on, relative to their table.
const scene::Schema& recorded_keys() {
  static const scene::Schema schema = [] {
    scene::Schema s("keys a prepared packing records");
    add_rve_keys(s, {});
    add_preparation_keys(s, {});
    return s;
  }();
  return schema;
}

}  // namespace

std::vector<std::pair<std::string, std::string>> packing_keys(const scene::Scene& s, const std::string& prefix) {
  std::vector<std::pair<std::string, std::string>> out;
  for (const scene::Key& k : recorded_keys().keys())
    if (s.has(prefix + k.path)) out.emplace_back(k.path, scene::value_text(s, prefix + k.path, k.kind));
  return out;
}

std::vector<RveMaterial> rve_materials(const scene::Scene& s, const std::string& scene_stem) {
  std::vector<RveMaterial> out;
  for (std::size_t m = 0; m < s.count("materials"); ++m) {
    const std::string at = "materials." + std::to_string(m) + ".";
    if (s.string(at + "type") != "dem_rve") continue;
    out.push_back({m, s.string(at + "name"), at + "rve.", packing_file(s, m, scene_stem)});
  }
  return out;
}

std::string packing_file(const scene::Scene& s, std::size_t index, const std::string& scene_stem) {
  const std::string at = "materials." + std::to_string(index) + ".";
  const std::string key = at + "rve.packing_file";
  if (s.has(key) && !s.string(key).empty()) return s.string(key);
  return "out/" + scene_stem + "/packing_" + s.string(at + "name") + ".h5";
}

void check_packing_matches(const PreparedPacking& packing, const scene::Scene& s, const std::string& prefix,
                           const std::string& file) {
  const auto scene_keys = packing_keys(s, prefix);
  auto find = [](const auto& list, const std::string& path) {
    return std::find_if(list.begin(), list.end(), [&](const auto& kv) { return kv.first == path; });
  };
  const std::string again = "; prepare it again (talus prepare) or use the scene it was made for";
  for (const auto& [path, text] : scene_keys) {
    const auto it = find(packing.keys, path);
    // A key declared after the file was made (the effect switches) is absent from it; the file
    // ran the key's default, the physics before the key existed.
    if (it == packing.keys.end() && recorded_keys().find(path) && recorded_keys().find(path)->default_value == text)
      continue;
    if (it == packing.keys.end())
      s.fail(prefix + path, "is " + text + " but the packing file " + file + " does not record it" + again);
    if (it->second != text)
      s.fail(prefix + path, "is " + text + " but the packing file " + file + " was prepared with " + it->second + again);
  }
  for (const auto& [path, text] : packing.keys)
    if (find(scene_keys, path) == scene_keys.end())
      s.fail(prefix + path, "is not a key of this scene, but the packing file " + file + " was prepared with " +
                                path + " = " + text + again);
}

}  // namespace talus::coupling
