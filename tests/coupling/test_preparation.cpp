// RVE preparation: the prepared packing is static at p0 (checked by brute force,
// not by the preparation's own estimates), friction sets its density, its
// probe modulus lies between independent bounds, and its file round-trips
// exactly, refuses damage, and refuses a scene it was not made for.
#include <gtest/gtest.h>

#include <hdf5.h>

#include <cmath>
#include <cstdlib>
#include <filesystem>
#include <iomanip>
#include <iostream>

#include "coupling/io/prepared_packing_hdf5.hpp"
#include "coupling/prepared_packing_check.hpp"
#include "coupling/preparation_keys.hpp"
#include "coupling/rve_keys.hpp"
#include "coupling/rve_preparation.hpp"
#include "dem/io/rve_hdf5.hpp"
#include "tests/dem/same_state.hpp"
#include "tests/scratch_dir.hpp"
#include "tests/small_packing.hpp"

using namespace talus;
using namespace talus::coupling;
using dem::Mat3;
using dem::Rve;
using dem::Vec3;
namespace fs = std::filesystem;

namespace {

const scene::Schema& schema() {
  static const scene::Schema schema = [] {
    scene::Schema s("preparation test scenes");
    add_rve_keys(s, {});
    add_preparation_keys(s, {});
    return s;
  }();
  return schema;
}

// 100 spheres d in [0.8, 1.2] mm, linear contacts (kt = kn/2), friction 0.5 in the run.
const std::string kScene = std::string("\n[packing]\n") + talus::test::kSmallPackingKeys + R"([contact]
normal = "linear"
kn = 1.0e4
kt = 5.0e3
friction = 0.5
[damping]
coefficient = 0.02
[preparation]
pressure = 1.0e3
friction = 0.1
)";

scene::Scene test_scene(const std::vector<std::string>& sets = {}) {
  return scene::Scene::parse(schema(), kScene, "test scene", sets);
}

PreparedPacking prepare(const std::vector<std::string>& sets = {}) {
  const scene::Scene sc = test_scene(sets);
  PreparedPacking p = prepare_packing(read_packing(sc, ""), read_rve_params(sc, ""), read_preparation(sc, ""),
                                      [](const std::string& line) {
                                        if (std::getenv("TALUS_TEST_VERBOSE")) std::cerr << line << "\n";
                                      });
  p.keys = packing_keys(sc, "");
  return p;
}

const PreparedPacking& reference() {
  static const PreparedPacking p = prepare();
  return p;
}

double pressure_of(const dem::StressAverage& a) { return -(a.contact.trace() + a.reynolds.trace()) / 3.0; }

// Every touching pair of a diagonal box by minimum image over all pairs, with
// its linear-law force and the stored tangential spring: the oracle for the
// preparation's estimates.
struct Contact {
  std::size_t i, j;
  Vec3 branch;  // x_j - x_i through the image, m
  Vec3 force;   // on i from j, N
};

std::vector<Contact> contacts_by_brute_force(const PreparedPacking& p) {
  const dem::Rve::State& s = p.state;
  const auto& x = s.particles.x;
  const auto& r = s.particles.radius;
  std::vector<Contact> out;
  for (std::size_t i = 0; i < x.size(); ++i)
    for (std::size_t j = i + 1; j < x.size(); ++j) {
      Vec3 l = x[j] - x[i];
      for (int a = 0; a < 3; ++a) l[a] -= s.L(a, a) * std::round(l[a] / s.L(a, a));
      const double overlap = r[i] + r[j] - l.norm();
      if (overlap <= 0) continue;
      Vec3 ft = Vec3::Zero();
      for (const auto& h : s.history)
        if (h.i == i && h.j == j) ft = h.force;
      out.push_back({i, j, l, ft - p.params.contact.kn * overlap * l.normalized()});
    }
  return out;
}

}  // namespace

TEST(Preparation, PackingIsStaticAtTargetPressure) {
  const PreparedPacking& p = reference();
  const Mat3& L = p.state.L;
  ASSERT_TRUE(L.isDiagonal(0.0)) << "isotropic servo keeps the box a cuboid";
  ASSERT_EQ(p.state.Q, Mat3::Identity());
  // Pressure of the stored state, measured by the RVE itself (no time step).
  Rve rve = Rve::restore(p.params, p.state);
  const double p_now = pressure_of(rve.measure(Mat3::Zero()));
  EXPECT_NEAR(p_now / 1.0e3, 1.0, 0.02) << "issue 7: p within 2 % of p0";
  EXPECT_NEAR(p.pressure / 1.0e3, 1.0, 0.02);

  // Unbalanced ratio by brute force: net force of the contacts on each particle
  // over the mean contact force magnitude (normal + tangential).
  const auto contacts = contacts_by_brute_force(p);
  ASSERT_GT(contacts.size(), 150u);
  std::vector<Vec3> net(p.state.particles.size(), Vec3::Zero());
  double contact_sum = 0.0;
  Mat3 branch_force = Mat3::Zero();
  for (const Contact& c : contacts) {
    net[c.i] += c.force;
    net[c.j] -= c.force;
    contact_sum += c.force.norm();
    branch_force += c.branch * c.force.transpose();
  }
  double net_sum = 0.0;
  for (const Vec3& f : net) net_sum += f.norm();
  const double ratio = (net_sum / static_cast<double>(net.size())) / (contact_sum / static_cast<double>(contacts.size()));
  EXPECT_LT(ratio, 1e-3) << "the scene's preparation.unbalanced_ratio";
  // The brute-force network is the RVE's: same contact count and contact stress.
  EXPECT_EQ(contacts.size(), rve.contact_count());
  const Mat3 sigma_c = branch_force / (L(0, 0) * L(1, 1) * L(2, 2));
  EXPECT_NEAR(-sigma_c.trace() / 3.0 / p_now, 1.0, 1e-3) << "Reynolds part of a static packing is negligible";
  // What the file reports agrees with the brute force within the estimate's
  // error (mean contact force from the stress and an area-weighted diameter: a few %).
  EXPECT_NEAR(p.unbalanced_ratio / ratio, 1.0, 0.15);
  EXPECT_NEAR(p.coordination, 2.0 * static_cast<double>(contacts.size()) / static_cast<double>(net.size()), 1e-12);
  EXPECT_EQ(p.porosity, rve.porosity());
  EXPECT_DOUBLE_EQ(p.solid_density, 2650.0);
  EXPECT_EQ(p.params.contact.friction, 0.5) << "the run's friction, not the compaction's";
  // The state starts a run's clock.
  EXPECT_EQ(p.state.time, 0.0);
  EXPECT_EQ(p.state.steps, 0u);
  EXPECT_EQ(p.state.L0, p.state.L);
}

// Each packing also passes the check a read of its file makes (prepared_packing_check.cpp):
// its modulus is probed on the state as stored, so the reread probe gives it bitwise
// (probed on the live relaxed Rve, the friction 0.5 packing's came back 3e-5 apart, and
// talus run refused the file talus prepare had just written).
TEST(Preparation, LowerCompactionFrictionGivesDenserPacking) {
  const PreparedPacking loose = prepare({"preparation.friction=0.5"});
  const PreparedPacking dense = prepare({"preparation.friction=0.0"});
  const double middle = reference().porosity;  // friction 0.1
  std::cerr << "porosity at compaction friction 0, 0.1, 0.5: " << dense.porosity << ", " << middle << ", "
            << loose.porosity << "\n";
  EXPECT_LT(dense.porosity, middle);
  EXPECT_LT(middle, loose.porosity);
  for (const PreparedPacking* p : {&loose, &dense, &reference()}) {
    EXPECT_EQ(prepared_packing_disagreement(*p), "");
    EXPECT_EQ(measure_constrained_modulus(Rve::restore(p->params, p->state), p->dt, 1e-4), p->constrained_modulus);
  }
}

// Bounds on M that do not use the probe: from below the bulk modulus K of an
// isotropic strain of the same size on a copy (M = K + 4G/3 >= K for G >= 0);
// from above the affine (Voigt) modulus of the actual contact network,
// (1/V) sum |l|^2 (kn n_z^4 + kt n_z^2 (1 - n_z^2)): for elastic springs the
// affine field stores the most energy (minimum potential energy), sliding
// only lowers it; the prestress term is of order p/M ~ 1e-4, negligible.
TEST(Preparation, ProbeModulusLiesBetweenBulkAndAffineModuli) {
  const PreparedPacking& p = reference();
  const Mat3& L = p.state.L;
  const double V = L(0, 0) * L(1, 1) * L(2, 2);
  double affine = 0.0;
  for (const Contact& c : contacts_by_brute_force(p)) {
    const double nz = c.branch.z() / c.branch.norm();
    affine += c.branch.squaredNorm() *
              (p.params.contact.kn * std::pow(nz, 4) + p.params.contact.kt * nz * nz * (1.0 - nz * nz));
  }
  affine /= V;

  Rve rve = Rve::restore(p.params, p.state);
  const double t_c = 0.5 * M_PI * rve.critical_time_step();
  auto steps = [&](double contact_times) { return static_cast<int>(std::lround(contact_times * t_c / p.dt)); };
  const double before = pressure_of(rve.advance(Mat3::Zero(), p.dt, steps(10)));
  const double v0 = rve.volume();
  const int ramp = steps(50);
  rve.advance(-1e-4 / (ramp * p.dt) * Mat3::Identity(), p.dt, ramp);
  rve.advance(Mat3::Zero(), p.dt, steps(20));
  const double after = pressure_of(rve.advance(Mat3::Zero(), p.dt, steps(10)));
  const double bulk = (after - before) / -std::log(rve.volume() / v0);

  std::cerr << "bulk K = " << bulk << " Pa <= probe M = " << p.constrained_modulus << " Pa <= affine M = " << affine
            << " Pa\n";
  EXPECT_GT(p.constrained_modulus, bulk);
  EXPECT_LT(p.constrained_modulus, affine);
}

TEST(Preparation, StopsPastItsTimeBudgetNamingTheKey) {
  try {
    prepare({"preparation.max_time=0.002"});
    FAIL() << "a 2 ms budget cannot compact the packing";
  } catch (const PreparationError& e) {
    EXPECT_EQ(e.key, "preparation.max_time");
    EXPECT_NE(std::string(e.what()).find("preparation.max_time"), std::string::npos) << e.what();
    EXPECT_GE(e.reached.time, 0.002);
    EXPECT_EQ(e.reached.phase, "compaction");
  }
}

TEST(Preparation, RefusesATimeStepAboveTheCriticalOne) {
  try {
    prepare({"preparation.dt=1e-3"});
    FAIL() << "1 ms is far above the critical step of mm spheres";
  } catch (const PreparationError& e) {
    EXPECT_EQ(e.key, "preparation.dt");
    EXPECT_NE(std::string(e.what()).find("critical"), std::string::npos) << e.what();
  }
}

TEST(Preparation, RefusesADragThatOvershootsInOneStep) {
  try {
    prepare({"damping.coefficient=20.0"});  // the seed's value, for 0.2 m spheres
    FAIL() << "c dt / m is about 50 for a 0.8 mm sphere";
  } catch (const PreparationError& e) {
    EXPECT_EQ(e.key, "damping.coefficient");
    EXPECT_NE(std::string(e.what()).find("c dt / m"), std::string::npos) << e.what();
  }
}

TEST(PreparationKeys, AreValidatedByName) {
  try {
    test_scene({"preparation.pressure=-1.0"});
    FAIL();
  } catch (const scene::SceneError& e) {
    EXPECT_NE(std::string(e.what()).find("preparation.pressure"), std::string::npos) << e.what();
  }
  const PreparationSettings s = read_preparation(test_scene({"preparation.unbalanced_ratio=2e-4"}), "");
  EXPECT_EQ(s.pressure, 1.0e3);
  EXPECT_EQ(s.friction, 0.1);
  EXPECT_EQ(s.unbalanced_ratio, 2e-4);
  EXPECT_EQ(s.pressure_tolerance, 0.02);
}

namespace {

fs::path scratch(const std::string& name) {
  const fs::path dir = talus::test::scratch_dir("talus_test_coupling");
  fs::create_directories(dir);
  return dir / name;
}

// Writes `values` over the dataset `path` (of as many doubles) of an existing file.
void overwrite(const fs::path& file, const char* path, const std::vector<double>& values) {
  const hid_t f = H5Fopen(file.c_str(), H5F_ACC_RDWR, H5P_DEFAULT);
  ASSERT_GE(f, 0);
  const hid_t d = H5Dopen2(f, path, H5P_DEFAULT);
  ASSERT_GE(d, 0);
  H5Dwrite(d, H5T_NATIVE_DOUBLE, H5S_ALL, H5S_ALL, H5P_DEFAULT, values.data());
  H5Dclose(d);
  H5Fclose(f);
}

void unlink(const fs::path& file, const char* path) {
  const hid_t f = H5Fopen(file.c_str(), H5F_ACC_RDWR, H5P_DEFAULT);
  ASSERT_GE(f, 0);
  H5Ldelete(f, path, H5P_DEFAULT);
  H5Fclose(f);
}

std::string read_error(const fs::path& file) {
  try {
    io::read_prepared_packing(file.string());
  } catch (const io::PreparedPackingError& e) {
    return e.what();
  }
  return "";
}

}  // namespace

TEST(PreparedPackingFile, RoundTripIsExact) {
  const PreparedPacking& p = reference();
  const fs::path file = scratch("round_trip.h5");
  io::write_prepared_packing(file.string(), p);
  EXPECT_FALSE(fs::exists(file.string() + ".tmp"));
  const PreparedPacking q = io::read_prepared_packing(file.string());
  talus::test::expect_same_state(p.state, q.state);  // bit for bit, every field
  EXPECT_EQ(p.params.contact.kn, q.params.contact.kn);
  EXPECT_EQ(p.params.contact.friction, q.params.contact.friction);
  EXPECT_EQ(p.params.damping, q.params.damping);
  EXPECT_EQ(p.solid_density, q.solid_density);
  EXPECT_EQ(p.pressure, q.pressure);
  EXPECT_EQ(p.porosity, q.porosity);
  EXPECT_EQ(p.coordination, q.coordination);
  EXPECT_EQ(p.unbalanced_ratio, q.unbalanced_ratio);
  EXPECT_EQ(p.constrained_modulus, q.constrained_modulus);
  EXPECT_EQ(p.dt, q.dt);
  EXPECT_EQ(p.keys, q.keys);
  // The RVE read back continues exactly as the prepared one.
  Rve x = Rve::restore(p.params, p.state), y = Rve::restore(q.params, q.state);
  const Mat3 G = 0.1 * Mat3::Identity();
  EXPECT_EQ(x.advance(G, p.dt, 50).contact, y.advance(G, q.dt, 50).contact);
}

TEST(PreparedPackingFile, DamagedFilesAreRefusedWithTheirName) {
  const PreparedPacking& p = reference();
  const fs::path file = scratch("damaged.h5");
  EXPECT_NE(read_error(scratch("missing.h5")).find("does not exist"), std::string::npos);

  io::write_prepared_packing(file.string(), p);
  fs::resize_file(file, fs::file_size(file) / 2);
  const std::string truncated = read_error(file);
  EXPECT_NE(truncated.find(file.string()), std::string::npos) << truncated;

  io::write_prepared_packing(file.string(), p);
  overwrite(file, "measured/porosity", {1.5});
  const std::string porosity = read_error(file);
  EXPECT_NE(porosity.find("measured/porosity"), std::string::npos) << porosity;

  io::write_prepared_packing(file.string(), p);
  unlink(file, "keys");
  EXPECT_NE(read_error(file).find("'keys'"), std::string::npos) << read_error(file);

  io::write_prepared_packing(file.string(), p);
  unlink(file, "rve/particles/x");
  EXPECT_NE(read_error(file).find("particles/x"), std::string::npos) << read_error(file);

  io::write_prepared_packing(file.string(), p);
  overwrite(file, "rve/L", std::vector<double>(9, std::nan("")));  // caught by the RVE's own invariants
  EXPECT_NE(read_error(file).find("dataset 'L' is not finite"), std::string::npos) << read_error(file);

  // An RVE state file is not a prepared packing.
  dem::io::write_rve_file(file.string(), p.params, p.state);
  EXPECT_NE(read_error(file).find("format"), std::string::npos) << read_error(file);
}

namespace {

// Multiplies every value of the double dataset `path` of an existing file by `factor`.
void scale(const fs::path& file, const char* path, double factor) {
  const hid_t f = H5Fopen(file.c_str(), H5F_ACC_RDWR, H5P_DEFAULT);
  ASSERT_GE(f, 0);
  const hid_t d = H5Dopen2(f, path, H5P_DEFAULT);
  ASSERT_GE(d, 0);
  const hid_t space = H5Dget_space(d);
  std::vector<double> v(static_cast<std::size_t>(H5Sget_simple_extent_npoints(space)));
  H5Sclose(space);
  H5Dread(d, H5T_NATIVE_DOUBLE, H5S_ALL, H5S_ALL, H5P_DEFAULT, v.data());
  for (double& x : v) x *= factor;
  H5Dwrite(d, H5T_NATIVE_DOUBLE, H5S_ALL, H5S_ALL, H5P_DEFAULT, v.data());
  H5Dclose(d);
  H5Fclose(f);
}

}  // namespace

// Issue 12: the measured values are recomputed from the stored particles and lattice
// (porosity, solid density, pressure, the modulus probe), the particles checked against
// the recorded keys (diameter range, density). Each edit of the issue is refused by name.
TEST(PreparedPackingFile, MeasuredValuesAndParticlesAreRecomputed) {
  const PreparedPacking& p = reference();
  // The checks' own margins, against the genuine packing: the stored state's pressure
  // and the window mean the preparation stored (the pressure check allows the tolerance).
  Rve rve = Rve::restore(p.params, p.state);
  const double p_state = pressure_of(rve.measure(Mat3::Zero())), M = measure_constrained_modulus(rve, p.dt, 1e-4);
  std::cerr << "stored p " << p.pressure << " Pa, p of the stored state " << p_state << " Pa (" << std::setprecision(3)
            << std::abs(p_state / p.pressure - 1) << " apart); stored M " << std::setprecision(17)
            << p.constrained_modulus << " Pa, recomputed " << M << " Pa (" << std::setprecision(3)
            << std::abs(M / p.constrained_modulus - 1) << " apart)\n";
  EXPECT_NEAR(p_state / p.pressure, 1.0, 0.02) << "the check allows preparation.pressure_tolerance";
  EXPECT_NEAR(M / p.constrained_modulus, 1.0, 1e-6) << "the probe rerun from the stored state: the check's margin";
  const fs::path file = scratch("edited.h5");
  struct Edit {
    const char* dataset;
    double factor;
    const char* named;  // what the refusal names
  };
  for (const Edit& e : {Edit{"measured/porosity", 0.0, "measured/porosity"},
                        Edit{"measured/solid_density", 10.0, "measured/solid_density"},
                        Edit{"measured/constrained_modulus", 1e4, "measured/constrained_modulus"},
                        Edit{"measured/pressure", 1.5, "measured/pressure"},
                        Edit{"rve/particles/radius", 1.05, "diameter"},
                        Edit{"rve/particles/mass", 1.01, "material.density"},
                        Edit{"rve/history/force", 1e6, "'history' entry"}}) {  // springs past mu f_n
    io::write_prepared_packing(file.string(), p);
    if (e.factor == 0.0) overwrite(file, e.dataset, {0.9});  // porosity 0.9: a valid number, not this packing's
    else scale(file, e.dataset, e.factor);
    const std::string error = read_error(file);
    EXPECT_NE(error.find(e.named), std::string::npos) << e.dataset << " x " << e.factor << ": " << error;
    EXPECT_NE(error.find(file.string()), std::string::npos) << error;
  }
}

namespace {

// A run-like scene: the RVE keys under a per-type materials[] table.
const scene::Schema& material_schema() {
  static const scene::Schema schema = [] {
    scene::Schema s("material tables");
    s.add({.path = "materials[].name", .kind = scene::Kind::string, .required = true});
    s.add({.path = "materials[].type", .kind = scene::Kind::string, .required = true});
    const KeyScope scope{"materials[].rve.", "type", {"dem_rve"}};
    add_rve_keys(s, scope);
    add_preparation_keys(s, scope);
    return s;
  }();
  return schema;
}

const char* kMaterials = R"(
[[materials]]
name = "gravel"
type = "dem_rve"
[[materials]]
name = "sand"
type = "dem_rve"
[materials.rve.contact]
normal = "linear"
kn = 1.0e4
friction = 0.3
[materials.rve.preparation]
pressure = 2.0e3
)";

}  // namespace

TEST(PreparedPackingFile, RunMustMatchTheKeysItWasPreparedWith) {
  const scene::Scene made = scene::Scene::parse(material_schema(), kMaterials, "scene.toml");
  PreparedPacking p;
  p.keys = packing_keys(made, "materials.1.rve.");
  ASSERT_FALSE(p.keys.empty());
  EXPECT_NO_THROW(check_packing_matches(p, made, "materials.1.rve.", "sand.h5"));

  auto message = [&](const std::vector<std::string>& sets, const std::string& prefix) {
    try {
      check_packing_matches(p, scene::Scene::parse(material_schema(), kMaterials, "scene.toml", sets), prefix,
                            "sand.h5");
    } catch (const scene::SceneError& e) {
      return std::string(e.what());
    }
    return std::string();
  };
  const std::string kn = message({"materials.1.rve.contact.kn=2e4"}, "materials.1.rve.");
  EXPECT_NE(kn.find("materials.1.rve.contact.kn"), std::string::npos) << kn;
  EXPECT_NE(kn.find("is 20000 but the packing file sand.h5 was prepared with 10000"), std::string::npos) << kn;
  EXPECT_NE(kn.find("--set"), std::string::npos) << "names where the value came from: " << kn;
  const std::string p0 = message({"materials.1.rve.preparation.pressure=2.5e3"}, "materials.1.rve.");
  EXPECT_NE(p0.find("materials.1.rve.preparation.pressure"), std::string::npos) << p0;
  // Another material's defaults differ in the contact law.
  const std::string other = message({}, "materials.0.rve.");
  EXPECT_NE(other.find("materials.0.rve.contact.normal"), std::string::npos) << other;
  // A key the file records that this scene type does not have.
  p.keys.emplace_back("contact.rolling_friction", "0.1");
  const std::string extra = message({}, "materials.1.rve.");
  EXPECT_NE(extra.find("contact.rolling_friction"), std::string::npos) << extra;
}
