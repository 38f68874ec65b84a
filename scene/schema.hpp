// Scene-key declarations: every key a scene file may hold is declared once here
// (name, type, unit, range, default, help). The same declaration validates scenes
// and generates the scene-key reference (docs/scene-keys.md), so they never drift.
#pragma once

#include <limits>
#include <string>
#include <vector>

namespace talus::scene {

enum class Kind {
  real,       // floating point (a TOML integer is accepted and widened)
  integer,    // TOML integer only
  boolean,
  string,     // optionally restricted to `choices`
  real_list,  // array of numbers; `length` fixes its size when nonzero
  matrix3,    // 3x3 array of arrays of numbers, row i = first index
};

const char* kind_name(Kind kind);

struct Key {
  // Dotted path. A segment "name[]" stands for every element of an array of
  // tables, e.g. "bodies[].shape" matches bodies.0.shape, bodies.1.shape, ...
  std::string path;
  Kind kind = Kind::real;
  std::string unit = "-";
  std::string help;
  // TOML literal of the default ("2.0", "\"hertz\"", "[0.0, 0.0]"); empty = none.
  std::string default_value;
  bool required = false;
  double min = -std::numeric_limits<double>::infinity();  // numbers and list elements
  double max = std::numeric_limits<double>::infinity();
  bool min_exclusive = false;  // range is (min, max] instead of [min, max]
  std::vector<std::string> choices;  // allowed strings; empty = any
  std::size_t length = 0;            // real_list: required length, 0 = any
  // Per-type keys. `type_key` names the key whose value chooses the type, found like a
  // name in nested scopes: in the key's own table first, then in each enclosing table
  // ("type" for materials[].rve.packing is materials[].type; "grid.dimension" for
  // boundary.z_min.type is the root's grid.dimension). A type key with "[]" is a full
  // schema path ("materials[].type"): the key of that element, whatever lies between.
  std::string type_key;               // sibling key that chooses the element's type, e.g. "type" for materials[], "shape" for bodies[]
  std::vector<std::string> for_types; // the key belongs only to these values of type_key; empty = every type
  // Keys of an effect (design.md "Effects a scene declares"): the key belongs to the scene only while
  // its switch, found like type_key, has one of `switched_on` (e.g. contact.kt while contact.tangential
  // = history); otherwise it is refused naming the switch, and gets no default. Independent of type_key.
  std::string switch_key;
  std::vector<std::string> switched_on;
};

// An ordered collection of keys; the order is the order of the docs.
class Schema {
 public:
  explicit Schema(std::string title) : title_(std::move(title)) {}
  Schema& add(Key key);
  const Key* find(const std::string& schema_path) const;
  const std::vector<Key>& keys() const { return keys_; }
  const std::string& title() const { return title_; }
  // True when `prefix` (schema form) names a table or array of tables that holds keys.
  bool is_table(const std::string& schema_prefix) const;
  // Schema path of the key that chooses `key`'s type ("materials[].type"); "" when the
  // key belongs to every type. Throws std::logic_error when no enclosing table declares it.
  std::string type_key_path(const Key& key) const;

 private:
  std::string title_;
  std::vector<Key> keys_;
};

// "(type = a, b only)" for a per-type key, "" otherwise; an effect's key adds its switch.
std::string type_note(const Key& key);
// The switch condition of an effect's key as a per-type condition (type_key = switch_key,
// for_types = switched_on), so one lookup serves both; a key without a switch has none.
Key switch_condition(const Key& key);

// Markdown reference table of every key of `schema`.
std::string reference_markdown(const Schema& schema);

}  // namespace talus::scene
