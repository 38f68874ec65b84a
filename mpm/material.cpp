#include "mpm/material.hpp"

#include <stdexcept>

#include "mpm/materials/drucker_prager.hpp"
#include "mpm/materials/linear_elastic.hpp"
#include "scene/scene.hpp"

namespace talus::mpm {

namespace {
struct Entry {
  std::string type;
  MaterialMaker make;
};
// The one factory table of materials; coupling/ appends "dem_rve" via register_material_type().
std::vector<Entry>& table() {
  static std::vector<Entry> t = {
      {"linear_elastic", &LinearElastic::from_scene},
      {"drucker_prager", &DruckerPrager::from_scene},
  };
  return t;
}
}  // namespace

std::unique_ptr<Material> make_material(const scene::Scene& scene, const std::string& path) {
  const std::string type = scene.string(path + ".type");
  for (const Entry& e : table()) {
    if (e.type != type) continue;
    std::unique_ptr<Material> m;
    try {
      m = e.make(scene, path);
    } catch (const std::invalid_argument& err) {
      scene.fail(path + ".type", err.what());
    }
    m->set_name(scene.string(path + ".name"));
    return m;
  }
  std::string known;
  for (const Entry& e : table()) known += (known.empty() ? "" : ", ") + e.type;
  scene.fail(path + ".type", "unknown material type '" + type + "' (known: " + known + ")");
}

std::vector<std::string> material_types() {
  std::vector<std::string> out;
  for (const Entry& e : table()) out.push_back(e.type);
  return out;
}

void register_material_type(const std::string& type, MaterialMaker make) {
  for (const Entry& e : table())
    if (e.type == type) throw std::logic_error("material type registered twice: " + type);
  table().push_back({type, make});
}

}  // namespace talus::mpm
