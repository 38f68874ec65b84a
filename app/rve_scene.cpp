#include "app/rve_scene.hpp"

#include <algorithm>
#include <exception>
#include <string>
#include <utility>
#include <vector>

#include "coupling/io/prepared_packing_hdf5.hpp"
#include "coupling/rve_keys.hpp"

namespace talus::app {

RveScene load_rve_scene(const CommandArgs& args) {
  auto load = [&](const std::vector<std::string>& sets) {
    return args.scene.empty() ? scene::Scene::parse(rve_schema(), args.scene_text, "default scene", sets)
                              : scene::Scene::load(rve_schema(), args.scene, sets);
  };
  scene::Scene first = load(args.sets);
  const std::string file = first.string("packing_file");
  if (file.empty()) return {std::move(first), std::nullopt};
  coupling::PreparedPacking packing;
  try {
    packing = coupling::io::read_prepared_packing(file);
  } catch (const std::exception& e) {
    first.fail("packing_file", e.what());
  }
  auto recorded = [&](const std::string& key_path) {  // the packing's value of a key, unquoted ("" = none)
    for (const auto& [path, text] : packing.keys)
      if (path == key_path) return text.size() >= 2 && text.front() == '"' ? text.substr(1, text.size() - 2) : text;
    return std::string();
  };
  const std::string type = recorded("packing.type");
  std::vector<std::string> sets;
  for (const auto& [path, text] : packing.keys) {
    if (!coupling::defines_the_rve(path)) continue;  // preparation.*: how it was made, not what it is
    const scene::Key* key = rve_schema().find(path);
    if (!key) first.fail("packing_file", "'" + file + "' records " + path + ", which talus rve does not know");
    if (!key->for_types.empty() && std::find(key->for_types.begin(), key->for_types.end(), type) == key->for_types.end())
      continue;  // a key of another packing type (files before the packing keys were per type record them)
    if (!key->switched_on.empty()) {  // a key of an effect the packing's laws switch off (older files record them)
      const std::string value = recorded(rve_schema().type_key_path(scene::switch_condition(*key)));
      if (!value.empty() && std::find(key->switched_on.begin(), key->switched_on.end(), value) == key->switched_on.end())
        continue;
    }
    // (A key of another packing type than the default's is absent from `first`: nobody gave it.)
    if (first.has(path) && first.origin(path) != "default" && scene::value_text(first, path, key->kind) != text)
      first.fail(path, "is " + scene::value_text(first, path, key->kind) + " but the packing file " + file +
                           " was prepared with " + text + "; leave it out (the file's value is used) or prepare again");
    sets.push_back(path + "=" + text);
  }
  sets.insert(sets.end(), args.sets.begin(), args.sets.end());
  return {load(sets), std::move(packing)};
}

dem::Particles initial_particles(const RveScene& rs) {
  return rs.prepared ? rs.prepared->state.particles : coupling::read_packing(rs.scene, "").particles;
}

dem::RveParams run_params(const scene::Scene& scene) {
  dem::RveParams p = coupling::read_rve_params(scene, "");
  p.energy_ledger = true;
  return p;
}

dem::Mat3 velocity_gradient(const scene::Scene& s) {
  const scene::Matrix3 m = s.matrix3("loading.velocity_gradient");
  dem::Mat3 G;
  for (int i = 0; i < 3; ++i)
    for (int j = 0; j < 3; ++j) G(i, j) = m[static_cast<std::size_t>(i)][static_cast<std::size_t>(j)];
  return G;
}

}  // namespace talus::app
