// The RVE's effect keys (design.md "Effects a scene declares"): the defaults are the
// seed's physics, unchanged; a key of an effect the scene does not declare is refused
// naming the switch, under talus rve's top level and under a dem_rve material alike.
#include <gtest/gtest.h>

#include <string>

#include "coupling/dem_rve_keys.hpp"
#include "coupling/rve_effects.hpp"
#include "coupling/rve_keys.hpp"
#include "scene/scene.hpp"

namespace talus::coupling {
namespace {

scene::Schema top_level_schema() {
  scene::Schema s("talus rve keys");
  add_rve_keys(s, KeyScope{"", "", {}});
  return s;
}

scene::Schema material_schema() {
  scene::Schema s("dem_rve keys");
  s.add({.path = "materials[].type", .kind = scene::Kind::string, .help = "model", .required = true});
  add_dem_rve_keys(s);
  return s;
}

std::string error_of(const scene::Schema& schema, const std::string& text) {
  try {
    const scene::Scene sc = scene::Scene::parse(schema, text, "scene.toml");
    read_rve_params(sc, sc.has("materials.0.type") ? "materials.0.rve." : "");
  } catch (const scene::SceneError& e) {
    return e.what();
  }
  return "";
}

TEST(EffectKeys, DefaultsAreTheSeedPhysics) {
  const scene::Scene sc = scene::Scene::parse(top_level_schema(), "", "scene.toml");
  const dem::RveParams p = read_rve_params(sc, ""), seed;  // dem::RveParams{}: what every run had before
  EXPECT_EQ(rve_params_difference(p, seed, "", "the seed"), "");
  EXPECT_TRUE(p.rotation);
  EXPECT_TRUE(p.reynolds_stress);
  EXPECT_EQ(p.contact.rolling, "none");
  EXPECT_EQ(p.damping, 20.0);
  EXPECT_EQ(json_name_list(rve_effects_in_force(p)),
            "[\"rotation\", \"tangential_friction\", \"global_damping\", \"reynolds_stress\"]");
}

TEST(EffectKeys, AKeyOfAnUndeclaredEffectIsRefusedNamingTheSwitch) {
  const scene::Schema s = top_level_schema();
  const std::string kt = error_of(s, "[contact]\ntangential = \"none\"\nkt = 1e6\n");
  EXPECT_NE(kt.find("scene.toml:3: key 'contact.kt': is a key of an effect this scene does not declare: "
                    "contact.tangential = none (remove the key, or set contact.tangential = history)"),
            std::string::npos)
      << kt;
  for (const char* key : {"friction = 0.5", "tangential_damping = 1.0"})
    EXPECT_NE(error_of(s, std::string("[contact]\ntangential = \"none\"\n") + key + "\n").find("contact.tangential = none"),
              std::string::npos)
        << key;
  const std::string roll = error_of(s, "[contact]\nrolling_friction = 0.1\n");
  EXPECT_NE(roll.find("key 'contact.rolling_friction': is a key of an effect this scene does not declare: "
                      "contact.rolling = none"),
            std::string::npos)
      << roll;
  EXPECT_NE(error_of(s, "[contact]\nrolling_damping = 0.1\n").find("contact.rolling = none"), std::string::npos);
  const std::string damp = error_of(s, "[damping]\ntype = \"none\"\ncoefficient = 5.0\n");
  EXPECT_NE(damp.find("key 'damping.coefficient'"), std::string::npos) << damp;
  EXPECT_NE(damp.find("damping.type = none"), std::string::npos) << damp;
  EXPECT_NE(error_of(s, "[damping]\ntype = \"none\"\nreference = \"rest\"\n").find("damping.type = none"),
            std::string::npos);
  // Declared, an effect needs its keys: rolling resistance has no default mu_r.
  const std::string need = error_of(s, "[contact]\nrolling = \"elastic_plastic\"\n");
  EXPECT_NE(need.find("key 'contact.rolling_friction' is required"), std::string::npos) << need;
  // Rolling resistance of particles that do not rotate is no effect at all.
  const std::string spin = error_of(s, "[contact]\nrolling = \"elastic_plastic\"\nrolling_friction = 0.1\n"
                                       "[effects]\nrotation = false\n");
  EXPECT_NE(spin.find("contact.rolling"), std::string::npos) << spin;
  EXPECT_NE(spin.find("effects.rotation = false"), std::string::npos) << spin;
}

TEST(EffectKeys, TheSameUnderADemRveMaterial) {
  const std::string e = error_of(material_schema(), "[[materials]]\ntype = \"dem_rve\"\n[materials.rve.contact]\n"
                                                    "tangential = \"none\"\nkt = 1e6\n");
  EXPECT_NE(e.find("key 'materials.0.rve.contact.kt': is a key of an effect this scene does not declare: "
                   "materials.0.rve.contact.tangential = none"),
            std::string::npos)
      << e;
}

TEST(EffectKeys, DeclaredEffectsReachTheParameters) {
  const scene::Scene sc = scene::Scene::parse(top_level_schema(),
                                              "[contact]\ntangential = \"none\"\nrolling = \"elastic_plastic\"\n"
                                              "rolling_friction = 0.2\nrolling_damping = 0.3\n"
                                              "[damping]\ntype = \"none\"\n[effects]\nreynolds_stress = false\n",
                                              "scene.toml");
  const dem::RveParams p = read_rve_params(sc, "");
  EXPECT_EQ(p.contact.rolling, "elastic_plastic");
  EXPECT_EQ(p.contact.rolling_friction, 0.2);
  EXPECT_EQ(p.contact.rolling_damping, 0.3);
  EXPECT_EQ(p.damping, 0.0);
  EXPECT_FALSE(p.reynolds_stress);
  EXPECT_EQ(json_name_list(rve_effects_in_force(p)), "[\"rotation\", \"rolling_resistance\"]");
  // A checkpoint of the seed's laws does not continue under these.
  EXPECT_EQ(rve_params_difference(dem::RveParams{}, p, "", "the checkpoint"),
            "contact.tangential: the checkpoint was made with history, the scene says none");
  dem::RveParams q = p;
  q.contact.rolling_friction = 0.25;
  EXPECT_EQ(rve_params_difference(q, p, "", "the checkpoint"),
            "contact.rolling_friction: the checkpoint was made with 0.25, the scene says 0.2");
}

}  // namespace
}  // namespace talus::coupling
