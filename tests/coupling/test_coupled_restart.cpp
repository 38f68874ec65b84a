// Issue 12: a coupled checkpoint is read as strictly as a scene. Each point's record
// must agree with its RVE image (volume and F against the RVE's lattice and the
// packing's, the mass against the packing's porosity), each image with its point
// (Q0 of its id's random_rotation), the output schedule with the writer's output.*.
// The edits of the issue are made on a real checkpoint through the classes that
// wrote it (unpack, change one value, pack: the layout is theirs) and each restart
// must exit 2 naming what disagrees, writing nothing. The genuine file restarts.
#include <gtest/gtest.h>

#include <hdf5.h>

#include <algorithm>
#include <cmath>
#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <functional>
#include <memory>
#include <string>
#include <vector>

#include "coupling/dem_rve_material.hpp"
#include "coupling/io/prepared_packing_hdf5.hpp"
#include "mpm/material_points.hpp"
#include "tests/hdf5_attribute.hpp"
#include "tests/scratch_dir.hpp"
#include "tests/talus_process.hpp"

using namespace talus;
namespace fs = std::filesystem;

namespace {

const fs::path kScene = fs::path(TALUS_SOURCE_DIR) / "tests/coupling/coupled_restart.toml";

// One folder per build: two checkouts' test runs would otherwise prepare and edit one base run.
fs::path dir() { return talus::test::scratch_dir("talus_test_coupled_restart"); }

std::string packing_set() { return "--set 'materials.0.rve.packing_file=\"" + (dir() / "packing.h5").string() + "\"'"; }

talus::test::TalusResult talus_run(const std::string& args, const std::string& log) {
  return talus::test::run_talus(TALUS_EXE, "run '" + kScene.string() + "' " + packing_set() + " " + args,
                                dir() / (log + ".txt"));
}

// The checkpoint at 0.005 s of a 0.01 s run (prepared and run once for all tests).
const fs::path& base_checkpoint() {
  static const fs::path ckpt = [] {
    fs::remove_all(dir());
    fs::create_directories(dir());
    const auto prep = talus::test::run_talus(TALUS_EXE, "prepare '" + kScene.string() + "' --out '" +
                                                            (dir() / "packing.h5").string() + "'",
                                             dir() / "prepare.txt");
    EXPECT_EQ(prep.exit_code, 0) << prep.output;
    const auto run = talus_run("--out '" + (dir() / "base").string() + "' --set 'output.rve_points=[0, 5]'", "base");
    EXPECT_EQ(run.exit_code, 0) << run.output;
    return dir() / "base" / "checkpoint_00001.h5";
  }();
  return ckpt;
}

std::vector<std::uint8_t> read_packed(const fs::path& file) {
  const hid_t f = H5Fopen(file.c_str(), H5F_ACC_RDONLY, H5P_DEFAULT);
  const hid_t d = H5Dopen2(f, "/packed/bytes", H5P_DEFAULT);
  const hid_t space = H5Dget_space(d);
  std::vector<std::uint8_t> bytes(static_cast<std::size_t>(H5Sget_simple_extent_npoints(space)));
  H5Dread(d, H5T_NATIVE_UINT8, H5S_ALL, H5S_ALL, H5P_DEFAULT, bytes.data());
  H5Sclose(space), H5Dclose(d), H5Fclose(f);
  return bytes;
}

// Replaces the one-rank slab /packed/bytes (and its /packed/offsets) by `bytes`.
void write_packed(const fs::path& file, const std::vector<std::byte>& bytes) {
  const hid_t f = H5Fopen(file.c_str(), H5F_ACC_RDWR, H5P_DEFAULT);
  H5Ldelete(f, "/packed/bytes", H5P_DEFAULT);
  const hsize_t n = bytes.size();
  const hid_t space = H5Screate_simple(1, &n, nullptr);
  const hid_t d = H5Dcreate2(f, "/packed/bytes", H5T_NATIVE_UINT8, space, H5P_DEFAULT, H5P_DEFAULT, H5P_DEFAULT);
  H5Dwrite(d, H5T_NATIVE_UINT8, H5S_ALL, H5S_ALL, H5P_DEFAULT, bytes.data());
  H5Dclose(d), H5Sclose(space);
  const std::uint64_t offsets[2] = {0, bytes.size()};
  const hid_t o = H5Dopen2(f, "/packed/offsets", H5P_DEFAULT);
  H5Dwrite(o, H5T_NATIVE_UINT64, H5S_ALL, H5S_ALL, H5P_DEFAULT, offsets);
  H5Dclose(o), H5Fclose(f);
}

// A copy of the base checkpoint whose points (one rank's slab) went through `edit`.
fs::path edited(const std::string& name, const std::function<void(mpm::MaterialPoints<2>&)>& edit) {
  const fs::path copy = dir() / (name + ".h5");
  fs::copy_file(base_checkpoint(), copy, fs::copy_options::overwrite_existing);
  auto packing = std::make_shared<const coupling::PreparedPacking>(
      coupling::io::read_prepared_packing((dir() / "packing.h5").string()));
  mpm::MaterialTable materials;
  materials.push_back(std::make_unique<coupling::DemRve>(packing, coupling::DemRveSettings{.dt_dem = 1e-12}));
  const std::vector<std::uint8_t> raw = read_packed(copy);
  std::span<const std::byte> in(reinterpret_cast<const std::byte*>(raw.data()), raw.size());
  mpm::MaterialPoints<2> pts;
  pts.unpack(in, materials);
  EXPECT_TRUE(in.empty());
  edit(pts);
  std::vector<std::size_t> slots(pts.size());
  for (std::size_t p = 0; p < slots.size(); ++p) slots[p] = p;
  std::vector<std::byte> out;
  pts.pack(slots, out);
  write_packed(copy, out);
  return copy;
}

coupling::RvePointState& rve_of(mpm::MaterialPoints<2>& pts, std::size_t p) {
  return static_cast<coupling::RvePointState&>(*pts.state_object[p]);
}

void expect_refused(const fs::path& ckpt, const std::string& names) {
  const fs::path out = dir() / (ckpt.stem().string() + "_out");
  const auto r = talus_run("--restart '" + ckpt.string() + "' --out '" + out.string() + "'", ckpt.stem().string());
  EXPECT_EQ(r.exit_code, 2) << ckpt.stem() << ":\n" << r.output;
  EXPECT_NE(r.output.find(names), std::string::npos) << ckpt.stem() << ": expected '" << names << "' in\n" << r.output;
  EXPECT_FALSE(fs::exists(out)) << ckpt.stem() << ": a refused restart writes nothing";
}

}  // namespace

TEST(CoupledRestart, TheGenuineCheckpointRestarts) {
  const fs::path same = edited("unedited", [](mpm::MaterialPoints<2>&) {});
  const auto r = talus_run("--restart '" + same.string() + "' --out '" + (dir() / "unedited_out").string() + "'",
                           "unedited");
  EXPECT_EQ(r.exit_code, 0) << "unpacked and packed again: the same file\n" << r.output;
}

TEST(CoupledRestart, APointAndItsRveImageMustAgree) {
  expect_refused(edited("lattice_x1.5",
                        [](mpm::MaterialPoints<2>& pts) {
                          coupling::RvePointState& s = rve_of(pts, 0);
                          dem::Rve::State st = s.rve().state();
                          // The whole image scaled (what the RVE's own checks accept): only the point disagrees.
                          st.L *= 1.5;
                          st.L_at_build *= 1.5;
                          for (auto& x : st.particles.x) x *= 1.5;
                          for (auto& x : st.x_at_build) x *= 1.5;
                          st.history.clear();  // the pairs are apart now
                          s.rve() = dem::Rve::restore(s.rve().params(), st);
                        }),
                 "volume ratio");
  // The most loaded tangential spring 10 x in the image (issue 12: "time step too large?" before).
  // The scene has normal dashpots, whose share of mu f_n is bounded by the point's last grad v
  // (the relative speed of the pair): without that rate the bound was an approach of r_i + r_j
  // per DEM step (~100 m/s here), which let a spring 10 x (not 1e6 x) through.
  expect_refused(edited("spring_x10",
                        [](mpm::MaterialPoints<2>& pts) {
                          coupling::RvePointState& s = rve_of(pts, 0);
                          dem::Rve::State st = s.rve().state();
                          ASSERT_FALSE(st.history.empty()) << "the point's RVE should hold loaded springs";
                          auto most = std::max_element(st.history.begin(), st.history.end(), [](auto& a, auto& b) {
                            return a.force.norm() < b.force.norm();
                          });
                          most->force *= 10.0;
                          s.rve() = dem::Rve::restore(s.rve().params(), st);
                        }),
                 "'history' entry ");
  expect_refused(edited("F_xx_2", [](mpm::MaterialPoints<2>& pts) { pts.F(0)(0, 0) = 2.0; }),
                 "deformation gradient F differs from its RVE");
  expect_refused(edited("volume0_tiny", [](mpm::MaterialPoints<2>& pts) { pts.volume0[0] = 1e-12; }),
                 "is not rho_s (1 - n0) V0");
  expect_refused(edited("swapped_images",
                        [](mpm::MaterialPoints<2>& pts) { std::swap(pts.state_object[0], pts.state_object[1]); }),
                 "initial frame Q0 is not the one of point");
  // The scene's thin_box is "stop": no reset can have happened or be due; the box is not thin.
  expect_refused(edited("resets_3", [](mpm::MaterialPoints<2>& pts) { rve_of(pts, 0).resets = 3; }),
                 "counts 3 thin-box resets (thin_box = \"stop\"");
  expect_refused(edited("reset_due", [](mpm::MaterialPoints<2>& pts) { rve_of(pts, 0).reset_due = true; }),
                 "has a thin-box reset due, but its box is not near the thin limit");
}

TEST(CoupledRestart, TheOutputScheduleMustBeTheWritersOne) {
  const fs::path copy = dir() / "next_output.h5";
  fs::copy_file(base_checkpoint(), copy, fs::copy_options::overwrite_existing);
  ASSERT_TRUE(talus::test::set_hdf5_attribute<std::uint64_t>(copy, "next_output", 1000000));
  expect_refused(copy, "attribute next_output = 1000000 counts more outputs than the");
  fs::copy_file(base_checkpoint(), copy, fs::copy_options::overwrite_existing);
  ASSERT_TRUE(talus::test::set_hdf5_attribute<std::uint64_t>(copy, "next_output", 0));
  expect_refused(copy, "attribute next_output = 0 is behind the schedule");
  fs::copy_file(base_checkpoint(), copy, fs::copy_options::overwrite_existing);
  ASSERT_TRUE(talus::test::set_hdf5_attribute<std::uint64_t>(copy, "next_checkpoint", 1000000));
  expect_refused(copy, "attribute next_checkpoint = 1000000");
}

namespace {

// The number after "key": in a summary.json (NaN when absent).
double json_number(const std::string& json, const std::string& key) {
  const auto at = json.find("\"" + key + "\": ");
  return at == std::string::npos ? std::nan("") : std::strtod(json.c_str() + at + key.size() + 4, nullptr);
}

}  // namespace

// Issue 12: summary.json after a restart holds the whole run's totals, not the last
// segment's. The uninterrupted run is the reference (a restart continues bitwise).
TEST(CoupledRestart, TheSummaryOfARestartHoldsTheWholeRun) {
  const fs::path out = dir() / "continued";
  const auto r = talus_run("--restart '" + base_checkpoint().string() + "' --out '" + out.string() + "'", "continued");
  ASSERT_EQ(r.exit_code, 0) << r.output;
  const std::string whole = talus::test::text_of(dir() / "base" / "summary.json");
  const std::string continued = talus::test::text_of(out / "summary.json");
  for (const char* key : {"rve_particle_steps", "rve_updates", "rve_updates_without_pressure", "rve_thin_box_resets",
                          "inertial_number_max", "inertial_number_p95"}) {
    EXPECT_FALSE(std::isnan(json_number(whole, key))) << key << " in\n" << whole;
    EXPECT_EQ(json_number(continued, key), json_number(whole, key)) << key;
  }
  EXPECT_LT(json_number(continued, "steps"), json_number(whole, "steps")) << "the segment is shorter than the run";
}

namespace {

// A copy of the base run's directory, `edit`ed, restarted into itself from its first checkpoint.
talus::test::TalusResult restart_own_copy(const std::string& name, const std::function<void(const fs::path&)>& edit) {
  const fs::path own = dir() / name;
  fs::remove_all(own);
  fs::copy(dir() / "base", own, fs::copy_options::recursive);
  edit(own / "rve_point_5");
  return talus_run("--restart '" + (own / "checkpoint_00001.h5").string() + "' --out '" + own.string() + "'", name);
}

void write_text(const fs::path& file, const std::string& text) { std::ofstream(file) << text; }

}  // namespace

// Issue 12: a restart into its own directory checks the per-point series there as
// talus rve checks its own stress.csv: missing, emptied, foreign files and a garbage
// row are refused (exit 2, naming the file); the genuine directory continues.
TEST(CoupledRestart, PerPointOutputsMustBeTheRunsOwn) {
  base_checkpoint();
  const std::string csv = talus::test::text_of(dir() / "base" / "rve_point_5" / "stress.csv");
  ASSERT_NE(csv.find('\n'), std::string::npos) << "the base run wrote point 5's stress.csv";
  const std::string header = csv.substr(0, csv.find('\n') + 1);
  const auto genuine = restart_own_copy("own_genuine", [](const fs::path&) {});
  EXPECT_EQ(genuine.exit_code, 0) << genuine.output;
  struct Case {
    const char* name;
    std::function<void(const fs::path&)> edit;
    const char* named;
  };
  const Case cases[] = {
      {"own_missing", [](const fs::path& d) { fs::remove(d / "stress.csv"); }, "stress.csv' is missing up to"},
      {"own_emptied", [&](const fs::path& d) { write_text(d / "stress.csv", header); }, "holds 0 rows up to"},
      {"own_foreign", [](const fs::path& d) { write_text(d / "stress.csv", "t,x,y\n0.005,1,2\n"); },
       "does not start with the stress.csv header of talus rve"},
      {"own_garbage", [&](const fs::path& d) { write_text(d / "stress.csv", header + "0.005,garbage\n"); },
       "line 2 is not a stress.csv row of this run"},
  };
  for (const Case& c : cases) {
    const auto r = restart_own_copy(c.name, c.edit);
    EXPECT_EQ(r.exit_code, 2) << c.name << ":\n" << r.output;
    EXPECT_NE(r.output.find(c.named), std::string::npos) << c.name << ": expected '" << c.named << "' in\n" << r.output;
    EXPECT_NE(r.output.find("rve_point_5"), std::string::npos) << c.name << ": names the file\n" << r.output;
  }
}

namespace {

// Sleep tolerances loose enough that the tiny scene's points sleep and wake within 0.01 s.
const std::string kSleepy =
    "--set materials.0.rve.sleep=true --set materials.0.rve.sleep_strain_increment=1e-3 "
    "--set materials.0.rve.sleep_strain=1e-2 --set materials.0.rve.sleep_unbalanced_force=1.0 "
    "--set materials.0.rve.sleep_kinetic_energy=1.0";

std::size_t asleep_in(const fs::path& ckpt) {
  auto packing = std::make_shared<const coupling::PreparedPacking>(
      coupling::io::read_prepared_packing((dir() / "packing.h5").string()));
  mpm::MaterialTable materials;
  materials.push_back(std::make_unique<coupling::DemRve>(packing, coupling::DemRveSettings{.dt_dem = 1e-12}));
  const std::vector<std::uint8_t> raw = read_packed(ckpt);
  std::span<const std::byte> in(reinterpret_cast<const std::byte*>(raw.data()), raw.size());
  mpm::MaterialPoints<2> pts;
  pts.unpack(in, materials);
  std::size_t n = 0;
  for (std::size_t p = 0; p < pts.size(); ++p) n += rve_of(pts, p).sleep.asleep;
  return n;
}

}  // namespace

// materials[].rve.sleep: the sleep is part of each point's record. A run restarted from a
// checkpoint with sleeping points continues bitwise: its final points (RVE images, sleep
// records, counters) are the uninterrupted run's byte for byte, and so are the summary's sums.
TEST(CoupledRestart, ASleepingRunRestartsBitwise) {
  base_checkpoint();
  const fs::path whole = dir() / "sleep_whole", continued = dir() / "sleep_continued";
  fs::remove_all(whole), fs::remove_all(continued);
  const auto a = talus_run("--out '" + whole.string() + "' " + kSleepy, "sleep_whole");
  ASSERT_EQ(a.exit_code, 0) << a.output;
  const fs::path ckpt = whole / "checkpoint_00001.h5";
  EXPECT_GT(asleep_in(ckpt), 0u) << "the restart should start from sleeping points";
  const auto b = talus_run("--restart '" + ckpt.string() + "' --out '" + continued.string() + "' " + kSleepy,
                           "sleep_continued");
  ASSERT_EQ(b.exit_code, 0) << b.output;
  EXPECT_EQ(read_packed(whole / "checkpoint_final.h5"), read_packed(continued / "checkpoint_final.h5"));
  const std::string sw = talus::test::text_of(whole / "summary.json");
  const std::string sc = talus::test::text_of(continued / "summary.json");
  EXPECT_GT(json_number(sw, "rve_slept_updates"), 0.0) << sw;
  EXPECT_LT(json_number(sw, "rve_slept_updates"), json_number(sw, "rve_updates")) << "some woke";
  EXPECT_GT(json_number(sw, "rve_particle_steps_saved"), 0.0) << sw;
  for (const char* key : {"rve_particle_steps", "rve_updates", "rve_slept_updates", "rve_sleeps",
                          "rve_particle_steps_saved"})
    EXPECT_EQ(json_number(sc, key), json_number(sw, key)) << key;
}
