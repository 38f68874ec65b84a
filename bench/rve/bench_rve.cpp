// bench_rve: the seed 864-sphere simple shear (cases/rve/simple_shear_864.toml)
// for a fixed number of DEM steps; prints particle-steps per second and the RVE's
// memory footprint. Optionally writes the same packing as a LAMMPS data file so
// compare_lammps.sh runs LAMMPS on identical initial conditions.
//
//   bench_rve [--steps N] [--warmup N] [--chunk N] [--cells N] [--lammps-data FILE]
//   bench_rve --packing FILE [--rate R] [--dt DT] [--steps N] [--chunk N] [--lammps-data FILE]
//   bench_rve [--packing FILE | --cells N] --effects [--steps N]
//
// --cells picks the seed packing: 6 (864, porosity 0.548, default), 5 (500, 0.738) or
// 7 (1372, 0.282, dense: many more contacts per particle).
// --packing runs a prepared packing (talus prepare; the default column's 100 spheres)
// with its own material under the element test's first shear, dv_x/dy = R (3 1/s),
// DEM step DT (5e-6 s), in calls of --chunk steps (20: the element test's MPM
// step), each after mark_rollback() as the coupled material does: the coupled case.
// --effects runs the case with the material's effects switched on one at a time over a
// bare RVE (frictionless, so non-rotating in the force loop, no dashpot, no ledger), in
// two alternating rounds (the faster of each kept), and prints each one's rate.
//
// Instruction counts of the timed steps alone (the warm-up runs uninstrumented):
//   valgrind --tool=callgrind --instr-atstart=no bench_rve --cells 7 --warmup 13558 --steps 500
//
// --warmup steps run first, untimed (from rest the lattice has no contacts; after
// ~1 s of shear, 27 116 steps, the packing is in its flowing regime).
#include <chrono>
#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <cstring>
#include <fstream>
#include <iostream>
#include <string>
#include <utility>

#if __has_include(<valgrind/callgrind.h>)
#include <valgrind/callgrind.h>  // instruction counts of the timed steps only (valgrind --instr-atstart=no)
#else
#define CALLGRIND_START_INSTRUMENTATION
#define CALLGRIND_STOP_INSTRUMENTATION
#endif

#include "bench/bench_args.hpp"
#include "coupling/io/prepared_packing_hdf5.hpp"
#include "dem/isa_dispatch.hpp"
#include "dem/packing.hpp"
#include "dem/rve.hpp"

namespace {

using namespace talus::dem;

// Atom style sphere: id type diameter density x y z; triclinic (prism) box. One
// atom type per sphere when `per_atom_types` (compare_lammps.sh scales LAMMPS's
// Langevin drag per type to the same c for every mass).
void write_lammps_data(const std::string& file, const Particles& p, const Mat3& L, bool per_atom_types) {
  std::ofstream out(file);
  out.precision(17);
  const std::size_t types = per_atom_types ? p.size() : 1;
  out << "talus RVE packing (bench_rve)\n\n"
      << p.size() << " atoms\n" << types << " atom types\n\n"
      << -0.5 * L(0, 0) << " " << 0.5 * L(0, 0) << " xlo xhi\n"
      << -0.5 * L(1, 1) << " " << 0.5 * L(1, 1) << " ylo yhi\n"
      << -0.5 * L(2, 2) << " " << 0.5 * L(2, 2) << " zlo zhi\n"
      << L(0, 1) << " " << L(0, 2) << " " << L(1, 2) << " xy xz yz\n\nAtoms # sphere\n\n";
  for (std::size_t i = 0; i < p.size(); ++i) {
    const Vec3& x = p.x[i];
    const double r = p.radius[i], density = p.mass[i] / (4.0 / 3.0 * 3.141592653589793 * r * r * r);
    out << i + 1 << " " << (per_atom_types ? i + 1 : 1) << " " << 2.0 * r << " " << density << " " << x.x() << " "
        << x.y() << " " << x.z() << "\n";
  }
}

// Particle-steps per second of `params` on the case, `steps` steps from rest; and the coordination at the end.
std::pair<double, double> rate_of(const RveParams& params, const Particles& particles, const Mat3& lattice,
                                  const Mat3& G, double dt, long steps, long chunk, bool mark) {
  Rve rve(params, particles, lattice);
  rve.set_at_rest_in_lab(G);
  const auto t0 = std::chrono::steady_clock::now();
  for (long done = 0; done < steps; done += chunk) {
    if (mark) rve.mark_rollback();
    rve.advance(G, dt, static_cast<int>(std::min(chunk, steps - done)));
  }
  const double seconds = std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
  return {static_cast<double>(rve.particles().size()) * static_cast<double>(steps) / seconds, rve.coordination()};
}

int effect_costs(const RveParams& material, const Particles& particles, const Mat3& lattice, const Mat3& G,
                 double dt, long steps, long chunk, bool mark) {
  RveParams bare = material;
  bare.contact.tangential = "none";
  bare.contact.normal_damping = bare.contact.tangential_damping = 0.0;
  bare.energy_ledger = false;
  RveParams tangential = bare, dashpot = bare, ledger = bare;
  tangential.contact.tangential = material.contact.tangential == "none" ? "history" : material.contact.tangential;
  dashpot.contact.normal_damping = material.contact.normal_damping > 0 ? material.contact.normal_damping : 20.0;
  ledger.energy_ledger = true;
  RveParams full = material;
  full.contact.tangential = tangential.contact.tangential;
  full.contact.normal_damping = dashpot.contact.normal_damping;
  full.energy_ledger = true;
  const std::pair<const char*, RveParams> cases[] = {{"bare", bare},
                                                     {"+tangential(+rotation)", tangential},
                                                     {"+normal_dashpot", dashpot},
                                                     {"+energy_ledger", ledger},
                                                     {"all", full}};
  double best[5] = {0, 0, 0, 0, 0}, z[5] = {0, 0, 0, 0, 0};
  for (int round = 0; round < 2; ++round)
    for (int k = 0; k < 5; ++k) {
      const auto [r, coordination] = rate_of(cases[k].second, particles, lattice, G, dt, steps, chunk, mark);
      if (r > best[k]) best[k] = r;
      z[k] = coordination;
    }
  std::printf("bench_rve --effects: %zu particles, %ld steps each from rest, best of 2 rounds\n", particles.size(),
              steps);
  for (int k = 0; k < 5; ++k)
    std::printf("effect %-24s %.4g particle-steps/s  cost x%.3f of bare  (coordination %.2f at the end)\n",
                cases[k].first, best[k], best[0] / best[k], z[k]);
  return 0;
}

}  // namespace

int main(int argc, char** argv) {
  long steps = 20000, warmup = 0, chunk = 0, cells = 6;  // chunk 0: the case's own (below)
  double rate = 3.0, dt = 0.0;                            // --packing: 1/s, s (0: the case's own)
  std::string lammps_data, packing_file;
  bool effects = false;  // --effects: the cost of each contact effect over a bare RVE (below)
  for (int a = 1; a < argc; ++a) {
    auto value = [&] { return talus::bench::option_value(argc, argv, a, "bench_rve"); };
    if (!std::strcmp(argv[a], "--steps")) steps = std::atol(value());
    else if (!std::strcmp(argv[a], "--warmup")) warmup = std::atol(value());
    else if (!std::strcmp(argv[a], "--chunk")) chunk = std::atol(value());
    else if (!std::strcmp(argv[a], "--cells")) cells = std::atol(value());
    else if (!std::strcmp(argv[a], "--lammps-data")) lammps_data = value();
    else if (!std::strcmp(argv[a], "--packing")) packing_file = value();
    else if (!std::strcmp(argv[a], "--rate")) rate = std::atof(value());
    else if (!std::strcmp(argv[a], "--dt")) dt = std::atof(value());
    else if (!std::strcmp(argv[a], "--effects")) effects = true;
    else {
      std::cerr << "usage: bench_rve [--steps N] [--warmup N] [--chunk N] [--cells N] [--lammps-data FILE]\n"
                   "       bench_rve --packing FILE [--rate R] [--dt DT] [--steps N] [--chunk N] [--lammps-data FILE]\n";
      return 2;
    }
  }
  const bool prepared = !packing_file.empty();
  if (chunk == 0) chunk = prepared ? 20 : 2712;  // the element test's MPM step; the seed scene's 0.1 s output
  if (dt == 0.0) dt = prepared ? 5.0e-6 : 3.688e-5;
  if (steps < 1 || warmup < 0 || chunk < 1 || cells < 5 || cells > 7 || !(dt > 0) || !std::isfinite(rate)) {
    std::cerr << "bench_rve: --steps and --chunk must be positive, --warmup not negative, --cells 5..7, --dt > 0\n";
    return 2;
  }

  Mat3 G = Mat3::Zero();
  RveParams params;  // defaults are the seed's material
  Particles particles;
  Mat3 lattice;
  if (prepared) {
    talus::coupling::PreparedPacking pk;
    try {
      pk = talus::coupling::io::read_prepared_packing(packing_file);
    } catch (const std::exception& e) {
      std::cerr << "bench_rve: " << e.what() << "\n";
      return 2;
    }
    params = pk.params;
    particles = pk.state.particles;
    lattice = pk.state.L;
    G(0, 1) = rate;  // dv_x/dy, 1/s
    // For compare_lammps.sh: the material (kn, gamma_n, kt, mu, c; SI) and the box (m).
    const ContactParams& c = params.contact;
    std::printf("material %.10g %.10g %.10g %.10g %.10g\n", c.kn, c.normal_damping, c.kt, c.friction, params.damping);
    std::printf("box %.10g %.10g %.10g\n", lattice(0, 0), lattice(1, 1), lattice(2, 2));
  } else {
    // The scenes' values: FCC cells^3 in a 2 m box, d = 0.2 m, rho = 2650, kn = 2e7, kt = 2e6, mu = 0.3, c = 20.
    const Packing packing = fcc_packing(static_cast<int>(cells), 2.0, 0.2, 2650.0);
    particles = packing.particles;
    lattice = packing.lattice;
    G(0, 2) = 0.5;  // dv_x/dz, 1/s
  }
  if (!lammps_data.empty()) write_lammps_data(lammps_data, particles, lattice, prepared);
  Rve rve(params, particles, lattice);
  rve.set_at_rest_in_lab(G);  // as LAMMPS starts (and talus rve from a packing): v = 0 in the lab
  if (dt > rve.critical_time_step()) {
    std::cerr << "bench_rve: dt " << dt << " s exceeds the critical step " << rve.critical_time_step() << " s\n";
    return 1;
  }

  if (effects) return effect_costs(params, particles, lattice, G, dt, steps, chunk, prepared);

  Mat3 contact_sum = Mat3::Zero(), reynolds_sum = Mat3::Zero();  // step-weighted, over the timed run
  auto run = [&](long n, bool timed) {
    for (long done = 0; done < n;) {
      const long k = std::min(chunk, n - done);
      if (prepared) rve.mark_rollback();  // the coupled material's pattern: one mark per MPM step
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
  CALLGRIND_START_INSTRUMENTATION;
  run(steps, true);
  CALLGRIND_STOP_INSTRUMENTATION;
  const double seconds = std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
  const double n = static_cast<double>(rve.particles().size());
  const double speed = n * static_cast<double>(steps) / seconds;
  std::printf("bench_rve: %zu particles, %ld warm-up + %ld timed steps (dt %g s, t = %.4g s at end)\n",
              rve.particles().size(), warmup, steps, dt, rve.time());
  std::printf("bench_rve: contacts %zu, coordination %.3f, memory_bytes %zu per RVE (+ %zu shared workspace per thread)\n",
              rve.contact_count(), rve.coordination(), rve.memory_bytes(), Rve::workspace().memory_bytes());
  std::printf("memory_bytes_per_rve %zu\n", rve.memory_bytes());  // machine-readable
  std::printf("memory_bytes_per_particle %.0f\n", static_cast<double>(rve.memory_bytes()) / n);
  const Rve::MemoryParts mp = rve.memory_parts();
  std::printf("bench_rve: bytes per particle: particles %.0f (x, v, omega, f, tau) + radius, mass, inertia %.0f "
              "(%.0f shared by the RVEs of the packing), build positions and wraps %.0f, pair list %.0f (%zu pairs), "
              "springs %.0f (%zu contacts); rollback copy: particles %.0f, build positions %.0f, springs %.0f\n",
              mp.particles / n, mp.constants / n, mp.constants_whole / n, mp.build / n, mp.pairs / n, rve.pair_count(),
              mp.springs / n, rve.contact_count(), mp.rollback_particles / n, mp.rollback_build / n,
              mp.rollback_springs / n);
  // The coupled case: the constants' share vanishes among the points of a packing (128 in the default column).
  std::printf("memory_bytes_per_particle_without_constants %.0f\n",
              static_cast<double>(rve.memory_bytes() - mp.constants) / n);
  std::printf("bench_rve: %.3f s for %ld steps: %.4g particle-steps/s\n", seconds, steps, speed);
  std::printf("isa %s\n", isa::name(isa::active()));  // the force loop's vector level (TALUS_ISA caps it)
  // Mean stress over the timed steps (Pa, tension positive): xx yy zz xy xz yz, to set beside LAMMPS.
  const Mat3 sc = contact_sum / static_cast<double>(steps), sr = reynolds_sum / static_cast<double>(steps);
  std::printf("mean_contact_stress %.5g %.5g %.5g %.5g %.5g %.5g\n", sc(0, 0), sc(1, 1), sc(2, 2), sc(0, 1), sc(0, 2),
              sc(1, 2));
  std::printf("mean_reynolds_stress %.5g %.5g %.5g %.5g %.5g %.5g\n", sr(0, 0), sr(1, 1), sr(2, 2), sr(0, 1), sr(0, 2),
              sr(1, 2));
  std::printf("particle_steps_per_second %.6g\n", speed);  // machine-readable
  return 0;
}
