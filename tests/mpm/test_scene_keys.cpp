// The MPM scene keys as scenes meet them: each material and body type takes its own
// keys (a key of another type is an error naming it and its line), 2D scenes have no
// z faces, degenerate polygons and grids that cannot fit in memory are refused.
#include <gtest/gtest.h>

#include <sys/resource.h>

#include <algorithm>
#include <string>

#include "mpm/build_solver.hpp"
#include "mpm/point_generation.hpp"
#include "mpm/scene_keys.hpp"
#include "scene/scene.hpp"

using namespace talus;

namespace {

const std::string kGrid = "[grid]\norigin = [0.0, 0.0]\nspacing = [0.1]\ncells = [10, 10]\n";
const std::string kElastic =
    "[[materials]]\nname = \"rock\"\ntype = \"linear_elastic\"\nyoungs_modulus = 1e7\npoisson_ratio = 0.3\n";
const std::string kBox = "[[bodies]]\nmin = [0.0, 0.0]\nmax = [0.5, 0.5]\nmaterial = \"rock\"\ndensity = 1000.0\n";

scene::Scene parse(const std::string& text, const std::vector<std::string>& sets = {}) {
  return scene::Scene::parse(mpm::scene_schema(), text, "scene.toml", sets);
}

// The message of the SceneError that reading and building `text` throws ("" if none).
std::string error_of(const std::string& text, const std::vector<std::string>& sets = {}) {
  try {
    const scene::Scene sc = parse(text, sets);
    mpm::build_solver(sc);
  } catch (const scene::SceneError& e) {
    return e.what();
  }
  return "";
}

std::string polygon_scene(const std::string& vertices) {
  return kGrid + kElastic + "[[bodies]]\nshape = \"polygon\"\nvertices = " + vertices +
         "\nmaterial = \"rock\"\ndensity = 1000.0\n";
}

}  // namespace

TEST(SceneKeys, EveryPerTypeKeyFindsTheKeyThatChoosesItsType) {
  const scene::Schema& s = mpm::scene_schema();
  int typed = 0;
  for (const scene::Key& k : s.keys())
    if (!k.for_types.empty()) {
      EXPECT_NO_THROW(s.type_key_path(k)) << k.path;
      ++typed;
    }
  EXPECT_GE(typed, 14);  // 4 z-face keys, 7 material keys, 3 body keys
}

TEST(SceneKeys, AMaterialKeyOfAnotherTypeIsAnError) {
  const std::string e = error_of(kGrid + kElastic + "friction_angle = 30.0\n" + kBox);
  EXPECT_NE(e.find("scene.toml:10: key 'materials.0.friction_angle': belongs to type = drucker_prager only, but "
                   "materials.0.type = linear_elastic"),
            std::string::npos)
      << e;
  EXPECT_NE(error_of(kGrid + kElastic + kBox, {"materials.0.cohesion=10"}).find("--set: key 'materials.0.cohesion'"),
            std::string::npos);
}

TEST(SceneKeys, DruckerPragerGetsItsDefaultsAndNeedsItsFrictionAngle) {
  const std::string dp =
      "[[materials]]\nname = \"rock\"\ntype = \"drucker_prager\"\nyoungs_modulus = 1e7\npoisson_ratio = 0.3\n";
  const std::string e = error_of(kGrid + dp + kBox);
  EXPECT_NE(e.find("key 'materials.0.friction_angle' is required"), std::string::npos) << e;
  const scene::Scene sc = parse(kGrid + dp + "friction_angle = 30.0\n" + kBox);
  EXPECT_DOUBLE_EQ(sc.real("materials.0.cohesion"), 0.0);
  EXPECT_EQ(sc.string("materials.0.cone"), "plane_strain");
  // The elastic material of the same file gets none of them.
  const scene::Scene el = parse(kGrid + kElastic + kBox);
  EXPECT_FALSE(el.has("materials.0.cohesion"));
  EXPECT_EQ(el.to_toml().find("cone"), std::string::npos);
}

TEST(SceneKeys, BodyGeometryKeysBelongToTheirShape) {
  EXPECT_NE(error_of(kGrid + kElastic + kBox + "vertices = [0, 0, 1, 0, 0, 1]\n")
                .find("key 'bodies.0.vertices': belongs to shape = polygon only"),
            std::string::npos);
  EXPECT_NE(error_of(polygon_scene("[0.1, 0.1, 0.5, 0.1, 0.1, 0.5]") + "min = [0.0, 0.0]\n")
                .find("key 'bodies.0.min': belongs to shape = box only"),
            std::string::npos);
  EXPECT_NE(error_of(kGrid + kElastic + "[[bodies]]\nmin = [0.0, 0.0]\nmaterial = \"rock\"\ndensity = 1.0\n")
                .find("key 'bodies.0.max' is required"),
            std::string::npos);
}

TEST(SceneKeys, ZFacesExistIn3DOnly) {
  const std::string e = error_of(kGrid + "[boundary]\nz_min = { type = \"fixed\" }\n" + kElastic + kBox);
  EXPECT_NE(e.find("key 'boundary.z_min.type': belongs to grid.dimension = 3 only, but grid.dimension = 2"),
            std::string::npos)
      << e;
  EXPECT_EQ(parse(kGrid + kElastic + kBox).to_toml().find("z_min"), std::string::npos);
  const scene::Scene three = parse(
      "[grid]\ndimension = 3\norigin = [0.0, 0.0, 0.0]\nspacing = [0.1]\ncells = [4, 4, 4]\n"
      "[boundary]\nz_min = { type = \"fixed\" }\n" +
      kElastic + "[[bodies]]\nmin = [0.0, 0.0, 0.0]\nmax = [0.2, 0.2, 0.2]\nmaterial = \"rock\"\ndensity = 1.0\n");
  EXPECT_EQ(three.string("boundary.z_min.type"), "fixed");
  EXPECT_EQ(three.string("boundary.z_max.type"), "slip");
}

TEST(SceneKeys, DegeneratePolygonsAreRefused) {
  EXPECT_EQ(error_of(polygon_scene("[0.1, 0.1, 0.5, 0.1, 0.1, 0.5]")), "");
  // Collinear: zero area (today 9 points and 0.4 kg).
  EXPECT_NE(error_of(polygon_scene("[0.1, 0.1, 0.3, 0.3, 0.5, 0.5]")).find("zero area"), std::string::npos);
  // A bow tie: edges 0 and 2 cross.
  const std::string bow = error_of(polygon_scene("[0.1, 0.1, 0.5, 0.5, 0.5, 0.1, 0.1, 0.5]"));
  EXPECT_NE(bow.find("key 'bodies.0.vertices'"), std::string::npos) << bow;
  EXPECT_NE(bow.find("edges 0 and 2 cross"), std::string::npos) << bow;
  // A spike folding back along its own edge, and a repeated vertex.
  EXPECT_NE(error_of(polygon_scene("[0.1, 0.1, 0.5, 0.1, 0.3, 0.1, 0.3, 0.5]")).find("edges 0 and 2 cross or touch"),
            std::string::npos);
  EXPECT_NE(error_of(polygon_scene("[0.1, 0.1, 0.5, 0.1, 0.5, 0.1, 0.1, 0.5]")).find("coincide"), std::string::npos);
}

TEST(SceneKeys, PolygonDefectAgainstHandMadeCases) {
  EXPECT_EQ(mpm::polygon_defect({0, 0, 2, 0, 2, 1, 1, 2, 0, 1}), "");  // convex pentagon
  EXPECT_EQ(mpm::polygon_defect({0, 0, 4, 0, 4, 4, 2, 1, 0, 4}), "");  // concave (an arrow head)
  EXPECT_EQ(mpm::polygon_defect({0, 0, 0, 4, 4, 4, 4, 0}), "");        // clockwise square
  // A vertex touching a non-adjacent edge is not simple either.
  EXPECT_NE(mpm::polygon_defect({0, 0, 4, 0, 4, 4, 2, 0, 0, 4}).find("cross"), std::string::npos);
}

TEST(SceneKeys, WhatCannotFitInMemoryIsRefusedWithTheFigure) {
  // A 4 GB address-space limit for this test alone, so the outcome does not depend on the machine.
  rlimit saved{};
  ASSERT_EQ(getrlimit(RLIMIT_AS, &saved), 0);
  rlimit tight = saved;
  tight.rlim_cur = std::min<rlim_t>(saved.rlim_max, rlim_t{4} << 30);
  ASSERT_EQ(setrlimit(RLIMIT_AS, &tight), 0);
  const std::string e = error_of(kGrid + kElastic + kBox, {"grid.cells=[20000, 20000]"});
  // Material points: one body filling a 500 x 500 grid at 8 points per cell per direction (1.6e7 points).
  const std::string p = error_of(kGrid + kElastic +
                                     "[[bodies]]\nmin = [0.0, 0.0]\nmax = [500.0, 500.0]\nmaterial = \"rock\"\n"
                                     "density = 1.0\npoints_per_cell = 8\n",
                                 {"grid.cells=[500, 500]", "grid.spacing=[1.0]"});
  ASSERT_EQ(setrlimit(RLIMIT_AS, &saved), 0);
  EXPECT_NE(e.find("key 'grid.cells': the grid of 4.0012e+08 nodes needs about"), std::string::npos) << e;
  EXPECT_NE(e.find("GB of memory, more than the"), std::string::npos) << e;
  EXPECT_NE(p.find("key 'bodies.0.points_per_cell': up to 1.6008e+07 material points"), std::string::npos) << p;
}

TEST(SceneKeys, AMistypedMaterialTypeIsReportedAsSuchNotAsMisplacedKeys) {
  const std::string e = error_of(kGrid + kElastic + kBox, {"materials.0.type=linear_elastc"});
  EXPECT_NE(e.find("unknown material type 'linear_elastc'"), std::string::npos) << e;
  EXPECT_EQ(e.find("belongs to"), std::string::npos) << e;
}

// A material name names files (packing_<name>.h5): a path, a newline or a quote in it
// is refused naming the key (issue 12: "x/../../../../escape" wrote outside the output
// folder); ordinary names pass.
TEST(SceneKeys, AMaterialNameIsANameNotAPath) {
  for (const std::string name : {"x/../../../../escape", "..", ".hidden", "a\\nb", "quo\\\"te", "it's", "a b"}) {
    const std::string toml = "\"" + name + "\"";
    const std::string e = error_of(kGrid + kElastic + kBox, {"materials.0.name=" + toml, "bodies.0.material=" + toml});
    EXPECT_NE(e.find("key 'materials.0.name': '"), std::string::npos) << name << ": " << e;
    EXPECT_NE(e.find("is not a name"), std::string::npos) << name << ": " << e;
  }
  for (const std::string name : {"rock", "sand_2", "fine-sand", "k0.5"})
    EXPECT_EQ(error_of(kGrid + kElastic + kBox, {"materials.0.name=\"" + name + "\"", "bodies.0.material=\"" + name + "\""}), "")
        << name;
}

// ---- MPM effects (design.md "Effects a scene declares") ----

TEST(SceneKeys, GravityKeyOfASceneWithoutGravityIsRefusedNamingTheSwitch) {
  const std::string e = error_of(kGrid + "[effects]\ngravity = false\n[mpm]\ngravity = [0.0, -1.0]\n" + kElastic + kBox);
  EXPECT_NE(e.find("key 'mpm.gravity': is a key of an effect this scene does not declare: effects.gravity = false "
                   "(remove the key, or set effects.gravity = true)"),
            std::string::npos)
      << e;
}

TEST(SceneKeys, WallFrictionBelongsToAFrictionWall) {
  const std::string e = error_of(kGrid + "[boundary]\nx_min = { type = \"slip\", friction = 0.3 }\n" + kElastic + kBox);
  EXPECT_NE(e.find("key 'boundary.x_min.friction': is a key of an effect this scene does not declare: "
                   "boundary.x_min.type = slip"),
            std::string::npos)
      << e;
  EXPECT_EQ(error_of(kGrid + "[boundary]\nx_min = { type = \"friction\", friction = 0.3 }\n" + kElastic + kBox), "");
}

// A stress-free elastic block with free walls falls freely: every point's velocity is
// g t exactly (uniform motion leaves the stress at zero); without gravity it stays at rest.
TEST(SceneKeys, GravitySwitchedOffIsNotComputed) {
  const std::string free_walls =
      "[boundary]\nx_min = { type = \"free\" }\nx_max = { type = \"free\" }\ny_min = { type = \"free\" }\n"
      "y_max = { type = \"free\" }\n[mpm]\nflip = 1.0\n";
  const std::string block =
      "[[bodies]]\nmin = [0.3, 0.5]\nmax = [0.7, 0.9]\nmaterial = \"rock\"\ndensity = 1000.0\n";
  for (const bool on : {true, false}) {
    const scene::Scene sc = parse(kGrid + free_walls + "[effects]\ngravity = " + (on ? "true" : "false") + "\n" +
                                  kElastic + block);
    auto solver = mpm::build_solver_of<2>(sc);
    EXPECT_EQ(solver->settings().with_gravity, on);
    for (int s = 0; s < 5; ++s) solver->step();
    const double t = solver->time(), g = on ? -9.81 : 0.0;
    for (std::size_t p = 0; p < solver->points().size(); ++p) {
      ASSERT_NEAR(solver->points().v(p)[1], g * t, 1e-12) << p;  // round-off of a few sums of g dt
      ASSERT_NEAR(solver->points().v(p)[0], 0.0, 1e-12);
    }
  }
}
