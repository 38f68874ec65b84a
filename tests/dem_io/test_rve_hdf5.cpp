// RVE state in HDF5: exact round trip, many RVEs in one file, clear errors on
// bad files, and bitwise-identical continuation of a restored RVE.
#include <gtest/gtest.h>

#include <hdf5.h>

#include <Eigen/Geometry>

#include <cstring>
#include <filesystem>
#include <fstream>
#include <random>

#include "dem/io/rve_hdf5.hpp"
#include "dem/packing.hpp"
#include "tests/dem/same_state.hpp"
#include "tests/hdf5_attribute.hpp"
#include "tests/scratch_dir.hpp"

using namespace talus::dem;
using talus::test::expect_same_state;
using talus::test::same_bits;
namespace fs = std::filesystem;

namespace {

fs::path scratch(const std::string& name) {
  const fs::path dir = talus::test::scratch_dir("talus_test_dem_io");
  fs::create_directories(dir);
  return dir / name;
}

// Values with all 52 mantissa bits in use, so any rounding on the way would show.
double awkward(std::mt19937_64& rng) { return std::uniform_real_distribution<double>(-3.0, 3.0)(rng) / 3.0; }

Rve::State hand_made_state(std::size_t n, std::size_t contacts) {
  std::mt19937_64 rng(42);
  Rve::State s;
  auto vec = [&] { return Vec3(awkward(rng), awkward(rng), awkward(rng)); };
  for (std::size_t i = 0; i < n; ++i) {
    s.particles.add(vec(), 0.1 + 0.01 * awkward(rng), 2650.0);
    s.particles.v.back() = vec();
    s.particles.omega.back() = vec();
    s.particles.force.back() = vec();
    s.particles.torque.back() = vec();
    s.x_at_build.push_back(vec());
  }
  s.L << 2.0, awkward(rng), 17.0 + awkward(rng), 0.0, 2.0, awkward(rng), 0.0, 0.0, 1.9;
  s.Q = Eigen::AngleAxisd(0.3, Vec3(1, 2, 3).normalized()).toRotationMatrix();
  s.L_at_build = s.L * (1.0 + 1e-3 * awkward(rng));
  s.L0 << 2.0 + awkward(rng), awkward(rng), 0.0, 0.0, 2.0, 0.0, 0.0, 0.0, 1.5;
  s.Q0 = Eigen::AngleAxisd(awkward(rng), Vec3(1.0, 2.0, 3.0).normalized()).toRotationMatrix();
  s.basis << 0, 0, -1, 0, 1, 0, 1, 0, -3000000000LL;  // det 1; an entry past 32 bits
  s.rebases = 12;
  for (std::size_t k = 0; k < contacts; ++k) {
    s.history.push_back({static_cast<std::uint32_t>(k % n), static_cast<std::uint32_t>((k + 3) % n), vec()});
    s.rolling.push_back(vec());
  }
  s.time = 1.0 / 3.0;
  s.steps = 1234567890123ULL;
  s.neighbour_builds = 77;
  s.energy = {awkward(rng), 1.0 + awkward(rng), 2.0 + awkward(rng), awkward(rng), awkward(rng), awkward(rng),
              1.0 + awkward(rng), 2.0 + awkward(rng)};
  s.frame_spin = vec();
  s.frame_spin_known = true;
  return s;
}

RveParams odd_params() {
  RveParams p;
  p.contact.normal = "linear";
  p.contact.kn = 1.0 / 7.0;
  p.contact.tangential = "none";
  p.contact.kt = 3.0e6;
  p.contact.friction = 0.45;
  p.contact.normal_damping = 0.1;
  p.contact.tangential_damping = 0.2;
  p.damping = 21.5;
  p.damping_reference = DampingReference::rest;
  p.skin = 0.015;
  p.contact.rolling = "elastic_plastic";
  p.contact.rolling_friction = 0.07;
  p.contact.rolling_damping = 0.3;
  p.reynolds_stress = false;
  return p;
}

std::string error_reading(const fs::path& file) {
  try {
    io::read_rve_file(file.string());
  } catch (const io::RveStateError& e) {
    return e.what();
  }
  return "";
}

}  // namespace

TEST(RveHdf5, FileRoundTripIsExact) {
  const fs::path file = scratch("roundtrip.h5");
  const Rve::State s = hand_made_state(57, 23);
  io::write_rve_file(file.string(), odd_params(), s);
  const io::RveSnapshot r = io::read_rve_file(file.string());
  expect_same_state(s, r.state);
  const RveParams p = odd_params();
  EXPECT_EQ(r.params.contact.normal, p.contact.normal);
  EXPECT_EQ(r.params.contact.tangential, p.contact.tangential);
  EXPECT_EQ(r.params.contact.kn, p.contact.kn);
  EXPECT_EQ(r.params.contact.kt, p.contact.kt);
  EXPECT_EQ(r.params.contact.friction, p.contact.friction);
  EXPECT_EQ(r.params.contact.normal_damping, p.contact.normal_damping);
  EXPECT_EQ(r.params.contact.tangential_damping, p.contact.tangential_damping);
  EXPECT_EQ(r.params.damping, p.damping);
  EXPECT_EQ(r.params.damping_reference, p.damping_reference);
  EXPECT_EQ(r.params.skin, p.skin);
  EXPECT_EQ(r.params.contact.rolling, p.contact.rolling);
  EXPECT_EQ(r.params.contact.rolling_friction, p.contact.rolling_friction);
  EXPECT_EQ(r.params.contact.rolling_damping, p.contact.rolling_damping);
  EXPECT_EQ(r.params.rotation, p.rotation);
  EXPECT_EQ(r.params.reynolds_stress, p.reynolds_stress);
  EXPECT_FALSE(fs::exists(file.string() + ".tmp"));
}

TEST(RveHdf5, EmptyHistoryRoundTrips) {
  const fs::path file = scratch("empty_history.h5");
  const Rve::State s = hand_made_state(5, 0);
  io::write_rve_file(file.string(), RveParams{}, s);
  expect_same_state(s, io::read_rve_file(file.string()).state);
}

// The coupling writes thousands of RVEs as sub-groups of one checkpoint per rank.
TEST(RveHdf5, ManyRvesInCallerGroups) {
  const fs::path file = scratch("many.h5");
  std::vector<Rve::State> states;
  for (std::size_t k = 0; k < 4; ++k) states.push_back(hand_made_state(10 + k, k));
  {
    const hid_t f = H5Fcreate(file.c_str(), H5F_ACC_TRUNC, H5P_DEFAULT, H5P_DEFAULT);
    const hid_t top = H5Gcreate2(f, "rve", H5P_DEFAULT, H5P_DEFAULT, H5P_DEFAULT);
    for (std::size_t k = 0; k < states.size(); ++k) {
      const hid_t g = H5Gcreate2(top, std::to_string(k).c_str(), H5P_DEFAULT, H5P_DEFAULT, H5P_DEFAULT);
      io::write_rve_state(g, RveParams{}, states[k], "many.h5:/rve/" + std::to_string(k));
      H5Gclose(g);
    }
    H5Gclose(top);
    H5Fclose(f);
  }
  const hid_t f = H5Fopen(file.c_str(), H5F_ACC_RDONLY, H5P_DEFAULT);
  for (std::size_t k = states.size(); k-- > 0;) {  // any order
    const hid_t g = H5Gopen2(f, ("rve/" + std::to_string(k)).c_str(), H5P_DEFAULT);
    expect_same_state(states[k], io::read_rve_state(g, "many.h5:/rve/" + std::to_string(k)).state);
    H5Gclose(g);
  }
  H5Fclose(f);
}

TEST(RveHdf5, MissingFileIsNamed) {
  const std::string e = error_reading(scratch("no_such_file.h5"));
  EXPECT_NE(e.find("no_such_file.h5"), std::string::npos) << e;
  EXPECT_NE(e.find("does not exist"), std::string::npos) << e;
}

TEST(RveHdf5, CorruptFileIsNamed) {
  const fs::path file = scratch("garbage.h5");
  std::ofstream(file) << "this is not an HDF5 file\n";
  const std::string e = error_reading(file);
  EXPECT_NE(e.find("garbage.h5"), std::string::npos) << e;
  EXPECT_NE(e.find("not an HDF5 file"), std::string::npos) << e;
}

TEST(RveHdf5, TruncatedFileIsAnError) {
  const fs::path file = scratch("truncated.h5");
  io::write_rve_file(file.string(), RveParams{}, hand_made_state(200, 10));
  fs::resize_file(file, fs::file_size(file) / 2);
  EXPECT_NE(error_reading(file).find("truncated.h5"), std::string::npos);
}

TEST(RveHdf5, MissingDatasetIsNamed) {
  const fs::path file = scratch("missing_dataset.h5");
  io::write_rve_file(file.string(), RveParams{}, hand_made_state(8, 2));
  const hid_t f = H5Fopen(file.c_str(), H5F_ACC_RDWR, H5P_DEFAULT);
  H5Ldelete(f, "particles/omega", H5P_DEFAULT);
  H5Ldelete(f, "history", H5P_DEFAULT);
  H5Fclose(f);
  const std::string e = error_reading(file);
  EXPECT_NE(e.find("missing_dataset.h5"), std::string::npos) << e;
  EXPECT_NE(e.find("missing dataset 'particles/omega'"), std::string::npos) << e;
}

TEST(RveHdf5, WrongShapeIsNamed) {
  const fs::path file = scratch("wrong_shape.h5");
  io::write_rve_file(file.string(), RveParams{}, hand_made_state(8, 2));
  const hid_t f = H5Fopen(file.c_str(), H5F_ACC_RDWR, H5P_DEFAULT);
  H5Ldelete(f, "particles/mass", H5P_DEFAULT);
  const hsize_t n = 7;  // one particle short
  const std::vector<double> mass(n, 1.0);
  const hid_t space = H5Screate_simple(1, &n, nullptr);
  const hid_t set = H5Dcreate2(f, "particles/mass", H5T_IEEE_F64LE, space, H5P_DEFAULT, H5P_DEFAULT, H5P_DEFAULT);
  H5Dwrite(set, H5T_NATIVE_DOUBLE, H5S_ALL, H5S_ALL, H5P_DEFAULT, mass.data());
  H5Dclose(set);
  H5Sclose(space);
  H5Fclose(f);
  const std::string e = error_reading(file);
  EXPECT_NE(e.find("'particles/mass' has shape 7, expected 8"), std::string::npos) << e;
}

TEST(RveHdf5, NotAnRveStateIsNamed) {
  const fs::path file = scratch("other.h5");
  H5Fclose(H5Fcreate(file.c_str(), H5F_ACC_TRUNC, H5P_DEFAULT, H5P_DEFAULT));
  const std::string e = error_reading(file);
  EXPECT_NE(e.find("other.h5"), std::string::npos) << e;
  EXPECT_NE(e.find("format"), std::string::npos) << e;
}

// Checkpoint after 300 steps and continue 300 more: the restored RVE must match
// an uninterrupted run bit for bit (positions, velocities, spins, L, Q, history, stress).
TEST(RveHdf5, RestoredRveContinuesBitwise) {
  Packing pack = fcc_packing(6, 2.0, 0.2, 2650.0);
  std::mt19937_64 rng(7);
  std::normal_distribution<double> speed(0.0, 1.5);  // m/s: collisions within a few hundred steps
  for (Vec3& v : pack.particles.v) v = Vec3(speed(rng), speed(rng), speed(rng));
  RveParams params;  // the seed's material: Hertz + tangential history, c = 20 N s/m
  Mat3 G;            // shear, stretch and a lower-triangle part so that Q turns as well
  G << -0.03, 0.0, 1.5, 0.0, 0.0, 0.0, 0.2, 0.0, 0.0;
  const double dt = 3.688e-5;

  Rve uninterrupted(params, pack.particles, pack.lattice);
  Rve first_half(params, pack.particles, pack.lattice);
  uninterrupted.advance(G, dt, 300);
  first_half.advance(G, dt, 300);
  const fs::path file = scratch("continue.h5");
  io::save_rve(file.string(), first_half);
  Rve restored = io::load_rve(file.string());

  const StressAverage a = uninterrupted.advance(G, dt, 300);
  const StressAverage b = restored.advance(G, dt, 300);
  const Rve::State sa = uninterrupted.state(), sb = restored.state();
  ASSERT_GT(sa.history.size(), 0u) << "the test needs live contacts to check the history";
  EXPECT_GT(sa.particles.size(), 0u);
  expect_same_state(sa, sb);
  EXPECT_TRUE(same_bits(a.contact, b.contact));
  EXPECT_TRUE(same_bits(a.reynolds, b.reynolds));
  EXPECT_EQ(a.contacts, b.contacts);
}

// Rolling resistance keeps its springs in the pair history: a checkpoint continues bit for bit.
TEST(RveHdf5, RestoredRveWithRollingResistanceContinuesBitwise) {
  Packing pack = fcc_packing(6, 2.0, 0.2, 2650.0);
  std::mt19937_64 rng(11);
  std::normal_distribution<double> speed(0.0, 1.5);
  for (Vec3& v : pack.particles.v) v = Vec3(speed(rng), speed(rng), speed(rng));
  RveParams params;
  params.contact.rolling = "elastic_plastic";
  params.contact.rolling_friction = 0.1;
  params.contact.rolling_damping = 0.2;
  params.energy_ledger = true;  // the rolling work is a ledger term (a diagnostic, not stored: asked again below)
  Mat3 G;
  G << -0.03, 0.0, 1.5, 0.0, 0.0, 0.0, 0.2, 0.0, 0.0;
  const double dt = 3.688e-5;
  Rve uninterrupted(params, pack.particles, pack.lattice), first_half(params, pack.particles, pack.lattice);
  uninterrupted.advance(G, dt, 300);
  first_half.advance(G, dt, 300);
  const fs::path file = scratch("continue_rolling.h5");
  io::save_rve(file.string(), first_half);
  const Rve loaded = io::load_rve(file.string());
  RveParams again = loaded.params();
  again.energy_ledger = true;
  Rve restored = Rve::restore(again, loaded.state());
  EXPECT_EQ(restored.params().contact.rolling, "elastic_plastic");
  uninterrupted.advance(G, dt, 300);
  restored.advance(G, dt, 300);
  const Rve::State sa = uninterrupted.state(), sb = restored.state();
  std::size_t rolling = 0;
  for (const Vec3& m : sa.rolling) rolling += m.isZero(0.0) ? 0 : 1;
  ASSERT_GT(rolling, 0u) << "the test needs loaded rolling springs";
  EXPECT_GT(sa.energy.rolling, 0.0);
  expect_same_state(sa, sb);
}

// Lower-triangle shear re-bases the box (at γ ≈ 0.88): a checkpoint taken just
// before continues through the re-basis bit for bit, and one taken after keeps
// the deformation history F = Q L B⁻¹ L0⁻¹.
TEST(RveHdf5, RestoredRveContinuesBitwiseAcrossARebase) {
  Packing pack = fcc_packing(6, 2.0, 0.2, 2650.0);
  Mat3 G = Mat3::Zero();
  G(2, 0) = 50.0;  // ∂v_z/∂x, 1/s: γ = 0.88 at step 477
  const double dt = 3.688e-5;
  Rve uninterrupted(RveParams{}, pack.particles, pack.lattice);
  uninterrupted.advance(G, dt, 460);
  ASSERT_EQ(uninterrupted.rebases(), 0u);
  const fs::path before = scratch("before_rebase.h5"), after = scratch("after_rebase.h5");
  io::save_rve(before.string(), uninterrupted);
  Rve from_before = io::load_rve(before.string());
  uninterrupted.advance(G, dt, 100);
  from_before.advance(G, dt, 100);
  ASSERT_EQ(uninterrupted.rebases(), 1u);
  io::save_rve(after.string(), uninterrupted);
  Rve from_after = io::load_rve(after.string());
  EXPECT_EQ(from_after.deformation_gradient(), uninterrupted.deformation_gradient());
  EXPECT_NE(from_after.basis_change(), talus::dem::IMat3::Identity());
  const StressAverage a = uninterrupted.advance(G, dt, 200);
  const StressAverage b = from_before.advance(G, dt, 200);
  const StressAverage c = from_after.advance(G, dt, 200);
  expect_same_state(uninterrupted.state(), from_before.state());
  expect_same_state(uninterrupted.state(), from_after.state());
  EXPECT_TRUE(same_bits(a.contact, b.contact));
  EXPECT_TRUE(same_bits(a.contact, c.contact));
  EXPECT_GT(a.contacts, 0u);
}

// Version 1 files (before the re-basis) lack L0, so F could not be recovered: refused by name.
TEST(RveHdf5, VersionOneFileIsRefused) {
  const fs::path file = scratch("version1.h5");
  io::write_rve_file(file.string(), RveParams{}, hand_made_state(8, 2));
  ASSERT_TRUE(talus::test::set_hdf5_attribute(file, "version", 1));
  const std::string e = error_reading(file);
  EXPECT_NE(e.find("format version 1 (this talus reads versions 3 to 5)"), std::string::npos) << e;
}

// Version 2 files hold frame velocities ẋ', not the peculiar c': refused by name.
TEST(RveHdf5, VersionTwoFileIsRefused) {
  const fs::path file = scratch("version2.h5");
  io::write_rve_file(file.string(), RveParams{}, hand_made_state(8, 2));
  ASSERT_TRUE(talus::test::set_hdf5_attribute(file, "version", 2));
  const std::string e = error_reading(file);
  EXPECT_NE(e.find("format version 2 (this talus reads versions 3 to 5; version 2 stored frame velocities"),
            std::string::npos)
      << e;
}

// A version-3 file (today's checkpoints before the frame spin was stored)
// still loads: everything it holds exactly, the frame spin unknown (as every
// restore of version 3 did), and the RVE continues.
TEST(RveHdf5, VersionThreeFileLoadsWithTheFrameSpinUnknown) {
  Packing pack = fcc_packing(2, 0.6, 0.2, 2650.0);
  Mat3 G = Mat3::Zero();
  G(0, 2) = 0.5, G(2, 0) = 0.3;
  Rve rve(RveParams{}, pack.particles, pack.lattice);
  rve.advance(G, 3.688e-5, 50);
  const fs::path file = scratch("version3.h5");
  io::save_rve(file.string(), rve);
  {
    const hid_t f = H5Fopen(file.c_str(), H5F_ACC_RDWR, H5P_DEFAULT);
    H5Ldelete(f, "frame_spin", H5P_DEFAULT);
    H5Ldelete(f, "frame_spin_known", H5P_DEFAULT);
    H5Fclose(f);
  }
  ASSERT_TRUE(talus::test::set_hdf5_attribute(file, "version", 3));
  Rve::State expected = rve.state();
  ASSERT_TRUE(expected.frame_spin_known);
  expected.frame_spin = Vec3::Zero();
  expected.frame_spin_known = false;
  const io::RveSnapshot read = io::read_rve_file(file.string());
  expect_same_state(expected, read.state);
  Rve restored = Rve::restore(read.params, read.state);
  EXPECT_NO_THROW(restored.advance(G, 3.688e-5, 50));
  // Without the two datasets a version-4 file is incomplete: named.
  ASSERT_TRUE(talus::test::set_hdf5_attribute(file, "version", 4));
  EXPECT_NE(error_reading(file).find("missing dataset 'frame_spin'"), std::string::npos) << error_reading(file);
}

// The checkpoint of `talus rve`: the RVE state plus the run record, exactly.
TEST(RveHdf5, CheckpointRecordRoundTripsAndAStateAloneIsNotACheckpoint) {
  const fs::path file = scratch("checkpoint.h5");
  const Rve::State s = hand_made_state(12, 4);
  io::RveRunRecord run;
  run.scene_toml = "[loading]\nduration = 1.0\n# a long scene text " + std::string(5000, 'x') + "\n";
  // A record that fits the state (time 1/3 s, step 1234567890123): read-side checks refuse others.
  run.outputs = 123456789ULL;
  run.schedule_step = 987654321ULL;
  run.schedule_time = 0.25;
  run.scheduled_time = 0.3;
  run.last_row_time = 0.3;
  io::write_rve_checkpoint(file.string(), odd_params(), s, run);
  EXPECT_FALSE(fs::exists(file.string() + ".tmp"));
  const io::RveCheckpoint c = io::read_rve_checkpoint(file.string());
  expect_same_state(s, c.rve.state);
  EXPECT_EQ(c.rve.params.damping, odd_params().damping);
  EXPECT_EQ(c.run.scene_toml, run.scene_toml);
  EXPECT_EQ(c.run.outputs, run.outputs);
  EXPECT_EQ(c.run.schedule_step, run.schedule_step);
  EXPECT_EQ(c.run.schedule_time, run.schedule_time);
  EXPECT_EQ(c.run.scheduled_time, run.scheduled_time);
  EXPECT_EQ(c.run.last_row_time, run.last_row_time);
  expect_same_state(s, io::read_rve_file(file.string()).state);  // still an RVE state file

  const fs::path plain = scratch("state_only.h5");
  io::write_rve_file(plain.string(), RveParams{}, s);
  try {
    io::read_rve_checkpoint(plain.string());
    FAIL() << "a state without a run record read as a checkpoint";
  } catch (const io::RveStateError& e) {
    EXPECT_NE(std::string(e.what()).find("state_only.h5"), std::string::npos) << e.what();
    EXPECT_NE(std::string(e.what()).find("'run'"), std::string::npos) << e.what();
  }
}

// A file that reads fine but holds a corrupt value (here Q overwritten with a
// non-rotation in place, as a flipped bit would): load_rve refuses it by name.
TEST(RveHdf5, CorruptValueInAStateFileIsRefusedByRestore) {
  Packing pack = fcc_packing(2, 0.6, 0.2, 2650.0);
  Rve rve(RveParams{}, pack.particles, pack.lattice);
  rve.advance(Mat3::Zero(), 3.688e-5, 10);
  const fs::path file = scratch("corrupt_q.h5");
  io::save_rve(file.string(), rve);
  EXPECT_NO_THROW(io::load_rve(file.string()));
  {
    const hid_t f = H5Fopen(file.c_str(), H5F_ACC_RDWR, H5P_DEFAULT);
    const hid_t set = H5Dopen2(f, "Q", H5P_DEFAULT);
    const double q[9] = {1, 0, 0, 0, 1, 0, 0, 0, 1.5};
    H5Dwrite(set, H5T_NATIVE_DOUBLE, H5S_ALL, H5S_ALL, H5P_DEFAULT, q);
    H5Dclose(set);
    H5Fclose(f);
  }
  try {
    io::load_rve(file.string());
    FAIL() << "a state with Q = diag(1, 1, 1.5) was accepted";
  } catch (const std::invalid_argument& e) {
    EXPECT_NE(std::string(e.what()).find("Q is not orthonormal"), std::string::npos) << e.what();
  }
}
