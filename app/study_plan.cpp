#include "app/study_plan.hpp"

#include <algorithm>
#include <charconv>
#include <cmath>
#include <cstdio>
#include <filesystem>
#include <limits>
#include <map>
#include <numbers>
#include <set>
#include <sstream>

#include <toml++/toml.h>

#include "app/commands.hpp"
#include "mpm/build_solver.hpp"
#include "scene/scene.hpp"

namespace fs = std::filesystem;

namespace talus::app {
namespace {

const std::vector<std::string> kRveQuantities{"pressure", "mu", "mu_peak", "coordination", "porosity",
                                              "reynolds_ratio", "cost_per_strain"};
const std::vector<std::string> kCollapseQuantities{"runout",       "height_axis",  "height_max", "profile_l2",
                                                   "time_to_rest", "front_travel", "speed_end",  "displacement_max"};
// The keys a study file may hold (anything else is refused by name).
const std::set<std::string> kStudyKeys{"command", "seeds", "base",     "set",        "prepare",         "prepare_set",
                                       "combine",  "repeats",  "seed_key",   "first_seed",      "ranks",
                                       "quantities", "window", "blocks",     "sweep",           "reference",
                                       "collapse", "deposit_thickness", "profile_reference"};

struct Reader {
  std::string file;
  [[noreturn]] void fail(const toml::node* node, const std::string& key, const std::string& message) const {
    const std::string line = node && node->source().begin.line ? ":" + std::to_string(node->source().begin.line) : "";
    throw InputError(file + line + ": " + key + ": " + message);
  }
};

// A TOML scalar as --set value text; integers stay integers, reals keep round-trip digits.
std::string value_toml(const toml::node& n) {
  if (const auto* i = n.as_integer()) return std::to_string(i->get());
  if (const auto* b = n.as_boolean()) return b->get() ? "true" : "false";
  if (const auto* s = n.as_string()) {
    std::ostringstream o;
    o << *s;
    return o.str();
  }
  if (const auto* d = n.as_floating_point()) {
    char buf[40];
    const auto end = std::to_chars(buf, buf + sizeof buf, d->get()).ptr;  // shortest round-trip form
    std::string t(buf, end);
    if (t.find_first_of(".eEn") == std::string::npos) t += ".0";  // stays a TOML float
    return t;
  }
  if (const auto* a = n.as_array()) {
    std::string t = "[";
    for (std::size_t i = 0; i < a->size(); ++i) t += (i ? ", " : "") + value_toml(*a->get(i));
    return t + "]";
  }
  std::ostringstream o;
  n.visit([&](auto&& v) { o << v; });
  return o.str();
}

// The values of one [[sweep]] entry: a list, or a geometric range from, to, count.
std::vector<SweepValue> sweep_values(const Reader& r, const toml::table& t, const std::string& key) {
  const std::string where = "sweep (key " + key + ")";
  std::vector<SweepValue> v;
  if (const auto* list = t["values"].as_array()) {
    for (const auto& e : *list) {
      if (e.is_table()) r.fail(&e, where + ".values", "holds a table: values are scalars or lists (e.g. grid.cells)");
      v.push_back({value_toml(e)});
    }
    if (v.empty()) r.fail(list, where + ".values", "is empty: a sweep needs at least one value");
  } else if (t.contains("from") || t.contains("to") || t.contains("count")) {
    const auto from = t["from"].value<double>(), to = t["to"].value<double>();
    const auto count = t["count"].value<int64_t>();
    for (const char* k : {"from", "to"})
      if (!t[k].is_number()) r.fail(t.get(k) ? t.get(k) : &t, where + "." + k, "must be a number (a geometric range from, to, count)");
    if (!count) r.fail(t.get("count") ? t.get("count") : &t, where + ".count", "must be an integer (a geometric range from, to, count)");
    if (*count < 1) r.fail(t.get("count"), where + ".count", "is " + std::to_string(*count) + ": empty sweep");
    if (!(*from > 0) || !(*to > 0)) r.fail(&t, where, "a geometric range needs from > 0 and to > 0");
    const bool integers = t["from"].is_integer() && t["to"].is_integer();
    for (int64_t i = 0; i < *count; ++i) {
      const double f = *count == 1 ? 0.0 : double(i) / double(*count - 1);
      const double x = *from * std::pow(*to / *from, f);
      if (integers) v.push_back({std::to_string(std::llround(x))});
      else v.push_back({value_toml(toml::value<double>(x))});
    }
    v.erase(std::unique(v.begin(), v.end()), v.end());  // rounded integers may repeat
  } else {
    r.fail(&t, where, "needs values = [...] or a geometric range from, to, count");
  }
  for (const auto& [k, node] : t)
    if (k.str() != "key" && k.str() != "values" && k.str() != "from" && k.str() != "to" && k.str() != "count")
      r.fail(&node, where + "." + std::string(k.str()), "unknown key of a sweep (key, values, from, to, count)");
  return v;
}

std::vector<std::string> string_list(const Reader& r, const toml::table& root, const std::string& key) {
  std::vector<std::string> out;
  const toml::node* n = root.get(key);
  if (!n) return out;
  const auto* a = n->as_array();
  if (!a) r.fail(n, key, "must be a list of strings");
  for (const auto& e : *a) {
    if (!e.is_string()) r.fail(&e, key, "must be a list of strings");
    out.push_back(*e.value<std::string>());
  }
  return out;
}

std::vector<double> number_list(const Reader& r, const toml::table& root, const std::string& key, std::size_t n) {
  std::vector<double> out;
  const toml::node* node = root.get(key);
  if (!node) return out;
  const auto* a = node->as_array();
  if (!a || a->size() != n) r.fail(node, key, "must be a list of " + std::to_string(n) + " numbers");
  for (const auto& e : *a) {
    if (!e.is_number()) r.fail(&e, key, "must be a list of " + std::to_string(n) + " numbers");
    out.push_back(*e.value<double>());
  }
  return out;
}

// Value combinations (index per key) for product / zip / one_at_a_time.
std::vector<std::vector<std::size_t>> combinations(const std::vector<std::vector<SweepValue>>& values,
                                                   const std::string& combine, const std::vector<std::size_t>& ref) {
  std::vector<std::vector<std::size_t>> out;
  const std::size_t k = values.size();
  if (k == 0) return {{}};
  if (combine == "zip") {
    for (std::size_t i = 0; i < values[0].size(); ++i) out.push_back(std::vector<std::size_t>(k, i));
  } else if (combine == "one_at_a_time") {
    out.push_back(ref);
    for (std::size_t key = 0; key < k; ++key)
      for (std::size_t i = 0; i < values[key].size(); ++i) {
        auto c = ref;
        c[key] = i;
        if (std::find(out.begin(), out.end(), c) == out.end()) out.push_back(c);
      }
  } else {
    std::vector<std::size_t> c(k, 0);
    while (true) {
      out.push_back(c);
      std::size_t d = k;
      while (d > 0 && ++c[d - 1] == values[d - 1].size()) c[--d] = 0;
      if (d == 0) break;
    }
  }
  return out;
}

bool is_prepare_key(const std::string& key) { return key.rfind("prepare.", 0) == 0; }

// A run study's dem_rve material ("materials.N.rve." of the base scene; "" = none). Its packing
// is prepared per distinct set of preparation keys into the study's own packings/, since the
// scene's cache out/<stem>/packing_<name>.h5 holds one packing and refuses another's keys.
std::string rve_material_prefix(const std::string& base) {
  const scene::Scene s = scene::Scene::load(run_schema(), base);
  std::string prefix;
  for (std::size_t m = 0; m < s.count("materials"); ++m)
    if (s.string("materials." + std::to_string(m) + ".type") == "dem_rve") {
      if (!prefix.empty())
        throw InputError(base + ": talus study prepares the packing of one dem_rve material; this scene has more");
      prefix = "materials." + std::to_string(m) + ".rve.";
    }
  return prefix;
}

// Keys of the RVE material a run reads at run time, not at preparation (the rest go to talus prepare).
bool is_run_time_rve_key(const std::string& rest) {
  for (const char* k : {"dt", "dt_fraction", "time_scale", "random_rotation", "thin_box", "packing_file"})
    if (rest == k) return true;
  return false;
}

// RVE spheres of material `m` ("materials.M.rve." prefix `k`) and its DEM step as a multiple of
// sqrt(m_min / kn) (the lightest sphere's contact period, constants and the dashpot dropped): the
// scene's rve.dt when given, else dt_fraction of that period. A ratio between configurations only.
double rve_spheres(const scene::Scene& s, const std::string& k) {
  return s.string(k + "packing.type") == "fcc" ? 4.0 * std::pow(double(s.integer(k + "packing.cells")), 3)
                                               : double(s.integer(k + "packing.count"));
}
double rve_step(const scene::Scene& s, const std::string& k) {
  if (s.real(k + "dt") > 0) return s.real(k + "dt");
  const double d = s.string(k + "packing.type") == "fcc" ? s.real(k + "packing.diameter") : s.real(k + "packing.diameter_min");
  const double mass = s.real(k + "material.density") * std::numbers::pi * d * d * d / 6.0;
  return s.real(k + "dt_fraction") * std::sqrt(mass / s.real(k + "contact.kn"));
}

// Relative work of a talus run configuration, the ETA's weight: simulated time x, per dem_rve
// material, points x spheres per RVE / (time_scale x DEM step) (RVE particle-steps up to a
// constant); a scene without RVE-backed points: points / the smallest grid spacing (point-steps
// at a CFL step). Cells, points per cell, spheres, time scale, stiffness and step all count.
double run_work(const scene::Scene& s) {
  const std::map<std::string, std::size_t> points = mpm::check_scene_before_materials(s);
  double rve = 0, mpm_points = 0;
  for (std::size_t m = 0; m < s.count("materials"); ++m) {
    const std::string at = "materials." + std::to_string(m) + ".";
    const double n = double(points.at(s.string(at + "name")));
    if (s.string(at + "type") != "dem_rve") {
      mpm_points += n;
      continue;
    }
    const std::string k = at + "rve.";
    rve += n * rve_spheres(s, k) / (s.real(k + "time_scale") * rve_step(s, k));
  }
  double h = std::numeric_limits<double>::infinity();
  for (double x : s.reals("grid.spacing")) h = std::min(h, x);
  return s.real("time.duration") * (rve > 0 ? rve : mpm_points / h);
}

// The line of each "KEY=value" entry of the list `list` (set, prepare_set), its key prefixed.
void record_set_lines(const toml::table& root, const char* list, const std::string& prefix,
                      std::map<std::string, long>& lines) {
  if (const auto* a = root[list].as_array())
    for (const auto& e : *a)
      if (const auto v = e.value<std::string>())
        lines[prefix + v->substr(0, v->find('='))] = long(e.source().begin.line);  // a later entry wins, as its --set
}

// Loads one configuration's scenes (base and, when present, the preparation) so that a
// bad key or value stops the study before anything runs; returns its projected cost.
double check_configuration(const StudyPlan& plan, const StudyRun& run) {
  const scene::Schema& schema = plan.command == "rve" ? rve_schema() : run_schema();
  try {
    std::vector<std::string> sets = run.sets;
    if (run.packing >= 0) sets.push_back(study_packing_set(plan, study_packing_file(run.packing)));
    const scene::Scene s = scene::Scene::load(schema, plan.base, sets);
    double particles = 1.0;
    if (!plan.prepare.empty()) {
      const scene::Scene p = scene::Scene::load(run_schema(), plan.prepare, run.prepare_sets);
      if (plan.command == "rve" && p.has("materials.0.rve.packing.count"))
        particles = double(p.integer("materials.0.rve.packing.count"));
    }
    if (plan.command == "rve") {
      if (s.string("packing_file").empty()) particles = rve_spheres(s, "");
      return particles * s.real("loading.duration") / s.real("loading.dt");
    }
    return run_work(s);
  } catch (const scene::SceneError& e) {
    const std::string at = study_key_location(plan, e.what());
    throw InputError((at.empty() ? plan.file + ": " : at) + "configuration " + run.name + " (its --set: " +
                     [&] {
                       std::string t;
                       for (const auto& x : run.sets) t += (t.empty() ? "" : ", ") + x;
                       for (const auto& x : run.prepare_sets) t += (t.empty() ? "" : ", ") + ("prepare." + x);
                       return t;
                     }() +
                     ") does not load:\n" + e.what());
  }
}

std::string json_string(const std::string& s) {
  std::string o = "\"";
  for (char c : s) {
    if (c == '"' || c == '\\') o += '\\', o += c;
    else if (c == '\n') o += "\\n";
    else if (static_cast<unsigned char>(c) < 0x20) o += ' ';
    else o += c;
  }
  return o + "\"";
}

std::string json_list(const std::vector<std::string>& v) {
  std::string o = "[";
  for (std::size_t i = 0; i < v.size(); ++i) o += (i ? ", " : "") + json_string(v[i]);
  return o + "]";
}

}  // namespace

const std::vector<std::string>& study_quantity_names() {
  static const std::vector<std::string> all = [] {
    auto v = kRveQuantities;
    v.insert(v.end(), kCollapseQuantities.begin(), kCollapseQuantities.end());
    return v;
  }();
  return all;
}

std::string study_key_location(const StudyPlan& plan, const std::string& message) {
  std::size_t best = std::string::npos;
  std::string at;
  for (const auto& [key, line] : plan.key_lines) {
    const std::string bare = is_prepare_key(key) ? key.substr(8) : key;  // the preparation's scene names it bare
    const std::size_t pos = message.find("'" + bare + "'");
    if (pos < best) best = pos, at = plan.file + ":" + std::to_string(line) + ": " + key + ": ";
  }
  return at;
}

std::string study_run_dir(const StudyRun& run) { return "runs/" + run.name; }
std::string study_packing_file(int packing) { return "packings/packing_" + std::to_string(packing) + ".h5"; }
std::string study_packing_set(const StudyPlan& plan, const std::string& file) {
  return plan.packing_key + "=\"" + file + "\"";
}

StudyPlan read_study_plan(const std::string& file) {
  Reader r{file};
  if (!fs::is_regular_file(file)) throw InputError(file + ": no such study file");
  toml::table root;
  try {
    root = toml::parse_file(file);
  } catch (const toml::parse_error& e) {
    throw InputError(file + ":" + std::to_string(e.source().begin.line) + ": " + std::string(e.description()));
  }
  for (const auto& [k, node] : root)
    if (!kStudyKeys.count(std::string(k.str())))
      r.fail(&node, std::string(k.str()), "unknown key of a study file (known: command, base, seeds, set, prepare, "
                                          "prepare_set, combine, repeats, seed_key, first_seed, ranks, quantities, "
                                          "window, blocks, sweep, reference, collapse, deposit_thickness, "
                                          "profile_reference)");
  StudyPlan plan;
  plan.file = file;
  const fs::path dir = fs::path(file).parent_path();
  auto path_key = [&](const std::string& key, bool required) -> std::string {
    const toml::node* n = root.get(key);
    if (!n) {
      if (required) r.fail(nullptr, key, "is required (a scene file, relative to the study file)");
      return "";
    }
    if (!n->is_string() || n->value<std::string>()->empty()) r.fail(n, key, "must be a file name");
    const fs::path p = dir / *n->value<std::string>();
    if (!fs::is_regular_file(p)) r.fail(n, key, "no such file " + p.string());
    return p.lexically_normal().string();
  };
  plan.base = path_key("base", true);
  plan.prepare = path_key("prepare", false);
  plan.command = root["command"].value_or(std::string("rve"));
  if (plan.command != "rve" && plan.command != "run") r.fail(root.get("command"), "command", "must be rve or run");
  if (!plan.prepare.empty() && plan.command != "rve")
    r.fail(root.get("prepare"), "prepare", "only a talus rve base takes a prepared packing per configuration");
  plan.combine = root["combine"].value_or(std::string("product"));
  if (plan.combine != "product" && plan.combine != "zip" && plan.combine != "one_at_a_time")
    r.fail(root.get("combine"), "combine", "must be product, zip or one_at_a_time");
  auto integer = [&](const std::string& key, long fallback, long min) {
    const toml::node* n = root.get(key);
    if (!n) return fallback;
    if (!n->is_integer() || n->value<int64_t>() < min) r.fail(n, key, "must be an integer >= " + std::to_string(min));
    return static_cast<long>(*n->value<int64_t>());
  };
  plan.repeats = int(integer("repeats", 1, 1));
  plan.first_seed = integer("first_seed", 1, 0);
  plan.ranks = int(integer("ranks", 1, 1));
  plan.blocks = int(integer("blocks", 8, 2));
  plan.seed_key = root["seed_key"].value_or(std::string());
  // seeds = [...]: the repeats' seeds listed (a seed whose preparation does not converge can be skipped).
  std::vector<long> seeds;
  if (const toml::node* n = root.get("seeds")) {
    const auto* a = n->as_array();
    if (!a || a->empty()) r.fail(n, "seeds", "must be a non-empty list of integers");
    for (const auto& e : *a) {
      if (!e.is_integer() || *e.value<int64_t>() < 0) r.fail(&e, "seeds", "must be a list of integers >= 0");
      seeds.push_back(long(*e.value<int64_t>()));
    }
    if (root.get("repeats") || root.get("first_seed")) r.fail(n, "seeds", "replaces repeats and first_seed: give one");
    plan.repeats = int(seeds.size());
  }

  if (plan.repeats > 1 && plan.seed_key.empty())
    r.fail(root.get("repeats"), "seed_key", "is required with repeats > 1 (e.g. packing.jitter_seed)");
  plan.quantities = string_list(r, root, "quantities");
  if (plan.quantities.empty()) r.fail(root.get("quantities"), "quantities", "is required: a non-empty list");
  for (const auto& q : plan.quantities) {
    const auto& known = plan.command == "rve" ? kRveQuantities : kCollapseQuantities;
    if (std::find(known.begin(), known.end(), q) == known.end()) {
      std::string list;
      for (const auto& k : known) list += (list.empty() ? "" : ", ") + k;
      r.fail(root.get("quantities"), "quantities", "unknown quantity '" + q + "' of a " + plan.command +
                                                       " study (known: " + list + ")");
    }
  }
  plan.window = number_list(r, root, "window", 2);
  if (!plan.window.empty() && !(plan.window[0] < plan.window[1]))
    r.fail(root.get("window"), "window", "must be [t0, t1] with t0 < t1");
  plan.collapse = number_list(r, root, "collapse", 2);
  if (plan.command == "run" && plan.collapse.empty())
    r.fail(nullptr, "collapse", "is required for a run study: [L0, H0] (m) of the initial column");
  plan.deposit_thickness = root["deposit_thickness"].value_or(0.0);
  plan.profile_reference = root["profile_reference"].value_or(std::string());
  const std::vector<std::string> fixed = string_list(r, root, "set"), prepare_fixed = string_list(r, root, "prepare_set");
  record_set_lines(root, "set", "", plan.key_lines);
  record_set_lines(root, "prepare_set", "prepare.", plan.key_lines);
  if (!prepare_fixed.empty() && plan.prepare.empty())
    r.fail(root.get("prepare_set"), "prepare_set", "needs prepare = \"SCENE\"");

  // Sweeps.
  std::vector<std::vector<SweepValue>> values;
  std::vector<const toml::node*> sweep_nodes;
  if (const toml::node* s = root.get("sweep")) {
    const auto* list = s->as_array();
    if (!list || !list->is_array_of_tables()) r.fail(s, "sweep", "must be an array of tables [[sweep]]");
    for (const auto& e : *list) {
      const auto& t = *e.as_table();
      const auto key = t["key"].value<std::string>();
      if (!key || key->empty()) r.fail(&e, "sweep.key", "is required: the dotted scene key to sweep");
      if (std::find(plan.keys.begin(), plan.keys.end(), *key) != plan.keys.end())
        r.fail(&e, "sweep.key", *key + " is swept twice");
      if (is_prepare_key(*key) && plan.prepare.empty())
        r.fail(&e, "sweep.key", *key + ": a prepare.* key needs prepare = \"SCENE\"");
      plan.keys.push_back(*key);
      plan.key_lines[*key] = long(t.get("key")->source().begin.line);  // a sweep overrides a `set` of its key
      values.push_back(sweep_values(r, t, *key));
      sweep_nodes.push_back(&e);
    }
  }
  if (plan.combine == "zip")
    for (std::size_t k = 1; k < values.size(); ++k)
      if (values[k].size() != values[0].size())
        r.fail(sweep_nodes[k]->as_table()->get("values") ? sweep_nodes[k]->as_table()->get("values") : sweep_nodes[k],
               "sweep (key " + plan.keys[k] + ")",
               "has " + std::to_string(values[k].size()) + " values, " + plan.keys[0] + " has " +
                   std::to_string(values[0].size()) + ": zipped sweeps need equal lengths");

  // Reference: one value per swept key, which must be among its values (zip: one row).
  std::vector<std::size_t> ref(plan.keys.size(), 0);
  const toml::node* ref_node = root.get("reference");
  if (!plan.keys.empty()) {
    if (!ref_node || !ref_node->is_table())
      r.fail(ref_node, "reference", "is required: a table of one value per swept key (the most refined configuration)");
    const auto& rt = *ref_node->as_table();
    for (const auto& [k, node] : rt)
      if (std::find(plan.keys.begin(), plan.keys.end(), std::string(k.str())) == plan.keys.end())
        r.fail(&node, "reference." + std::string(k.str()), "is not a swept key");
    std::vector<std::vector<std::size_t>> matches(plan.keys.size());  // per key: rows holding its reference value
    for (std::size_t k = 0; k < plan.keys.size(); ++k) {
      const toml::node* v = rt.get(plan.keys[k]);
      if (!v) r.fail(ref_node, "reference", "needs a value for " + plan.keys[k]);
      const SweepValue want{value_toml(*v)};
      for (std::size_t i = 0; i < values[k].size(); ++i)
        if (values[k][i] == want || (v->is_number() && std::strtod(values[k][i].toml.c_str(), nullptr) == *v->value<double>()))
          matches[k].push_back(i);
      if (matches[k].empty()) r.fail(v, "reference." + plan.keys[k], want.toml + " is not among the swept values");
      ref[k] = matches[k][0];
    }
    if (plan.combine == "zip") {  // one row must hold every key's reference value
      std::vector<std::size_t> rows = matches[0];
      for (std::size_t k = 1; k < matches.size(); ++k)
        std::erase_if(rows, [&](std::size_t i) { return std::find(matches[k].begin(), matches[k].end(), i) == matches[k].end(); });
      if (rows.empty())
        r.fail(ref_node, "reference", "is not one of the zipped configurations (no row holds all its values)");
      std::fill(ref.begin(), ref.end(), rows[0]);
    }
  } else if (ref_node) {
    r.fail(ref_node, "reference", "needs [[sweep]] entries");
  }

  // Expand into runs.
  const std::string rve_prefix = plan.command == "run" ? rve_material_prefix(plan.base) : "";
  if (!rve_prefix.empty()) plan.prepare = plan.base;
  if (!plan.prepare.empty()) plan.packing_key = rve_prefix.empty() ? "packing_file" : rve_prefix + "packing_file";
  const auto combos = combinations(values, plan.combine, ref);
  for (std::size_t c = 0; c < combos.size(); ++c) {
    char name[32];
    std::snprintf(name, sizeof name, "c%03zu", c);
    for (int rep = 0; rep < plan.repeats; ++rep) {
      StudyRun run;
      run.configuration = name;
      run.name = plan.repeats > 1 ? std::string(name) + "_r" + std::to_string(rep) : std::string(name);
      run.repeat = rep;
      run.reference = combos[c] == ref;
      run.sets = fixed;
      run.prepare_sets = prepare_fixed;
      for (std::size_t k = 0; k < plan.keys.size(); ++k) {
        run.values.push_back(values[k][combos[c][k]]);
        const std::string& key = plan.keys[k];
        if (is_prepare_key(key)) run.prepare_sets.push_back(key.substr(8) + "=" + run.values.back().toml);
        else run.sets.push_back(key + "=" + run.values.back().toml);
      }
      if (plan.repeats > 1) {
        run.seed = seeds.empty() ? plan.first_seed + rep : seeds[std::size_t(rep)];
        if (is_prepare_key(plan.seed_key)) run.prepare_sets.push_back(plan.seed_key.substr(8) + "=" + std::to_string(run.seed));
        else run.sets.push_back(plan.seed_key + "=" + std::to_string(run.seed));
      }
      if (!rve_prefix.empty()) {  // run study: the material's preparation keys make its packing
        for (const auto& set : run.sets) {
          const std::string key = set.substr(0, set.find('='));
          if (key.rfind(rve_prefix, 0) == 0 && !is_run_time_rve_key(key.substr(rve_prefix.size())))
            run.prepare_sets.push_back(set);
        }
      }
      if (!plan.prepare.empty()) {
        auto it = std::find(plan.packing_sets.begin(), plan.packing_sets.end(), run.prepare_sets);
        if (it == plan.packing_sets.end()) it = plan.packing_sets.insert(it, run.prepare_sets);
        run.packing = int(it - plan.packing_sets.begin());
      }
      plan.runs.push_back(std::move(run));
    }
  }
  for (auto& run : plan.runs) run.weight = check_configuration(plan, run);
  return plan;
}

std::string study_plan_json(const StudyPlan& plan, const std::string& legacy_root) {
  const bool legacy = !legacy_root.empty();
  std::ostringstream j;
  j << "{\n  \"study_file\": " << json_string(plan.file) << ",\n  \"command\": " << json_string(plan.command)
    << ",\n  \"base\": " << json_string(plan.base) << ",\n  \"prepare\": " << json_string(plan.prepare)
    << ",\n  \"keys\": " << json_list(plan.keys) << ",\n  \"combine\": " << json_string(plan.combine)
    << ",\n  \"repeats\": " << plan.repeats << ",\n  \"seed_key\": " << json_string(plan.seed_key)
    << ",\n  \"quantities\": " << json_list(plan.quantities) << ",\n  \"blocks\": " << plan.blocks
    << ",\n  \"window\": [";
  for (std::size_t i = 0; i < plan.window.size(); ++i) j << (i ? ", " : "") << plan.window[i];
  j << "],\n  \"collapse\": [";
  for (std::size_t i = 0; i < plan.collapse.size(); ++i) j << (i ? ", " : "") << plan.collapse[i];
  j << "],\n  \"deposit_thickness\": " << plan.deposit_thickness
    << ",\n  \"profile_reference\": " << json_string(plan.profile_reference) << ",\n  \"runs\": [\n";
  for (std::size_t i = 0; i < plan.runs.size(); ++i) {
    const StudyRun& r = plan.runs[i];
    std::vector<std::string> v;
    for (const auto& x : r.values) v.push_back(x.toml);
    std::vector<std::string> sets = r.sets;
    const std::string packing = r.packing < 0 ? "" : study_packing_file(r.packing);
    if (legacy && r.packing >= 0) sets.push_back(study_packing_set(plan, (fs::path(legacy_root) / packing).string()));
    j << "    {\"name\": " << json_string(r.name) << ", \"configuration\": " << json_string(r.configuration)
      << ", \"values\": " << json_list(v) << ", \"repeat\": " << r.repeat << ", \"seed\": " << r.seed
      << ", \"reference\": " << (r.reference ? "true" : "false") << ", \"dir\": "
      << json_string(legacy ? (fs::path(legacy_root) / study_run_dir(r)).string() : study_run_dir(r));
    if (!legacy) j << ", \"packing\": " << json_string(packing);
    j << ", \"sets\": " << json_list(sets) << ", \"prepare_sets\": " << json_list(r.prepare_sets)
      << ", \"weight\": " << r.weight << "}" << (i + 1 < plan.runs.size() ? "," : "") << "\n";
  }
  j << "  ]\n}\n";
  return j.str();
}

namespace {

// The plan's lines that say what runs, without trailing commas. Not compared: the study file's own
// name (a copied study resumes from a copied study file) and what is extracted from the runs
// (quantities and their settings: scripts/study_report.py reads them anew each time), nor the
// runs' projected weights.
std::vector<std::string> lines_of(const std::string& text) {
  static const char* const kExtraction[] = {"study_file", "quantities", "window", "blocks", "collapse",
                                            "deposit_thickness", "profile_reference"};
  std::vector<std::string> out;
  std::stringstream in(text);
  for (std::string l; std::getline(in, l);) {
    const bool skip = std::any_of(std::begin(kExtraction), std::end(kExtraction), [&](const char* key) {
      return l.rfind("  \"" + std::string(key) + "\": ", 0) == 0;
    });
    if (skip) continue;
    if (l.size() && l.back() == ',') l.pop_back();
    // A run's weight is the ETA's projection, not what runs: a talus that projects otherwise resumes.
    if (const std::size_t w = l.find(", \"weight\": "); w != std::string::npos) l.erase(w, l.find('}', w) - w);
    out.push_back(l);
  }
  return out;
}

// The directory an older talus's plan was written in: its first run's absolute "dir" less /runs/NAME.
std::string legacy_root_of(const std::string& stored) {
  const std::string tag = "\"dir\": \"";
  const std::size_t at = stored.find(tag);
  if (at == std::string::npos || stored.compare(at + tag.size(), 1, "/") != 0) return "";
  const std::size_t end = stored.find('"', at + tag.size());
  const fs::path dir = stored.substr(at + tag.size(), end - at - tag.size());
  return dir.parent_path().filename() == "runs" ? dir.parent_path().parent_path().string() : "";
}

// "FILE:LINE: KEY: " of the first --set of the run on the plan line `now` that the stored line
// lacks (a changed value of a set or swept key), "" when the lines differ otherwise.
std::string changed_set_location(const StudyPlan& plan, const std::string& stored, const std::string& now) {
  for (const StudyRun& run : plan.runs) {
    if (now.find("{\"name\": " + json_string(run.name) + ",") == std::string::npos) continue;
    for (const auto& set : run.sets) {
      if (stored.find(json_string(set)) != std::string::npos) continue;
      const std::string key = set.substr(0, set.find('='));
      const auto line = plan.key_lines.find(key);
      return plan.file + (line == plan.key_lines.end() ? "" : ":" + std::to_string(line->second)) + ": " + key + ": ";
    }
  }
  return "";
}

}  // namespace

// Same header and the stored runs a prefix of the plan's: the study file only appended
// configurations (zip rows, e.g. the next angle of a bisection), which then run.
StoredPlan compare_stored_plan(const std::string& stored, const StudyPlan& plan) {
  StoredPlan r;
  r.legacy_root = legacy_root_of(stored);
  const auto old = lines_of(stored), now = lines_of(study_plan_json(plan, r.legacy_root));
  if (old == now) return r;
  std::size_t i = 0;  // the first line that differs
  while (i < old.size() && i < now.size() && old[i] == now[i]) ++i;
  // Lines: the header, "  "runs": [", one line per run, "  ]", "}".
  const auto runs_at = std::find(old.begin(), old.end(), "  \"runs\": [") - old.begin();
  const std::size_t old_end = old.size() >= 2 ? old.size() - 2 : 0;  // the line "  ]"
  if (runs_at < std::ptrdiff_t(old_end) && i >= old_end && now.size() > old.size()) {
    r.kind = StoredPlan::appended;
    r.appended_runs = now.size() - old.size();
    return r;
  }
  r.kind = StoredPlan::changed;
  r.difference = "stored: " + (i < old.size() ? old[i] : std::string("(end)")) +
                 "\n  now:    " + (i < now.size() ? now[i] : std::string("(end)"));
  if (i < old.size() && i < now.size()) r.key = changed_set_location(plan, old[i], now[i]);
  return r;
}

}  // namespace talus::app
