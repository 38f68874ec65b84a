// The stress one RVE of the slope's material hands back through DemRve::update for MPM steps of
// strain: the tangent dσ_yy/dε_yy after 1 and 8 monotone steps and of steps alternating in sign
// (the even/odd mode at an explicit step's limit), at the steps of cfl 0.4 and 0.2 on the 2, 1 and
// 0.5 cm grids, at 1000, 300 and 100 Pa (lowered by a uniaxial extension, then held).
// usage: rve_step_response [key=value ...]   (overrides of tests/coupling/standing_layer.toml)
#include <cmath>
#include <cstdio>
#include <string>
#include <vector>

#include "coupling/dem_rve_material.hpp"
#include "mpm/scene_keys.hpp"
#include "tests/coupling/coupled_scene_schema.hpp"

using namespace talus;
using dem::Mat3;

namespace {
struct Probe {
  const coupling::DemRve& m;
  std::unique_ptr<mpm::MaterialState> st;
  std::array<double, mpm::kStateValues> values{};
  Mat3 sigma = Mat3::Zero();
  mpm::StateRef ref() { return {std::span<double, mpm::kStateValues>(values), st.get(), 1}; }
  Mat3 step(const Mat3& G, double dt) { return sigma = m.update(G, dt, sigma, ref()); }
};
}  // namespace

int main(int argc, char** argv) {
  coupling::register_dem_rve();
  std::vector<std::string> sets;
  for (int i = 1; i < argc; ++i) sets.push_back(argv[i]);
  const scene::Scene scene = scene::Scene::load(
      talus::test::coupled_scene_schema(), std::string(TALUS_SOURCE_DIR) + "/tests/coupling/standing_layer.toml", sets);
  const auto material = mpm::make_material(scene, "materials.0");
  const auto& m = static_cast<const coupling::DemRve&>(*material);
  const double M = m.packing().constrained_modulus, rho = *m.bulk_density();
  const double c = std::sqrt(M / rho);
  std::printf("M %.4g Pa rho %.4g c %.4g m/s p0 %.4g time_scale %.3g dt_dem %.4g\n", M, rho, c, m.packing().pressure,
              m.settings().time_scale, m.settings().dt_dem);
  const double dt_hold = 2e-4;
  for (double target : {1000.0, 300.0, 100.0}) {
    Probe base{m, m.make_state()};
    base.step(Mat3::Zero(), dt_hold);
    // Lower the pressure by a uniaxial (y) extension, then hold to relax.
    for (int k = 0; k < 4000 && -base.sigma.trace() / 3 > target; ++k) {
      Mat3 G = Mat3::Zero();
      G(1, 1) = 1e-6 / dt_hold;
      base.step(G, dt_hold);
    }
    for (int k = 0; k < 200; ++k) base.step(Mat3::Zero(), dt_hold);
    const double p = -base.sigma.trace() / 3;
    std::printf("state p = %.4g Pa syy %.4g sxx %.4g Z %.3f\n", p, base.sigma(1, 1), base.sigma(0, 0),
                static_cast<coupling::RvePointState&>(*base.st).rve().coordination());
    for (double h : {0.02, 0.01, 0.005}) {
      for (double cfl : {0.4, 0.2}) {
        const double dt = cfl * h / c;
        for (double de : {1e-6, 1e-5}) {
          // monotone: 8 steps of compression de each; alternating: +de, -de, ... 16 steps
          auto run = [&](bool alternate) {
            Probe pr{m, base.st->clone()};
            pr.sigma = base.sigma;
            Probe ref{m, base.st->clone()};
            ref.sigma = base.sigma;
            double sum = 0;
            int n = 0;
            double eps = 0;
            for (int k = 0; k < 16; ++k) {
              Mat3 G = Mat3::Zero();
              const double sgn = alternate ? (k % 2 == 0 ? 1.0 : -1.0) : 1.0;
              G(1, 1) = -sgn * de / dt;
              pr.step(G, dt);
              ref.step(Mat3::Zero(), dt);
              eps += sgn * de;
              const double ds = -(pr.sigma(1, 1) - ref.sigma(1, 1));
              if (alternate) {
                if (k >= 4) { sum += (k % 2 == 0 ? ds : -ds); ++n; }  // amplitude of the alternation
              } else if (k == 0 || k == 7) {
                std::printf("      monotone after %d steps: tangent %.4f M\n", k + 1, ds / eps / M);
              }
            }
            if (alternate) {
              // ds alternates between ~de*Malt (after +) and ~0 (after -): mean (ds_even - ds_odd)/de
              std::printf("      alternating: tangent %.4f M\n", 2.0 * sum / n / de / M);
            }
          };
          std::printf("   h %.3g cfl %.2g dt %.4g (%d substeps) de %.0e\n", h, cfl, dt, m.substeps(dt), de);
          run(false);
          run(true);
        }
      }
    }
  }
}
