#include "scene/scene.hpp"

#include <algorithm>
#include <charconv>
#include <optional>
#include <cmath>
#include <filesystem>
#include <fstream>
#include <map>
#include <sstream>

#include <toml++/toml.h>

#include "scene/number_text.hpp"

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

// A schema path written the way a scene names it: every "[]" becomes the element
// index `indices` holds at that depth (0 past its end): "materials[].cone" -> "materials.0.cone".
std::string concrete_example(const std::string& schema_path, const std::vector<std::string>& indices = {}) {
  std::string out;
  std::size_t depth = 0;
  for (std::size_t i = 0; i < schema_path.size(); ++i) {
    if (schema_path.compare(i, 2, "[]") == 0) {
      out += "." + (depth < indices.size() ? indices[depth] : std::string("0"));
      ++depth, ++i;
    } else {
      out += schema_path[i];
    }
  }
  return out;
}

bool is_index(const std::string& s) {
  return !s.empty() && s.find_first_not_of("0123456789") == std::string::npos;
}

// The element number of an index segment; SIZE_MAX for one too long to be an index.
std::size_t index_of(const std::string& s) {
  std::size_t i = 0;
  const auto [end, ec] = std::from_chars(s.data(), s.data() + s.size(), i);
  return ec == std::errc() && end == s.data() + s.size() ? i : SIZE_MAX;
}

// "materials[]" is how the reference writes "every element"; a scene names one.
bool has_brackets(const std::string& path) { return path.find_first_of("[]") != std::string::npos; }

std::string brackets_message(const std::string& path) {
  return "'[]' is how docs/scene-keys.md writes every element of an array of tables; a scene names one "
         "element by its index, e.g. '" + concrete_example(path) + "'";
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

// Index segments of a concrete path, in order ("bodies.2.min" -> {"2"}).
std::vector<std::string> indices_of(const std::string& concrete_path) {
  std::vector<std::string> out;
  for (const std::string& part : split_path(concrete_path))
    if (is_index(part)) out.push_back(part);
  return out;
}

// " (did you mean 'x.y'?)" when a declared key is within two edits of `schema_path`,
// spelt with the element indices of `concrete_path` (a path a scene can hold).
std::string suggestion(const Schema& schema, const std::string& schema_path, const std::string& concrete_path) {
  const Key* best = nullptr;
  std::size_t best_distance = 3;
  for (const Key& k : schema.keys()) {
    const std::size_t d = edit_distance(k.path, schema_path);
    if (d < best_distance) best_distance = d, best = &k;
  }
  return best ? " (did you mean '" + concrete_example(best->path, indices_of(concrete_path)) + "'?)" : "";
}

// Text of a type-choosing value: a string as is, an integer in decimal.
std::optional<std::string> type_text(const toml::node& n) {
  if (auto str = n.value_exact<std::string>()) return *str;
  if (auto i = n.value_exact<int64_t>()) return std::to_string(*i);
  if (auto b = n.value_exact<bool>()) return *b ? "true" : "false";  // an effect's on/off switch
  return std::nullopt;
}

// Concrete path of `concrete_path`'s enclosing table whose schema form is `schema_prefix`
// ("materials.0" for "materials.0.rve.packing" and "materials[]").
std::string concrete_prefix(const std::string& concrete_path, const std::string& schema_prefix) {
  std::string concrete, abstract;
  if (schema_prefix.empty()) return "";
  for (const std::string& part : split_path(concrete_path)) {
    concrete += (concrete.empty() ? "" : ".") + part;
    abstract += is_index(part) ? "[]" : (abstract.empty() ? "" : ".") + part;
    if (abstract == schema_prefix) return concrete;
  }
  return concrete;
}

toml::node_view<toml::node> lookup(toml::table& root, const std::string& path) {
  toml::node_view<toml::node> view(root);
  for (const std::string& part : split_path(path)) {
    if (is_index(part) && view.is_array()) view = view[index_of(part)];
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

// True when `type` is a type the schema knows: one of the type key's choices, any value
// of a number (grid.dimension), or, for an open list of names (materials[].type, whose
// types register elsewhere), a type some key is declared for. An unknown one is a typo
// the type's own check reports ("unknown material type"), not a reason to call every
// key of the element misplaced.
bool declared_type(const Schema& schema, const std::string& type_path, const std::string& type) {
  const Key* decl = schema.find(type_path);
  if (!decl || decl->kind != Kind::string) return true;
  if (!decl->choices.empty()) return std::find(decl->choices.begin(), decl->choices.end(), type) != decl->choices.end();
  for (const Key& k : schema.keys())
    if (!k.for_types.empty() && std::find(k.for_types.begin(), k.for_types.end(), type) != k.for_types.end() &&
        schema.type_key_path(k) == type_path)
      return true;
  return false;
}

// The type that chooses whether per-type key `k` (at concrete `path`) belongs to the
// scene: the type key's value, or its declared default; nullopt when neither is known
// or no key is declared for it (the type key's own check reports those).
std::optional<std::string> chosen_type(const Schema& schema, toml::table& root, const Key& k,
                                       const std::string& path) {
  const std::string type_path = schema.type_key_path(k);
  // The table that holds the type key, and the type key's name in it: a relative type
  // key ("type", "grid.dimension") sits in an enclosing table of the key; a full path
  // with "[]" ("materials[].type") names its table itself.
  const bool full = k.type_key.find("[]") != std::string::npos;
  const auto dot = type_path.rfind('.');
  const std::string table = full ? type_path.substr(0, dot)
                            : type_path.size() > k.type_key.size()
                                ? type_path.substr(0, type_path.size() - k.type_key.size() - 1)
                                : "";
  const std::string leaf = full ? type_path.substr(dot + 1) : k.type_key;
  const std::string prefix = concrete_prefix(path, table);
  std::optional<std::string> type;
  if (auto view = lookup(root, prefix.empty() ? leaf : prefix + "." + leaf)) {
    type = type_text(*view.node());
  } else if (const Key* decl = schema.find(type_path); decl && !decl->default_value.empty()) {
    const toml::table parsed = toml::parse("v = " + decl->default_value);
    type = type_text(*parsed.get("v"));
  }
  if (type && !declared_type(schema, type_path, *type)) return std::nullopt;
  return type;
}

bool belongs(const Key& k, const std::string& type) {
  return std::find(k.for_types.begin(), k.for_types.end(), type) != k.for_types.end();
}

struct Checker {
  const Schema& schema;
  toml::table& root;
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
      if (has_brackets(key)) { error(cpath, v, brackets_message(apath)); continue; }
      if (const Key* decl = schema.find(apath)) {
        if (check_type(*decl, cpath, v)) check(*decl, cpath, v);
        continue;
      }
      if (schema.is_table(apath)) {
        if (v.is_table()) walk(*v.as_table(), cpath, apath);
        else error(cpath, v, v.is_array_of_tables() ? "expected one table [" + cpath + "], not an array of tables [[" + cpath + "]]"
                                                    : "expected a table [" + cpath + "]");
        continue;
      }
      if (schema.is_table(apath + "[]")) {
        if (!v.is_array_of_tables()) { error(cpath, v, "expected an array of tables [[" + cpath + "]]"); continue; }
        const auto& arr = *v.as_array();
        for (std::size_t i = 0; i < arr.size(); ++i)
          walk(*arr[i].as_table(), cpath + "." + std::to_string(i), apath + "[]");
        continue;
      }
      error(cpath, v, "unknown key" + suggestion(schema, apath, cpath) +
                          " (see docs/scene-keys.md for the keys this scene type takes)");
    }
  }

  // A per-type key given for an element of another type is an error naming the types that have it;
  // an effect's key given while its switch is off is an error naming the switch.
  bool check_type(const Key& k, const std::string& path, const toml::node& n) {
    return check_switch(k, path, n) && check_own_type(k, path, n);
  }

  bool check_switch(const Key& k, const std::string& path, const toml::node& n) {
    if (k.switched_on.empty()) return true;
    const Key cond = switch_condition(k);
    const auto value = chosen_type(schema, root, cond, path);
    if (!value || belongs(cond, *value)) return true;
    std::string on;
    for (const auto& t : k.switched_on) on += (on.empty() ? "" : " or ") + t;
    const std::string switch_path = concrete_example(schema.type_key_path(cond), indices_of(path));
    error(path, n, "is a key of an effect this scene does not declare: " + switch_path + " = " + *value +
                       " (remove the key, or set " + switch_path + " = " + on + ")");
    return false;
  }

  bool check_own_type(const Key& k, const std::string& path, const toml::node& n) {
    if (k.for_types.empty()) return true;
    const auto type = chosen_type(schema, root, k, path);
    if (!type || belongs(k, *type)) return true;
    std::string types;
    for (const auto& t : k.for_types) types += (types.empty() ? "" : ", ") + t;
    const std::string type_path = concrete_example(schema.type_key_path(k), indices_of(path));
    error(path, n, "belongs to " + k.type_key + " = " + types + " only, but " + type_path + " = " + *type +
                       " (remove it, or set " + type_path + " to " + (k.for_types.size() > 1 ? "one of those)" : types + ")"));
    return false;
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
      error(path, n, "value " + number_text(v) + " is out of range " + (k.min_exclusive ? "(" : "[") +
                         number_text(k.min) + ", " + number_text(k.max) + "] " + k.unit);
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

void apply_override(const Schema& schema, toml::table& root, const std::string& item) {
  const auto eq = item.find('=');
  if (eq == std::string::npos || eq == 0)
    throw SceneError("--set '" + item + "': expected key=value, e.g. --set loading.duration=2.0");
  const std::string path = item.substr(0, eq), literal = item.substr(eq + 1);
  if (has_brackets(path)) throw SceneError("--set " + path + ": " + brackets_message(path));
  if (!schema.find(abstract_path(path)))
    throw SceneError("--set: unknown key '" + path + "'" + suggestion(schema, abstract_path(path), path) +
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
      if (!is_index(part) || index_of(part) >= arr->size())
        throw SceneError("--set " + path + ": element " + part + " does not exist in the scene");
      next = &(*arr)[index_of(part)];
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
    if (auto* arr = next->as_array(); arr && i + 1 < parts.size() && is_index(parts[i + 1]))
      next = arr->get(index_of(parts[++i]));
    tbl = next ? next->as_table() : nullptr;
    if (!tbl) return;  // a type error elsewhere; reported by the checker
  }
  if (!tbl->contains(parts.back())) tbl->insert(parts.back(), *parsed.get("v"));
}

// "file:line" of the nearest enclosing table of `path` that the file wrote, else `name`.
std::string where_within(toml::table& root, std::string path, const std::string& name) {
  for (auto dot = path.rfind('.'); dot != std::string::npos; dot = path.rfind('.')) {
    path.resize(dot);
    if (auto view = lookup(root, path)) {
      const std::string w = where(*view.node());
      return w == "default" ? name : w;
    }
  }
  return name;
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
  // A directory, a device or an empty file would run the defaults: that is what
  // `talus` without arguments is for, so a named scene must be a file with keys.
  if (file.empty()) throw SceneError("no scene file given");
  std::error_code ec;
  if (!std::filesystem::exists(file, ec)) throw SceneError(file + ": no such scene file");
  if (!std::filesystem::is_regular_file(file, ec))
    throw SceneError(file + ": not a scene file (" +
                     (std::filesystem::is_directory(file, ec) ? "a directory" : "not a regular file") + ")");
  std::ifstream in(file);
  if (!in) throw SceneError(file + ": cannot open scene file");
  std::stringstream s;
  s << in.rdbuf();
  if (parse_text(s.str(), file).empty())
    throw SceneError(file + ": the scene file holds no keys (run `talus` without arguments for the default scene)");
  return parse(schema, s.str(), file, overrides);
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

  Checker checker{schema, *scene.table_, scene.set_paths_, {}};
  checker.walk(*scene.table_, "", "");
  for (const Key& k : schema.keys()) {
    std::vector<std::string> paths;
    expand(*scene.table_, k.path, paths);
    for (const auto& p : paths) {
      if (lookup(*scene.table_, p)) continue;
      if (!k.for_types.empty()) {  // required and defaulted only for the types that have it
        const auto type = chosen_type(schema, *scene.table_, k, p);
        if (!type || !belongs(k, *type)) continue;
      }
      if (!k.switched_on.empty()) {  // and only while its effect is switched on
        const Key cond = switch_condition(k);
        const auto value = chosen_type(schema, *scene.table_, cond, p);
        if (!value || !belongs(cond, *value)) continue;
      }
      if (k.required)
        checker.errors.push_back(where_within(*scene.table_, p, name) + ": key '" + p + "' is required: " + k.help +
                                 (type_note(k).empty() ? "" : " " + type_note(k)));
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

namespace {
// A leaf value as comparable text: numbers by their double value, exactly.
std::string leaf_text(const toml::node& n) {
  if (auto d = n.value_exact<double>()) return exact_number_text(*d);
  if (auto i = n.value_exact<int64_t>()) return exact_number_text(double(*i));
  if (auto b = n.value_exact<bool>()) return *b ? "true" : "false";
  if (auto str = n.value_exact<std::string>()) return "\"" + *str + "\"";
  if (const auto* arr = n.as_array()) {
    std::string out = "[";
    for (const auto& e : *arr) out += (out.size() > 1 ? ", " : "") + leaf_text(e);
    return out + "]";
  }
  return "(a date or time)";  // no scene key has that kind
}

// Every leaf of `table` (arrays of tables by element index) into `out`.
void flatten(const toml::table& table, const std::string& prefix, std::map<std::string, std::string>& out) {
  for (auto&& [k, v] : table) {
    const std::string path = prefix.empty() ? std::string(k.str()) : prefix + "." + std::string(k.str());
    if (const auto* t = v.as_table()) flatten(*t, path, out);
    else if (v.is_array_of_tables()) {
      const auto& arr = *v.as_array();
      for (std::size_t i = 0; i < arr.size(); ++i) flatten(*arr[i].as_table(), path + "." + std::to_string(i), out);
    } else {
      out[path] = leaf_text(v);
    }
  }
}
}  // namespace

std::vector<Scene::Difference> Scene::differences(const Scene& other,
                                                  const std::vector<std::string>& free_prefixes) const {
  std::map<std::string, std::string> here, there;
  flatten(*table_, "", here);
  flatten(*other.table_, "", there);
  for (const auto& [path, value] : there) here.try_emplace(path, "(not set)");
  std::vector<Difference> out;
  for (const auto& [path, value] : here) {
    bool free = false;
    for (const auto& p : free_prefixes) free = free || path.rfind(p, 0) == 0;
    const auto it = there.find(path);
    const std::string other_value = it == there.end() ? "(not set)" : it->second;
    if (!free && value != other_value) out.push_back({path, value, other_value});
  }
  return out;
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
