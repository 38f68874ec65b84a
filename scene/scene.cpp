#include "scene/scene.hpp"

#include <algorithm>
#include <charconv>
#include <cmath>
#include <fstream>
#include <sstream>

#include <toml++/toml.h>

namespace talus::scene {

namespace {

std::vector<std::string> split_path(const std::string& path) {
  std::vector<std::string> parts;
  std::string cur;
  for (char c : path) {
    if (c == '.') { parts.push_back(cur); cur.clear(); }
    else cur += c;
  }
  parts.push_back(cur);
  return parts;
}

bool is_index(const std::string& s) {
  return !s.empty() && s.find_first_not_of("0123456789") == std::string::npos;
}

std::string where(const toml::node& node) {
  const auto& src = node.source();
  if (src.path && src.begin.line > 0)
    return *src.path + ":" + std::to_string(src.begin.line);
  if (src.path && *src.path == "--set") return "--set";
  return "default";
}

// Edit distance between two key paths, for "did you mean" hints on typos.
std::size_t edit_distance(const std::string& a, const std::string& b) {
  std::vector<std::size_t> row(b.size() + 1);
  for (std::size_t j = 0; j <= b.size(); ++j) row[j] = j;
  for (std::size_t i = 1; i <= a.size(); ++i) {
    std::size_t diag = row[0];
    row[0] = i;
    for (std::size_t j = 1; j <= b.size(); ++j) {
      const std::size_t up = row[j];
      row[j] = std::min({row[j] + 1, row[j - 1] + 1, diag + (a[i - 1] == b[j - 1] ? 0 : 1)});
      diag = up;
    }
  }
  return row[b.size()];
}

// " (did you mean 'x.y'?)" when a declared key is within two edits of `schema_path`.
std::string suggestion(const Schema& schema, const std::string& schema_path) {
  const Key* best = nullptr;
  std::size_t best_distance = 3;
  for (const Key& k : schema.keys()) {
    const std::size_t d = edit_distance(k.path, schema_path);
    if (d < best_distance) best_distance = d, best = &k;
  }
  return best ? " (did you mean '" + best->path + "'?)" : "";
}

struct Checker {
  const Schema& schema;
  const std::vector<std::string>& set_paths;
  std::vector<std::string> errors;

  void error(const std::string& path, const toml::node& node, const std::string& msg) {
    std::string origin = where(node);
    for (const auto& p : set_paths)
      if (p == path) origin = "--set";
    errors.push_back(origin + ": key '" + path + "': " + msg);
  }

  // Walks a table; `concrete` is the dotted path so far, `abstract` its schema form.
  void walk(const toml::table& table, const std::string& concrete, const std::string& abstract) {
    for (auto&& [k, v] : table) {
      const std::string key(k.str());
      const std::string cpath = concrete.empty() ? key : concrete + "." + key;
      const std::string apath = abstract.empty() ? key : abstract + "." + key;
      if (const Key* decl = schema.find(apath)) { check(*decl, cpath, v); continue; }
      if (v.is_table() && schema.is_table(apath)) { walk(*v.as_table(), cpath, apath); continue; }
      if (v.is_array_of_tables() && schema.is_table(apath + "[]")) {
        const auto& arr = *v.as_array();
        for (std::size_t i = 0; i < arr.size(); ++i)
          walk(*arr[i].as_table(), cpath + "." + std::to_string(i), apath + "[]");
        continue;
      }
      error(cpath, v, "unknown key" + suggestion(schema, apath) +
                          " (see docs/scene-keys.md for the keys this scene type takes)");
    }
  }

  bool number(const toml::node& n, double& out) {
    if (auto d = n.value_exact<double>()) { out = *d; return true; }
    if (auto i = n.value_exact<int64_t>()) { out = double(*i); return true; }
    return false;
  }

  void check_range(const Key& k, const std::string& path, const toml::node& n, double v) {
    if (!std::isfinite(v)) { error(path, n, "must be finite"); return; }
    const bool low = k.min_exclusive ? v <= k.min : v < k.min;
    if (low || v > k.max) {
      std::ostringstream s;
      s << "value " << v << " is out of range " << (k.min_exclusive ? "(" : "[") << k.min << ", " << k.max
        << "] " << k.unit;
      error(path, n, s.str());
    }
  }

  void check(const Key& k, const std::string& path, const toml::node& n) {
    double v = 0;
    switch (k.kind) {
      case Kind::real:
        if (!number(n, v)) return error(path, n, "expected a real number (" + k.unit + ")");
        return check_range(k, path, n, v);
      case Kind::integer:
        if (!n.is_integer()) return error(path, n, "expected an integer");
        return check_range(k, path, n, double(*n.value<int64_t>()));
      case Kind::boolean:
        if (!n.is_boolean()) return error(path, n, "expected true or false");
        return;
      case Kind::string: {
        if (!n.is_string()) return error(path, n, "expected a string");
        if (k.choices.empty()) return;
        const std::string s = *n.value<std::string>();
        for (const auto& c : k.choices)
          if (c == s) return;
        std::string list;
        for (const auto& c : k.choices) list += (list.empty() ? "" : ", ") + c;
        return error(path, n, "'" + s + "' is not one of: " + list);
      }
      case Kind::real_list: {
        if (!n.is_array()) return error(path, n, "expected an array of numbers");
        const auto& arr = *n.as_array();
        if (k.length && arr.size() != k.length)
          return error(path, n, "expected " + std::to_string(k.length) + " values, got " + std::to_string(arr.size()));
        for (const auto& e : arr) {
          if (!number(e, v)) return error(path, n, "expected an array of numbers");
          check_range(k, path, n, v);
        }
        return;
      }
      case Kind::matrix3: {
        const auto* rows = n.as_array();
        bool ok = rows && rows->size() == 3;
        for (std::size_t i = 0; ok && i < 3; ++i) {
          const auto* row = (*rows)[i].as_array();
          ok = row && row->size() == 3;
          for (std::size_t j = 0; ok && j < 3; ++j) {
            ok = number((*row)[j], v);
            if (ok) check_range(k, path, n, v);
          }
        }
        if (!ok) error(path, n, "expected a 3x3 matrix [[a,b,c],[d,e,f],[g,h,i]] (row i holds component i)");
        return;
      }
    }
  }
};

toml::table parse_text(const std::string& text, const std::string& name) {
  try {
    return toml::parse(text, name);
  } catch (const toml::parse_error& e) {
    std::ostringstream s;
    s << name << ":" << e.source().begin.line << ":" << e.source().begin.column << ": " << e.description();
    throw SceneError(s.str());
  }
}

toml::node_view<toml::node> lookup(toml::table& root, const std::string& path) {
  toml::node_view<toml::node> view(root);
  for (const std::string& part : split_path(path)) {
    if (is_index(part) && view.is_array()) view = view[std::stoul(part)];
    else view = view[part];
    if (!view) break;
  }
  return view;
}

// Schema form of a concrete path: numeric segments under arrays become "[]".
std::string abstract_path(const std::string& path) {
  std::string out;
  for (const std::string& part : split_path(path)) {
    if (is_index(part)) out += "[]";
    else out += (out.empty() ? "" : ".") + part;
  }
  return out;
}

void apply_override(const Schema& schema, toml::table& root, const std::string& item) {
  const auto eq = item.find('=');
  if (eq == std::string::npos || eq == 0)
    throw SceneError("--set '" + item + "': expected key=value, e.g. --set loading.duration=2.0");
  const std::string path = item.substr(0, eq), literal = item.substr(eq + 1);
  if (!schema.find(abstract_path(path)))
    throw SceneError("--set: unknown key '" + path + "'" + suggestion(schema, abstract_path(path)) +
                     " (see docs/scene-keys.md)");
  toml::table parsed;
  try {
    parsed = toml::parse("v = " + literal, std::string("--set"));
  } catch (const toml::parse_error&) {
    // A bare word is taken as a string: --set contact.normal=hertz
    try {
      parsed = toml::parse("v = \"" + literal + "\"", std::string("--set"));
    } catch (const toml::parse_error& e) {
      throw SceneError("--set " + path + ": cannot read '" + literal + "' as a TOML value: " +
                       std::string(e.description()));
    }
  }
  // Walk / create intermediate tables, then assign.
  const auto parts = split_path(path);
  toml::node* cur = &root;
  for (std::size_t i = 0; i + 1 < parts.size(); ++i) {
    const std::string& part = parts[i];
    toml::node* next = nullptr;
    if (auto* arr = cur->as_array()) {
      if (!is_index(part) || std::stoul(part) >= arr->size())
        throw SceneError("--set " + path + ": element " + part + " does not exist in the scene");
      next = &(*arr)[std::stoul(part)];
    } else if (auto* tbl = cur->as_table()) {
      if (!tbl->contains(part)) tbl->insert(part, toml::table{});
      next = tbl->get(part);
    }
    if (!next) throw SceneError("--set " + path + ": '" + part + "' is not a table in the scene");
    cur = next;
  }
  auto* tbl = cur->as_table();
  if (!tbl) throw SceneError("--set " + path + ": parent is not a table");
  tbl->insert_or_assign(parts.back(), *parsed.get("v"));
}

// Inserts `literal` at concrete `path` (intermediate tables created).
void insert_default(toml::table& root, const std::string& path, const std::string& literal) {
  auto parsed = toml::parse("v = " + literal, std::string("default"));
  const auto parts = split_path(path);
  toml::table* tbl = &root;
  for (std::size_t i = 0; i + 1 < parts.size(); ++i) {
    toml::node* next = tbl->get(parts[i]);
    if (!next) { tbl->insert(parts[i], toml::table{}); next = tbl->get(parts[i]); }
    if (auto* arr = next->as_array()) {
      next = arr->get(std::stoul(parts[++i]));
    }
    tbl = next ? next->as_table() : nullptr;
    if (!tbl) return;  // a type error elsewhere; reported by the checker
  }
  if (!tbl->contains(parts.back())) tbl->insert(parts.back(), *parsed.get("v"));
}

// Expands a schema path with "[]" segments into the concrete paths present in `root`.
void expand(toml::table& root, const std::string& schema_path, std::vector<std::string>& out) {
  const auto pos = schema_path.find("[]");
  if (pos == std::string::npos) { out.push_back(schema_path); return; }
  const std::string array_path = schema_path.substr(0, pos);
  const std::string rest = schema_path.substr(pos + 2);  // starts with "."
  auto view = lookup(root, array_path);
  if (!view.is_array()) return;
  for (std::size_t i = 0; i < view.as_array()->size(); ++i)
    expand(root, array_path + "." + std::to_string(i) + rest, out);
}

}  // namespace

Scene::Scene() : table_(std::make_unique<toml::table>()) {}
Scene::Scene(const Scene& o)
    : name_(o.name_), table_(std::make_unique<toml::table>(*o.table_)), set_paths_(o.set_paths_) {}
Scene& Scene::operator=(const Scene& o) {
  name_ = o.name_;
  table_ = std::make_unique<toml::table>(*o.table_);
  set_paths_ = o.set_paths_;
  return *this;
}
Scene::Scene(Scene&&) noexcept = default;
Scene& Scene::operator=(Scene&&) noexcept = default;
Scene::~Scene() = default;

Scene Scene::load(const Schema& schema, const std::string& file, const std::vector<std::string>& overrides) {
  std::string text;
  if (!file.empty()) {
    std::ifstream in(file);
    if (!in) throw SceneError(file + ": cannot open scene file");
    std::stringstream s;
    s << in.rdbuf();
    text = s.str();
  }
  return parse(schema, text, file.empty() ? "(defaults)" : file, overrides);
}

Scene Scene::parse(const Schema& schema, const std::string& text, const std::string& name,
                   const std::vector<std::string>& overrides) {
  Scene scene;
  scene.name_ = name;
  *scene.table_ = parse_text(text, name);
  for (const auto& o : overrides) {
    apply_override(schema, *scene.table_, o);
    scene.set_paths_.push_back(o.substr(0, o.find('=')));
  }

  Checker checker{schema, scene.set_paths_, {}};
  checker.walk(*scene.table_, "", "");
  for (const Key& k : schema.keys()) {
    std::vector<std::string> paths;
    expand(*scene.table_, k.path, paths);
    for (const auto& p : paths) {
      if (lookup(*scene.table_, p)) continue;
      if (k.required) checker.errors.push_back(name + ": key '" + p + "' is required: " + k.help);
      else if (!k.default_value.empty()) insert_default(*scene.table_, p, k.default_value);
    }
  }
  if (!checker.errors.empty()) {
    std::string all;
    for (const auto& e : checker.errors) all += (all.empty() ? "" : "\n") + e;
    throw SceneError(all);
  }
  return scene;
}

namespace {
const toml::node& need(toml::table& root, const std::string& path) {
  auto view = lookup(root, path);
  if (!view) throw SceneError("scene key '" + path + "' is not set");
  return *view.node();
}
}  // namespace

bool Scene::has(const std::string& path) const { return bool(lookup(*table_, path)); }

double Scene::real(const std::string& path) const {
  const auto& n = need(*table_, path);
  if (auto i = n.value_exact<int64_t>()) return double(*i);
  return *n.value<double>();
}
long Scene::integer(const std::string& path) const { return long(*need(*table_, path).value<int64_t>()); }
bool Scene::boolean(const std::string& path) const { return *need(*table_, path).value<bool>(); }
std::string Scene::string(const std::string& path) const { return *need(*table_, path).value<std::string>(); }

std::vector<double> Scene::reals(const std::string& path) const {
  std::vector<double> out;
  for (const auto& e : *need(*table_, path).as_array()) out.push_back(*e.value<double>());
  return out;
}

Matrix3 Scene::matrix3(const std::string& path) const {
  Matrix3 m{};
  const auto& rows = *need(*table_, path).as_array();
  for (std::size_t i = 0; i < 3; ++i)
    for (std::size_t j = 0; j < 3; ++j) m[i][j] = *(*rows[i].as_array())[j].value<double>();
  return m;
}

std::size_t Scene::count(const std::string& path) const {
  auto view = lookup(*table_, path);
  return view.is_array() ? view.as_array()->size() : 0;
}

std::string Scene::origin(const std::string& path) const {
  for (const auto& p : set_paths_)
    if (p == path) return "--set";
  auto view = lookup(*table_, path);
  return view ? where(*view.node()) : name_;
}

void Scene::fail(const std::string& path, const std::string& message) const {
  throw SceneError(origin(path) + ": key '" + path + "': " + message);
}

std::string Scene::to_toml() const {
  std::ostringstream s;
  s << *table_ << "\n";
  return s.str();
}

namespace {
std::string shortest(double v) {
  char buf[32];
  const auto end = std::to_chars(buf, buf + sizeof buf, v).ptr;
  return std::string(buf, end);
}
}  // namespace

std::string value_text(const Scene& s, const std::string& path, Kind kind) {
  switch (kind) {
    case Kind::real: return shortest(s.real(path));
    case Kind::integer: return std::to_string(s.integer(path));
    case Kind::boolean: return s.boolean(path) ? "true" : "false";
    case Kind::string: return "\"" + s.string(path) + "\"";
    case Kind::real_list: {
      std::string t = "[";
      for (double v : s.reals(path)) t += (t.size() > 1 ? ", " : "") + shortest(v);
      return t + "]";
    }
    case Kind::matrix3: {
      std::string t = "[";
      for (const auto& row : s.matrix3(path)) {
        t += t.size() > 1 ? ", [" : "[";
        for (std::size_t c = 0; c < 3; ++c) t += (c ? ", " : "") + shortest(row[c]);
        t += "]";
      }
      return t + "]";
    }
  }
  return "?";
}

}  // namespace talus::scene
