// A validated scene: a TOML file plus `--set key=value` overrides, checked against
// a Schema, with every default filled in. Errors name the key and the file line.
#pragma once

#include <array>
#include <memory>
#include <stdexcept>
#include <string>
#include <vector>

#include "scene/schema.hpp"

namespace toml { inline namespace v3 { class table; } }

namespace talus::scene {

// Thrown for any bad scene input; what() lists every problem, one per line.
class SceneError : public std::runtime_error {
 public:
  using std::runtime_error::runtime_error;
};

using Matrix3 = std::array<std::array<double, 3>, 3>;

class Scene {
 public:
  // Reads `file` (a regular file holding at least one key), applies `overrides`
  // ("a.b=TOML value"), validates against `schema`, fills defaults.
  static Scene load(const Schema& schema, const std::string& file,
                    const std::vector<std::string>& overrides = {});
  // Same, from TOML text (embedded scenes, tests); `name` is used in messages.
  static Scene parse(const Schema& schema, const std::string& text, const std::string& name,
                     const std::vector<std::string>& overrides = {});

  Scene(const Scene&);
  Scene& operator=(const Scene&);
  Scene(Scene&&) noexcept;
  Scene& operator=(Scene&&) noexcept;
  ~Scene();

  // Concrete dotted paths; array elements by index: "bodies.0.shape".
  bool has(const std::string& path) const;
  double real(const std::string& path) const;
  long integer(const std::string& path) const;
  bool boolean(const std::string& path) const;
  std::string string(const std::string& path) const;
  std::vector<double> reals(const std::string& path) const;
  Matrix3 matrix3(const std::string& path) const;
  // Number of elements of an array of tables (0 when absent).
  std::size_t count(const std::string& path) const;
  // "file:line" where the key was given, "--set" or "default".
  std::string origin(const std::string& path) const;
  // Throws SceneError naming the key and its origin (for checks across keys).
  [[noreturn]] void fail(const std::string& path, const std::string& message) const;

  // Keys whose values differ between this scene and `other` (given in one and not in
  // the other counts), except those under `free_prefixes` (e.g. "time."): concrete
  // paths in order, with both values as text. An integer equals the same real.
  struct Difference {
    std::string path, here, there;
  };
  std::vector<Difference> differences(const Scene& other, const std::vector<std::string>& free_prefixes) const;

  const std::string& name() const { return name_; }
  // The full scene, defaults included, as TOML text (written beside results).
  std::string to_toml() const;

 private:
  Scene();
  std::string name_;
  std::unique_ptr<toml::table> table_;
  std::vector<std::string> set_paths_;  // keys given by --set
};

}  // namespace talus::scene
