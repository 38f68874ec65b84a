#include "scene/schema.hpp"

#include "scene/number_text.hpp"

#include <cmath>
#include <sstream>
#include <stdexcept>

namespace talus::scene {

const char* kind_name(Kind kind) {
  switch (kind) {
    case Kind::real: return "real";
    case Kind::integer: return "integer";
    case Kind::boolean: return "boolean";
    case Kind::string: return "string";
    case Kind::real_list: return "list of reals";
    case Kind::matrix3: return "3x3 matrix";
  }
  return "?";
}

Schema& Schema::add(Key key) {
  if (find(key.path)) throw std::logic_error("scene key declared twice: " + key.path);
  keys_.push_back(std::move(key));
  return *this;
}

const Key* Schema::find(const std::string& schema_path) const {
  for (const Key& k : keys_)
    if (k.path == schema_path) return &k;
  return nullptr;
}

bool Schema::is_table(const std::string& schema_prefix) const {
  const std::string p = schema_prefix + ".";
  for (const Key& k : keys_)
    if (k.path.compare(0, p.size(), p) == 0) return true;
  return false;
}

std::string Schema::type_key_path(const Key& key) const {
  if (key.for_types.empty()) return "";
  if (key.type_key.empty()) throw std::logic_error("scene key " + key.path + " has for_types but no type_key");
  // A type key given as a full schema path ("materials[].type") is that key: a table in
  // between may have a key of the same name (materials[].rve.packing.type).
  if (key.type_key.find("[]") != std::string::npos && find(key.type_key)) return key.type_key;
  std::string table = key.path.substr(0, key.path.rfind('.') == std::string::npos ? 0 : key.path.rfind('.'));
  while (true) {
    const std::string candidate = table.empty() ? key.type_key : table + "." + key.type_key;
    if (candidate != key.path && find(candidate)) return candidate;
    if (table.empty()) break;
    const auto dot = table.rfind('.');
    table = dot == std::string::npos ? "" : table.substr(0, dot);
  }
  throw std::logic_error("scene key " + key.path + ": no enclosing table declares its type key '" + key.type_key + "'");
}

namespace {
std::string only_note(const std::string& key, const std::vector<std::string>& values) {
  std::string list;
  for (const auto& t : values) list += (list.empty() ? "" : ", ") + t;
  return "(" + key + " = " + list + " only)";
}
}  // namespace

std::string type_note(const Key& key) {
  std::string note = key.for_types.empty() ? "" : only_note(key.type_key, key.for_types);
  if (!key.switched_on.empty()) {  // the switch names a sibling (or enclosing) key, as a type key does
    std::string on;
    for (const auto& t : key.switched_on) on += (on.empty() ? "" : " or ") + t;
    note += (note.empty() ? "" : " ") + std::string("(an effect: only while ") + key.switch_key + " = " + on + ")";
  }
  return note;
}

Key switch_condition(const Key& key) {
  Key k = key;
  k.type_key = key.switch_key;
  k.for_types = key.switched_on;
  k.switch_key.clear();
  k.switched_on.clear();
  return k;
}

namespace {
std::string number(double v) { return number_text(v); }

std::string range_text(const Key& k) {
  if (k.kind == Kind::string) {
    std::string out;
    for (const auto& c : k.choices) out += (out.empty() ? "" : ", ") + ("`" + c + "`");
    return out.empty() ? "any" : "one of " + out;
  }
  if (k.kind == Kind::boolean) return "true, false";
  const bool lo = std::isfinite(k.min), hi = std::isfinite(k.max);
  std::string out;
  if (lo && hi) out = (k.min_exclusive ? "(" : "[") + number(k.min) + ", " + number(k.max) + "]";
  else if (lo) out = (k.min_exclusive ? "> " : "≥ ") + number(k.min);
  else if (hi) out = "≤ " + number(k.max);
  else out = "any";
  if (k.kind == Kind::real_list && k.length) out += ", " + std::to_string(k.length) + " values";
  return out;
}
}  // namespace

std::string reference_markdown(const Schema& schema) {
  std::ostringstream md;
  md << "## " << schema.title() << "\n\n"
     << "| key | type | unit | range | default | meaning |\n|---|---|---|---|---|---|\n";
  for (const Key& k : schema.keys()) {
    std::string def = k.required ? "**required**" : (k.default_value.empty() ? "—" : "`" + k.default_value + "`");
    md << "| `" << k.path << "` | " << kind_name(k.kind) << " | " << k.unit << " | " << range_text(k)
       << " | " << def << " | " << k.help << (type_note(k).empty() ? "" : " " + type_note(k)) << " |\n";
  }
  md << "\n";
  return md.str();
}

}  // namespace talus::scene
