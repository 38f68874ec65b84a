// Scene validation: every error names the key and where it was given.
#include <gtest/gtest.h>

#include <cmath>
#include <cstdlib>
#include <filesystem>
#include <fstream>

#include "scene/budget.hpp"
#include "scene/number_text.hpp"
#include "scene/scene.hpp"
#include "tests/scratch_dir.hpp"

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

// ---- per-type keys (Key::type_key / for_types) ----
namespace {
Schema typed_schema() {
  Schema s("typed scenes");
  s.add({.path = "grid.dimension", .kind = Kind::integer, .help = "2 or 3", .default_value = "2", .min = 2, .max = 3});
  s.add({.path = "boundary.z_min.type", .kind = Kind::string, .help = "z wall", .default_value = "\"slip\"",
         .type_key = "grid.dimension", .for_types = {"3"}});
  s.add({.path = "materials[].type", .kind = Kind::string, .help = "model", .required = true});
  s.add({.path = "materials[].stiffness", .kind = Kind::real, .help = "E", .required = true, .type_key = "type",
         .for_types = {"elastic", "plastic"}});
  s.add({.path = "materials[].friction", .kind = Kind::real, .help = "phi", .default_value = "30.0",
         .type_key = "type", .for_types = {"plastic"}});
  // A nested sub-table chosen by the type of the array element that holds it.
  s.add({.path = "materials[].rve.packing", .kind = Kind::string, .help = "packing file", .required = true,
         .type_key = "type", .for_types = {"rve"}});
  s.add({.path = "bodies[].shape", .kind = Kind::string, .help = "shape", .default_value = "\"box\"",
         .choices = {"box", "polygon"}});
  s.add({.path = "bodies[].vertices", .kind = Kind::real_list, .help = "polygon", .required = true,
         .type_key = "shape", .for_types = {"polygon"}});
  return s;
}

std::string typed_error(const std::string& text, const std::vector<std::string>& sets = {}) {
  try {
    Scene::parse(typed_schema(), text, "scene.toml", sets);
  } catch (const SceneError& e) {
    return e.what();
  }
  return "";
}
}  // namespace

TEST(SceneTypes, AKeyOfAnotherTypeIsAnErrorNamingKeyLineAndTypes) {
  const auto e = typed_error("[[materials]]\ntype = \"elastic\"\nstiffness = 1.0\nfriction = 20.0\n");
  EXPECT_NE(e.find("scene.toml:4: key 'materials.0.friction': belongs to type = plastic only"), std::string::npos) << e;
  EXPECT_NE(e.find("materials.0.type = elastic"), std::string::npos) << e;
  // The same through --set, and for the second element of the array.
  const auto s = typed_error("[[materials]]\ntype = \"plastic\"\nstiffness = 1.0\n[[materials]]\ntype = \"elastic\"\n"
                             "stiffness = 2.0\n",
                             {"materials.1.friction=25"});
  EXPECT_NE(s.find("--set: key 'materials.1.friction': belongs to type = plastic only"), std::string::npos) << s;
}

TEST(SceneTypes, AnUndeclaredTypeLeavesItsKeysToTheTypeCheck) {
  // "elastc" is a typo of the type, not a reason to call stiffness misplaced; the
  // material factory reports the unknown type. No per-type default or requirement applies.
  const Scene s = Scene::parse(typed_schema(), "[[materials]]\ntype = \"elastc\"\nstiffness = 1.0\n", "scene.toml");
  EXPECT_FALSE(s.has("materials.0.friction"));
}

TEST(SceneTypes, RequiredAndDefaultsApplyOnlyToTheTypesThatHaveTheKey) {
  const Scene s = Scene::parse(typed_schema(),
                               "[[materials]]\ntype = \"elastic\"\nstiffness = 1.0\n"
                               "[[materials]]\ntype = \"plastic\"\nstiffness = 2.0\n"
                               "[[materials]]\ntype = \"rve\"\nrve.packing = \"p.h5\"\n",
                               "scene.toml");
  EXPECT_FALSE(s.has("materials.0.friction"));
  EXPECT_DOUBLE_EQ(s.real("materials.1.friction"), 30.0);
  EXPECT_FALSE(s.has("materials.2.stiffness"));   // required only of elastic and plastic
  EXPECT_FALSE(s.has("boundary.z_min.type"));     // a 2D scene has no z faces
  EXPECT_EQ(s.to_toml().find("z_min"), std::string::npos);
  const auto e = typed_error("[[materials]]\ntype = \"plastic\"\n");
  EXPECT_NE(e.find("scene.toml:1: key 'materials.0.stiffness' is required"), std::string::npos) << e;
  EXPECT_NE(e.find("(type = elastic, plastic only)"), std::string::npos) << e;
}

TEST(SceneTypes, NestedSubTableIsChosenByTheTypeOfItsArrayElement) {
  const auto e = typed_error("[[materials]]\ntype = \"elastic\"\nstiffness = 1.0\n[materials.rve]\npacking = \"p.h5\"\n");
  EXPECT_NE(e.find("scene.toml:5: key 'materials.0.rve.packing': belongs to type = rve only"), std::string::npos) << e;
  EXPECT_NE(typed_error("[[materials]]\ntype = \"rve\"\n").find("materials.0.rve.packing' is required"),
            std::string::npos);
}

TEST(SceneTypes, RootLevelTypeKeyAndItsDefault) {
  // grid.dimension absent: its default 2 chooses, so z faces are refused...
  EXPECT_NE(typed_error("[boundary.z_min]\ntype = \"fixed\"\n").find("belongs to grid.dimension = 3 only"),
            std::string::npos);
  // ...and accepted, with their default, in 3D.
  const Scene s = Scene::parse(typed_schema(), "[grid]\ndimension = 3\n", "scene.toml");
  EXPECT_EQ(s.string("boundary.z_min.type"), "slip");
  // A default shape (box) has no vertices; a polygon must have them.
  EXPECT_NE(typed_error("[[bodies]]\nvertices = [0, 0, 1, 0, 0, 1]\n").find("belongs to shape = polygon only"),
            std::string::npos);
  EXPECT_NE(typed_error("[[bodies]]\nshape = \"polygon\"\n").find("bodies.0.vertices' is required"),
            std::string::npos);
}

TEST(SceneTypes, ReferenceSaysWhichTypesHaveAKey) {
  const auto md = reference_markdown(typed_schema());
  EXPECT_NE(md.find("(type = plastic only)"), std::string::npos) << md;
  EXPECT_NE(md.find("(grid.dimension = 3 only)"), std::string::npos) << md;
  const Schema schema = typed_schema();
  EXPECT_EQ(schema.type_key_path(*schema.find("materials[].rve.packing")), "materials[].type");
  EXPECT_EQ(schema.type_key_path(*schema.find("boundary.z_min.type")), "grid.dimension");
  Schema broken("broken");
  broken.add({.path = "a.b", .kind = Kind::real, .help = "x", .type_key = "kind", .for_types = {"k"}});
  EXPECT_THROW(broken.type_key_path(broken.keys().front()), std::logic_error);
}

// ---- keys of an effect (Key::switch_key / switched_on) ----
namespace {
Schema effect_schema() {
  Schema s("effect scenes");
  s.add({.path = "materials[].type", .kind = Kind::string, .help = "model", .required = true});
  s.add({.path = "materials[].stiffness", .kind = Kind::real, .help = "E", .default_value = "1.0", .type_key = "type",
         .for_types = {"elastic"}});
  s.add({.path = "materials[].contact.tangential", .kind = Kind::string, .help = "law", .default_value = "\"history\"",
         .choices = {"history", "none"}, .type_key = "type", .for_types = {"rve"}});
  // Both conditions at once: a key of the rve type and of the tangential effect.
  s.add({.path = "materials[].contact.kt", .kind = Kind::real, .help = "k_t", .default_value = "2.0",
         .type_key = "type", .for_types = {"rve"}, .switch_key = "tangential", .switched_on = {"history"}});
  s.add({.path = "effects.gravity", .kind = Kind::boolean, .help = "gravity acts", .default_value = "true"});
  s.add({.path = "gravity", .kind = Kind::real, .help = "g", .default_value = "-9.81", .switch_key = "effects.gravity",
         .switched_on = {"true"}});
  return s;
}
std::string effect_error(const std::string& text) {
  try {
    Scene::parse(effect_schema(), text, "scene.toml");
  } catch (const SceneError& e) {
    return e.what();
  }
  return "";
}
}  // namespace

TEST(SceneEffects, AKeyOfASwitchedOffEffectIsRefusedNamingTheSwitch) {
  const auto e = effect_error("[[materials]]\ntype = \"rve\"\ncontact.tangential = \"none\"\ncontact.kt = 1.0\n");
  EXPECT_NE(e.find("scene.toml:4: key 'materials.0.contact.kt': is a key of an effect this scene does not declare: "
                   "materials.0.contact.tangential = none (remove the key, or set materials.0.contact.tangential = history)"),
            std::string::npos) << e;
  const auto g = effect_error("effects.gravity = false\ngravity = -1.0\n");
  EXPECT_NE(g.find("scene.toml:2: key 'gravity'"), std::string::npos) << g;
  EXPECT_NE(g.find("effects.gravity = false"), std::string::npos) << g;
  // The type condition still holds on its own.
  const auto t = effect_error("[[materials]]\ntype = \"elastic\"\ncontact.kt = 1.0\n");
  EXPECT_NE(t.find("belongs to type = rve only"), std::string::npos) << t;
}

TEST(SceneEffects, DefaultsApplyOnlyWhileTheEffectIsOn) {
  const Scene on = Scene::parse(effect_schema(), "[[materials]]\ntype = \"rve\"\n", "scene.toml");
  EXPECT_DOUBLE_EQ(on.real("materials.0.contact.kt"), 2.0);  // the switch's default is on
  EXPECT_DOUBLE_EQ(on.real("gravity"), -9.81);
  const Scene off = Scene::parse(effect_schema(),
                                 "effects.gravity = false\n[[materials]]\ntype = \"rve\"\ncontact.tangential = \"none\"\n",
                                 "scene.toml");
  EXPECT_FALSE(off.has("materials.0.contact.kt"));
  EXPECT_FALSE(off.has("gravity"));
  const auto md = reference_markdown(effect_schema());
  EXPECT_NE(md.find("(type = rve only) (an effect: only while tangential = history)"), std::string::npos) << md;
}

// ---- the reference's "[]" notation and tables of the wrong shape ----
TEST(Scene, ReferenceNotationIsNotAKeyAndIsNeverStored) {
  const auto set = typed_error("[[materials]]\ntype = \"plastic\"\nstiffness = 1.0\n", {"materials[].friction=20"});
  EXPECT_NE(set.find("by its index, e.g. 'materials.0.friction'"), std::string::npos) << set;
  const auto file = typed_error("[[materials]]\ntype = \"plastic\"\nstiffness = 1.0\n[\"materials[]\"]\nfriction = 20.0\n");
  EXPECT_NE(file.find("scene.toml:4"), std::string::npos) << file;
  EXPECT_NE(file.find("by its index"), std::string::npos) << file;
  // A typo suggests the spelling a scene can hold, with the index the user gave.
  const auto typo = typed_error("[[materials]]\ntype = \"plastic\"\nstiffness = 1.0\n", {"materials.0.frction=2"});
  EXPECT_NE(typo.find("did you mean 'materials.0.friction'"), std::string::npos) << typo;
}

TEST(Scene, ArrayOfTablesWhereATableIsExpectedIsASceneError) {
  const auto e = error_of("[[packing]]\ncells = 6\n");
  EXPECT_NE(e.find("scene.toml:1: key 'packing': expected one table [packing], not an array of tables"),
            std::string::npos) << e;
  EXPECT_NE(error_of("packing = 3\n").find("expected a table [packing]"), std::string::npos);
  EXPECT_NE(error_of("[packing]\ncells = 6\n[bodies]\nmin = [0, 0]\n").find("expected an array of tables [[bodies]]"),
            std::string::npos);
}

// ---- not a scene ----
TEST(Scene, DirectoryDeviceAndEmptyFileAreNotScenes) {
  namespace fs = std::filesystem;
  const fs::path dir = talus::test::scratch_dir("talus_test_scene_not_a_scene");
  fs::create_directories(dir);
  const fs::path empty = dir / "empty.toml", comments = dir / "comments.toml";
  std::ofstream(empty).close();
  std::ofstream(comments) << "# only a comment\n\n";
  auto load_error = [](const std::string& file) {
    try {
      Scene::load(make_schema(), file);
    } catch (const SceneError& e) {
      return std::string(e.what());
    }
    return std::string();
  };
  EXPECT_NE(load_error(dir.string()).find("not a scene file (a directory)"), std::string::npos);
  EXPECT_NE(load_error("/dev/null").find("not a scene file (not a regular file)"), std::string::npos);
  EXPECT_NE(load_error(empty.string()).find("holds no keys"), std::string::npos);
  EXPECT_NE(load_error(comments.string()).find("holds no keys"), std::string::npos);
  EXPECT_NE(load_error((dir / "missing.toml").string()).find("no such scene file"), std::string::npos);
}

// ---- comparing two scenes (restart compatibility) ----
TEST(Scene, DifferencesNameEveryChangedKeyButTheFreeOnes) {
  const Scene a = Scene::parse(make_schema(), "[packing]\ncells = 6\n[[bodies]]\nmin = [0, 1]\n", "a.toml");
  const Scene b = Scene::parse(make_schema(), "[packing]\ncells = 6\n[[bodies]]\nmin = [0, 1.0]\n", "b.toml",
                               {"loading.duration=5"});
  EXPECT_TRUE(a.differences(b, {"loading."}).empty());  // 1 and 1.0 are the same number
  const auto d = a.differences(b, {});
  ASSERT_EQ(d.size(), 1u);
  EXPECT_EQ(d[0].path, "loading.duration");
  EXPECT_EQ(d[0].here, "20");
  EXPECT_EQ(d[0].there, "5");
  const Scene c = Scene::parse(make_schema(), "[packing]\ncells = 7\n[[bodies]]\nmin = [0, 1]\n[[bodies]]\nmin = [2, 3]\n",
                               "c.toml");
  const auto e = a.differences(c, {});
  ASSERT_EQ(e.size(), 3u);  // bodies.1.min, bodies.1.points_per_cell (only in c), packing.cells
  EXPECT_EQ(e[0].path, "bodies.1.min");
  EXPECT_EQ(e[0].here, "(not set)");
  EXPECT_EQ(e[2].path, "packing.cells");
}

// ---- numbers in messages ----
TEST(NumberText, GStyleAndLimitsThatHoldVerbatim) {
  EXPECT_EQ(number_text(3.688e-5), "3.688e-05");
  EXPECT_EQ(number_text(0.5), "0.5");
  EXPECT_EQ(number_text(1e15), "1e+15");
  EXPECT_EQ(exact_number_text(0.99), "0.99");
  EXPECT_EQ(std::strtod(exact_number_text(1.0 / 3.0).c_str(), nullptr), 1.0 / 3.0);
  // 3.68849e-05 printed to 4 digits rounds up to 3.688e-05 > 3.68799e-05: the limit text rounds down.
  for (double limit : {3.68799e-5, 3.6885e-5, 1.23456789e-3, 9.99999e-7, 2.0}) {
    const double up = std::strtod(upper_limit_text(limit).c_str(), nullptr);
    const double low = std::strtod(lower_limit_text(limit).c_str(), nullptr);
    EXPECT_LE(up, limit) << upper_limit_text(limit);
    EXPECT_GE(low, limit) << lower_limit_text(limit);
    EXPECT_NEAR(up, limit, 1e-3 * limit);  // 4 significant digits: within one unit in the last place
    EXPECT_NEAR(low, limit, 1e-3 * limit);
  }
  EXPECT_EQ(upper_limit_text(3.68799e-5), "3.687e-05");
  EXPECT_EQ(bytes_text(3.82e10), "38.2 GB");
}

// ---- work a run can never finish ----
TEST(Budget, WorkThatOverflowsOrIsZeroIsRefusedNamingTheKey) {
  const Scene s = Scene::parse(make_schema(), "[packing]\ncells = 6\n[[bodies]]\nmin = [0, 1]\n", "scene.toml");
  auto work_error = [&](double steps, double items) {
    try {
      check_work(s, "loading.duration", steps, items, "particle", "duration / dt");
    } catch (const SceneError& e) {
      return std::string(e.what());
    }
    return std::string();
  };
  EXPECT_EQ(work_error(1e6, 864), "");
  EXPECT_NE(work_error(2.7e19, 864).find("key 'loading.duration'"), std::string::npos);
  EXPECT_NE(work_error(2.7e19, 864).find("never finish"), std::string::npos);
  EXPECT_NE(work_error(1e13, 1e7).find("never finish"), std::string::npos);  // 1e20 particle-steps
  EXPECT_NE(work_error(0.0, 864).find("nothing to compute"), std::string::npos);
  EXPECT_NE(work_error(NAN, 864).find("nothing to compute"), std::string::npos);
  EXPECT_NE(work_error(INFINITY, 864).find("never finish"), std::string::npos);
  EXPECT_NE(check_work(s, "loading.duration", 5.4e5, 864, "particle", "x").find("4.666e+08 particle-steps"),
            std::string::npos);
}
