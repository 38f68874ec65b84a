// Per-point output fields declared by materials: Drucker-Prager's plastic state, the
// union over a scene's materials, and NaN for points whose material lacks a field.
#include <gtest/gtest.h>

#include <cmath>

#include "mpm/materials/drucker_prager.hpp"
#include "mpm/materials/linear_elastic.hpp"
#include "mpm/point_output.hpp"

using namespace talus::mpm;

namespace {
// Declares a 2-component field and one Drucker-Prager also declares, with other widths.
class Declaring final : public Material {
 public:
  explicit Declaring(int plastic_components) : plastic_components_(plastic_components) {}
  std::string_view type() const override { return "test_declaring"; }
  Matrix3d update(const Matrix3d&, double, const Matrix3d& s, StateRef) const override { return s; }
  double wave_speed(double, const StateRef&) const override { return 1.0; }
  std::vector<OutputField> output_fields() const override {
    return {{"pair", 2}, {"plastic_shear_strain", plastic_components_}};
  }
  void output_values(const StateRef& st, std::span<double> out) const override {
    out[0] = double(st.point_id);
    out[1] = -double(st.point_id);
    for (int c = 0; c < plastic_components_; ++c) out[2 + std::size_t(c)] = 0.5;
  }

 private:
  int plastic_components_;
};

DruckerPrager::Parameters sand() {
  DruckerPrager::Parameters p;
  p.youngs_modulus = 1e7;
  p.poisson_ratio = 0.3;
  p.friction_angle = 30;
  return p;
}
}  // namespace

TEST(PointOutput, DruckerPragerWritesItsPlasticState) {
  const DruckerPrager dp(sand());
  const auto fields = dp.output_fields();
  ASSERT_EQ(fields.size(), 3u);
  EXPECT_EQ(fields[0].name, "plastic_shear_strain");
  EXPECT_EQ(fields[1].name, "plastic_volumetric_strain");
  EXPECT_EQ(fields[2].name, "plastic_return");
  std::array<double, kStateValues> v{0.125, -0.5, 1.0, 9.0};
  const StateRef st{std::span<double, kStateValues>(v.data(), kStateValues), nullptr, 3};
  std::array<double, 3> out{};
  dp.output_values(st, out);
  EXPECT_EQ(out[0], 0.125);
  EXPECT_EQ(out[1], -0.5);
  EXPECT_EQ(out[2], 1.0);
}

TEST(PointOutput, UnionOfFieldsAndNaNWhereAMaterialLacksOne) {
  MaterialTable mats;
  mats.push_back(std::make_unique<LinearElastic>(1e6, 0.3));  // declares nothing
  mats.push_back(std::make_unique<DruckerPrager>(sand()));
  mats.push_back(std::make_unique<Declaring>(1));
  const auto fields = output_fields(mats);
  // First declaration order; the shared name appears once.
  ASSERT_EQ(fields.size(), 4u);
  EXPECT_EQ(fields[0].name, "plastic_shear_strain");
  EXPECT_EQ(fields[3].name, "pair");
  EXPECT_EQ(fields[3].components, 2);

  MaterialPoints<2> pts;
  for (int p = 0; p < 6; ++p) {
    MaterialPoints<2>::Init in;
    in.id = 10 + std::uint64_t(p);
    in.mass = in.volume = 1;
    in.material = p % 3;
    pts.append(in, mats);
  }
  pts.state_values[kStateValues * 1 + DruckerPrager::kPlasticShear] = 0.25;  // point 1 is Drucker-Prager
  const auto values = output_field_values(pts, mats, fields);
  ASSERT_EQ(values.size(), 4u);
  ASSERT_EQ(values[3].size(), 12u);
  for (std::size_t p = 0; p < 6; ++p) {
    const int m = int(p % 3);
    EXPECT_EQ(std::isnan(values[0][p]), m == 0) << p;
    EXPECT_EQ(std::isnan(values[1][p]), m != 1) << p;
    EXPECT_EQ(std::isnan(values[3][2 * p]), m != 2) << p;
    if (m == 2) {
      EXPECT_EQ(values[3][2 * p], 10.0 + double(p));
      EXPECT_EQ(values[3][2 * p + 1], -10.0 - double(p));
      EXPECT_EQ(values[0][p], 0.5);
    }
  }
  EXPECT_EQ(values[0][1], 0.25);
  EXPECT_EQ(values[1][1], 0.0);
}

TEST(PointOutput, OneNameWithTwoWidthsIsRefused) {
  MaterialTable mats;
  mats.push_back(std::make_unique<DruckerPrager>(sand()));
  mats.push_back(std::make_unique<Declaring>(3));
  EXPECT_THROW(output_fields(mats), std::logic_error);
}
