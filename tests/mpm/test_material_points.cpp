// Material points: append, compaction, and pack/unpack round trips including a heavy
// per-point state (the shape the DEM RVE state will take).
#include <gtest/gtest.h>

#include <cstring>

#include "mpm/material_points.hpp"
#include "mpm/materials/linear_elastic.hpp"

using namespace talus::mpm;

namespace {
// A heavy state holding a variable-length history, standing in for an RVE.
class History final : public MaterialState {
 public:
  std::vector<double> data;
  std::unique_ptr<MaterialState> clone() const override { return std::make_unique<History>(*this); }
  void pack(std::vector<std::byte>& out) const override {
    const std::uint64_t n = data.size();
    const auto* a = reinterpret_cast<const std::byte*>(&n);
    out.insert(out.end(), a, a + 8);
    const auto* b = reinterpret_cast<const std::byte*>(data.data());
    out.insert(out.end(), b, b + 8 * n);
  }
  void unpack(std::span<const std::byte>& in) override {
    std::uint64_t n = 0;
    std::memcpy(&n, in.data(), 8);
    data.resize(n);
    std::memcpy(data.data(), in.data() + 8, 8 * n);
    in = in.subspan(8 + 8 * n);
  }
};
class WithHistory final : public Material {
 public:
  std::string_view type() const override { return "test_history"; }
  Matrix3d update(const Matrix3d&, double, const Matrix3d& s, StateRef) const override { return s; }
  double wave_speed(double, const StateRef&) const override { return 1.0; }
  std::unique_ptr<MaterialState> make_state() const override { return std::make_unique<History>(); }
};

MaterialTable table() {
  MaterialTable t;
  t.push_back(std::make_unique<LinearElastic>(1e6, 0.3));
  t.push_back(std::make_unique<WithHistory>());
  return t;
}

void fill(MaterialPoints<2>& pts, const MaterialTable& mats, int n) {
  for (int p = 0; p < n; ++p) {
    MaterialPoints<2>::Init in;
    in.id = 1000 + std::uint64_t(p);
    in.mass = 1.0 + p;
    in.volume = 0.1 * (p + 1);
    in.position << p, -p;
    in.velocity << 0.5 * p, 2;
    in.stress = Matrix3d::Constant(-p);
    in.material = p % 2;
    const std::size_t s = pts.append(in, mats);
    pts.F(s) << 1, 0.1 * p, 0, 1;
    pts.grad_v(s) = Matrix3d::Constant(0.01 * p);
    pts.state_values[kStateValues * s + 1] = 7.0 * p;
    if (auto* h = dynamic_cast<History*>(pts.state_object[s].get())) h->data.assign(std::size_t(p), double(p));
  }
}
}  // namespace

TEST(MaterialPoints, PackUnpackRoundTripIsExact) {
  const MaterialTable mats = table();
  MaterialPoints<2> a;
  fill(a, mats, 9);
  const std::vector<std::size_t> pick = {8, 1, 4};
  std::vector<std::byte> buf;
  a.pack(pick, buf);
  MaterialPoints<2> b;
  std::span<const std::byte> in(buf);
  ASSERT_EQ(b.unpack(in, mats), 3u);
  EXPECT_TRUE(in.empty());
  for (std::size_t k = 0; k < pick.size(); ++k) {
    const std::size_t p = pick[k];
    EXPECT_EQ(b.id[k], a.id[p]);
    EXPECT_EQ(b.mass[k], a.mass[p]);
    EXPECT_EQ(b.volume0[k], a.volume0[p]);
    EXPECT_EQ(b.x(k), a.x(p));
    EXPECT_EQ(b.v(k), a.v(p));
    EXPECT_EQ(b.F(k), a.F(p));
    EXPECT_EQ(b.grad_v(k), a.grad_v(p));
    EXPECT_EQ(b.sigma(k), a.sigma(p));
    EXPECT_EQ(b.material[k], a.material[p]);
    EXPECT_EQ(b.state_values[kStateValues * k + 1], a.state_values[kStateValues * p + 1]);
    EXPECT_EQ(bool(b.state_object[k]), bool(a.state_object[p]));
    if (a.state_object[p]) {
      EXPECT_EQ(dynamic_cast<History&>(*b.state_object[k]).data, dynamic_cast<History&>(*a.state_object[p]).data);
    }
  }
}

TEST(MaterialPoints, RemoveCompactsAndKeepsOrderAndHeavyState) {
  const MaterialTable mats = table();
  MaterialPoints<2> a;
  fill(a, mats, 7);
  const std::vector<std::size_t> gone = {0, 3, 4};
  a.remove(gone);
  ASSERT_EQ(a.size(), 4u);
  const std::uint64_t expect[] = {1001, 1002, 1005, 1006};
  for (std::size_t k = 0; k < 4; ++k) {
    EXPECT_EQ(a.id[k], expect[k]);
    const double p = double(expect[k] - 1000);
    EXPECT_EQ(a.x(k)[0], p);
    EXPECT_EQ(a.F(k)(0, 1), 0.1 * p);
    EXPECT_EQ(a.sigma(k)(2, 2), -p);
    EXPECT_EQ(a.state_values[kStateValues * k + 1], 7.0 * p);
    if (a.material[k] == 1) {
      EXPECT_EQ(dynamic_cast<History&>(*a.state_object[k]).data.size(), std::size_t(p));
    } else {
      EXPECT_FALSE(a.state_object[k]);
    }
  }
}

TEST(MaterialPoints, TruncatedImageIsAnError) {
  const MaterialTable mats = table();
  MaterialPoints<2> a;
  fill(a, mats, 3);
  std::vector<std::byte> buf;
  const std::vector<std::size_t> all = {0, 1, 2};
  a.pack(all, buf);
  buf.resize(buf.size() - 5);
  MaterialPoints<2> b;
  std::span<const std::byte> in(buf);
  EXPECT_THROW(b.unpack(in, mats), std::runtime_error);
}
