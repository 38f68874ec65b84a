// bench_rve: the seed 864-sphere simple shear (cases/rve/simple_shear_864.toml)
// for a fixed number of DEM steps; prints particle-steps per second and the RVE's
// memory footprint. Optionally writes the same packing as a LAMMPS data file so
// compare_lammps.sh runs LAMMPS on identical initial conditions.
//
//   bench_rve [--steps N] [--warmup N] [--chunk N] [--cells N] [--lammps-data FILE]
//
// --cells picks the seed packing: 6 (864, porosity 0.548, default), 5 (500, 0.738) or
// 7 (1372, 0.282, dense: many more contacts per particle).
//
// --warmup steps run first, untimed (from rest the lattice has no contacts; after
// ~1 s of shear, 27 116 steps, the packing is in its flowing regime).
#include <chrono>
#include <cstdio>
#include <cstdlib>
#include <cstring>
#include <fstream>
#include <iostream>
#include <string>

#include "dem/packing.hpp"
#include "dem/rve.hpp"

namespace {

using namespace talus::dem;

// Atom style sphere: id type diameter density x y z; triclinic (prism) box.
void write_lammps_data(const std::string& file, const Packing& p, double density) {
  std::ofstream out(file);
  out.precision(17);
  const Mat3& L = p.lattice;
  out << "talus seed RVE packing (bench_rve)\n\n"
      << p.particles.size() << " atoms\n1 atom types\n\n"
      << -0.5 * L(0, 0) << " " << 0.5 * L(0, 0) << " xlo xhi\n"
      << -0.5 * L(1, 1) << " " << 0.5 * L(1, 1) << " ylo yhi\n"
      << -0.5 * L(2, 2) << " " << 0.5 * L(2, 2) << " zlo zhi\n"
      << "0 0 0 xy xz yz\n\nAtoms # sphere\n\n";
  for (std::size_t i = 0; i < p.particles.size(); ++i) {
    const Vec3& x = p.particles.x[i];
    out << i + 1 << " 1 " << 2.0 * p.particles.radius[i] << " " << density << " " << x.x() << " " << x.y() << " "
        << x.z() << "\n";
  }
}

}  // namespace

int main(int argc, char** argv) {
  long steps = 20000, warmup = 0, chunk = 2712, cells = 6;  // chunk: the 0.1 s output interval of the scene
  std::string lammps_data;
  for (int a = 1; a < argc; ++a) {
    auto value = [&]() -> const char* {
      if (a + 1 >= argc) {
        std::cerr << "bench_rve: " << argv[a] << " needs a value\n";
        std::exit(2);
      }
      return argv[++a];
    };
    if (!std::strcmp(argv[a], "--steps")) steps = std::atol(value());
    else if (!std::strcmp(argv[a], "--warmup")) warmup = std::atol(value());
    else if (!std::strcmp(argv[a], "--chunk")) chunk = std::atol(value());
    else if (!std::strcmp(argv[a], "--cells")) cells = std::atol(value());
    else if (!std::strcmp(argv[a], "--lammps-data")) lammps_data = value();
    else {
      std::cerr << "usage: bench_rve [--steps N] [--warmup N] [--chunk N] [--cells N] [--lammps-data FILE]\n";
      return 2;
    }
  }
  if (steps < 1 || warmup < 0 || chunk < 1 || cells < 5 || cells > 7) {
    std::cerr << "bench_rve: --steps and --chunk must be positive, --warmup not negative, --cells 5..7\n";
    return 2;
  }

  // The scenes' values: FCC cells^3 in a 2 m box, d = 0.2 m, rho = 2650, kn = 2e7, kt = 2e6, mu = 0.3, c = 20.
  const double density = 2650.0, dt = 3.688e-5;
  const Packing packing = fcc_packing(static_cast<int>(cells), 2.0, 0.2, density);
  if (!lammps_data.empty()) write_lammps_data(lammps_data, packing, density);
  RveParams params;  // defaults are the seed's material
  Mat3 G = Mat3::Zero();
  G(0, 2) = 0.5;  // dv_x/dz, 1/s
  Rve rve(params, packing.particles, packing.lattice);
  rve.set_at_rest_in_lab(G);  // as LAMMPS starts: v = 0 in the lab
  if (dt > rve.critical_time_step()) {
    std::cerr << "bench_rve: dt " << dt << " s exceeds the critical step " << rve.critical_time_step() << " s\n";
    return 1;
  }

  Mat3 contact_sum = Mat3::Zero(), reynolds_sum = Mat3::Zero();  // step-weighted, over the timed run
  auto run = [&](long n, bool timed) {
    for (long done = 0; done < n;) {
      const long k = std::min(chunk, n - done);
      const StressAverage a = rve.advance(G, dt, static_cast<int>(k));
      if (timed) {
        contact_sum += static_cast<double>(k) * a.contact;
        reynolds_sum += static_cast<double>(k) * a.reynolds;
      }
      done += k;
    }
  };
  run(warmup, false);
  const auto t0 = std::chrono::steady_clock::now();
  run(steps, true);
  const double seconds = std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
  const double n = static_cast<double>(rve.particles().size());
  const double rate = n * static_cast<double>(steps) / seconds;
  std::printf("bench_rve: %zu particles, %ld warm-up + %ld timed steps (dt %g s, t = %.4g s at end)\n",
              rve.particles().size(), warmup, steps, dt, rve.time());
  std::printf("bench_rve: contacts %zu, coordination %.3f, memory_bytes %zu per RVE (+ %zu shared workspace per thread)\n",
              rve.contact_count(), rve.coordination(), rve.memory_bytes(), Rve::workspace().memory_bytes());
  std::printf("memory_bytes_per_rve %zu\n", rve.memory_bytes());  // machine-readable
  std::printf("bench_rve: %.3f s for %ld steps: %.4g particle-steps/s\n", seconds, steps, rate);
  // Mean stress over the timed steps (Pa, tension positive): xx yy zz xy xz yz, to set beside LAMMPS.
  const Mat3 sc = contact_sum / static_cast<double>(steps), sr = reynolds_sum / static_cast<double>(steps);
  std::printf("mean_contact_stress %.5g %.5g %.5g %.5g %.5g %.5g\n", sc(0, 0), sc(1, 1), sc(2, 2), sc(0, 1), sc(0, 2),
              sc(1, 2));
  std::printf("mean_reynolds_stress %.5g %.5g %.5g %.5g %.5g %.5g\n", sr(0, 0), sr(1, 1), sr(2, 2), sr(0, 1), sr(0, 2),
              sr(1, 2));
  std::printf("particle_steps_per_second %.6g\n", rate);  // machine-readable
  return 0;
}
