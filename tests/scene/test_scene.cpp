// Scene validation: every error names the key and where it was given.
#include <gtest/gtest.h>

#include "scene/scene.hpp"

using namespace talus::scene;

namespace {
Schema make_schema() {
  Schema s("test scenes");
  s.add({.path = "loading.duration", .kind = Kind::real, .unit = "s", .help = "simulated time",
         .default_value = "20.0", .min = 0.0, .min_exclusive = true});
  s.add({.path = "loading.velocity_gradient", .kind = Kind::matrix3, .unit = "1/s", .help = "grad v",
         .default_value = "[[0,0,0.5],[0,0,0],[0,0,0]]"});
  s.add({.path = "packing.cells", .kind = Kind::integer, .help = "FCC cells", .required = true, .min = 1, .max = 100});
  s.add({.path = "contact.normal", .kind = Kind::string, .help = "normal law", .default_value = "\"hertz\"",
         .choices = {"hertz", "linear"}});
  s.add({.path = "bodies[].min", .kind = Kind::real_list, .unit = "m", .help = "corner", .required = true, .length = 2});
  s.add({.path = "bodies[].points_per_cell", .kind = Kind::integer, .help = "ppc", .default_value = "2", .min = 1});
  return s;
}

std::string error_of(const std::string& text, const std::vector<std::string>& sets = {}) {
  try {
    Scene::parse(make_schema(), text, "scene.toml", sets);
  } catch (const SceneError& e) {
    return e.what();
  }
  return "";
}
}  // namespace

TEST(Scene, FillsDefaultsAndReadsValues) {
  const Scene s = Scene::parse(make_schema(), "[packing]\ncells = 6\n[[bodies]]\nmin = [0, 1.5]\n", "scene.toml");
  EXPECT_EQ(s.integer("packing.cells"), 6);
  EXPECT_DOUBLE_EQ(s.real("loading.duration"), 20.0);
  EXPECT_EQ(s.string("contact.normal"), "hertz");
  EXPECT_DOUBLE_EQ(s.matrix3("loading.velocity_gradient")[0][2], 0.5);
  ASSERT_EQ(s.count("bodies"), 1u);
  EXPECT_DOUBLE_EQ(s.reals("bodies.0.min")[1], 1.5);
  EXPECT_EQ(s.integer("bodies.0.points_per_cell"), 2);
  EXPECT_EQ(s.origin("packing.cells"), "scene.toml:2");
}

TEST(Scene, UnknownKeyNamesKeyAndLine) {
  const auto e = error_of("[packing]\ncells = 6\n\n[loading]\nduraton = 2.0\n");
  EXPECT_NE(e.find("scene.toml:5"), std::string::npos) << e;
  EXPECT_NE(e.find("loading.duraton"), std::string::npos) << e;
}

TEST(Scene, UnknownKeySuggestsTheNearestDeclaredKey) {
  EXPECT_NE(error_of("[packing]\ncells = 6\n\n[loading]\nduraton = 2.0\n").find("did you mean 'loading.duration'"),
            std::string::npos);
  EXPECT_NE(error_of("[packing]\ncells = 6\n", {"loading.durations=1"}).find("did you mean 'loading.duration'"),
            std::string::npos);
  // Nothing near: no hint rather than a wrong one.
  EXPECT_EQ(error_of("[packing]\ncells = 6\nwhatever = 1\n").find("did you mean"), std::string::npos);
}

TEST(Scene, WrongTypeAndRangeAreErrors) {
  EXPECT_NE(error_of("[packing]\ncells = 6.5\n").find("expected an integer"), std::string::npos);
  const auto e = error_of("[packing]\ncells = 6\n[loading]\nduration = -1.0\n");
  EXPECT_NE(e.find("loading.duration"), std::string::npos) << e;
  EXPECT_NE(e.find("out of range"), std::string::npos) << e;
  EXPECT_NE(error_of("[packing]\ncells = 6\n[contact]\nnormal = \"hook\"\n").find("not one of"), std::string::npos);
  EXPECT_NE(error_of("[packing]\ncells = 6\n[loading]\nvelocity_gradient = [[0,0],[0,0]]\n").find("3x3"),
            std::string::npos);
}

TEST(Scene, MissingRequiredKeyIsAnError) {
  EXPECT_NE(error_of("").find("packing.cells' is required"), std::string::npos);
}

TEST(Scene, SetOverridesByDottedPath) {
  const Scene s = Scene::parse(make_schema(), "[packing]\ncells = 6\n", "scene.toml",
                               {"loading.duration=2.0", "contact.normal=linear",
                                "loading.velocity_gradient=[[0,0,0],[0,0,0],[1,0,0]]"});
  EXPECT_DOUBLE_EQ(s.real("loading.duration"), 2.0);
  EXPECT_EQ(s.string("contact.normal"), "linear");
  EXPECT_DOUBLE_EQ(s.matrix3("loading.velocity_gradient")[2][0], 1.0);
  EXPECT_EQ(s.origin("loading.duration"), "--set");
}

TEST(Scene, BadSetIsAnError) {
  EXPECT_NE(error_of("[packing]\ncells = 6\n", {"loading.dt=1e-5"}).find("unknown key 'loading.dt'"),
            std::string::npos);
  EXPECT_NE(error_of("[packing]\ncells = 6\n", {"loading.duration"}).find("key=value"), std::string::npos);
  EXPECT_NE(error_of("[packing]\ncells = 6\n", {"loading.duration=fast"}).find("expected a real"),
            std::string::npos);
}

TEST(Scene, SyntaxErrorNamesLine) {
  EXPECT_NE(error_of("[packing]\ncells = = 6\n").find("scene.toml:2"), std::string::npos);
}

TEST(Scene, ReferenceListsEveryKey) {
  const auto md = reference_markdown(make_schema());
  const Schema schema = make_schema();
  for (const auto& k : schema.keys()) EXPECT_NE(md.find("`" + k.path + "`"), std::string::npos) << k.path;
}
