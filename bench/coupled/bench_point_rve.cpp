// bench_point_rve: one coupled material point's RVE as the dem_rve material drives
// it: a prepared packing (talus prepare; the default column's 100 spheres), a
// mark_rollback() and one advance() of --chunk substeps per MPM step, under a lab
// ∇v with a lower-triangle part, so that the RVE frame turns at every substep (the
// coupled case; bench_rve's upper shear never turns it). Prints particle-steps per
// second, the RVE's memory per particle and the mean lab stress to 17 digits (two
// builds with the same arithmetic print the same digits).
//
//   bench_point_rve --packing FILE [--steps N] [--warmup N] [--chunk N] [--dt DT]
//                   [--grad gxx,gxy,gyx,gyy]     (1/s; default -0.1,2,-0.5,0.1)
//                   [--stress mean|last]         (which substeps sum their stress, dem::SubstepStress:
//                                                 `last` is a coupled step no output reads; default mean)
//   bench_point_rve --packing FILE --recompute-forces [--warmup N]
// --recompute-forces: whether a rollback copy could drop its forces and torques and
// recompute them from its positions, velocities and springs (Rve::measure, dt = 0):
// after the warm-up, a copy with recomputed forces is advanced beside the RVE for
// --steps substeps; prints how far its forces, and then its stresses, are off.
//
// It also prints the heap allocations of the timed steps (a counting operator new).
// Instruction counts of the timed steps alone:
//   valgrind --tool=callgrind --instr-atstart=no bench_point_rve --packing P.h5 --steps 4000 --warmup 2000
#include <atomic>
#include <chrono>
#include <cstdio>
#include <cstdlib>
#include <cstring>
#include <iostream>
#include <new>
#include <string>

#if __has_include(<valgrind/callgrind.h>)
#include <valgrind/callgrind.h>
#else
#define CALLGRIND_START_INSTRUMENTATION
#define CALLGRIND_STOP_INSTRUMENTATION
#endif

#include "bench/bench_args.hpp"
#include "coupling/io/prepared_packing_hdf5.hpp"
#include "dem/rve.hpp"

// Every heap allocation of the program, counted (the timed steps should make none: issue 11
// §2, no allocation per call). Replacing the global operator new is the counting allocator.
static std::atomic<long> allocations{0};
void* operator new(std::size_t size) {
  allocations.fetch_add(1, std::memory_order_relaxed);
  if (void* p = std::malloc(size == 0 ? 1 : size)) return p;
  throw std::bad_alloc();
}
void operator delete(void* p) noexcept { std::free(p); }
void operator delete(void* p, std::size_t) noexcept { std::free(p); }

int main(int argc, char** argv) {
  using namespace talus::dem;
  long steps = 20000, warmup = 2000, chunk = 20;
  double dt = 5.0e-6;
  double g[4] = {-0.1, 2.0, -0.5, 0.1};
  std::string packing_file;
  bool recompute = false;
  SubstepStress sums = SubstepStress::mean;
  for (int a = 1; a < argc; ++a) {
    auto value = [&] { return talus::bench::option_value(argc, argv, a, "bench_point_rve"); };
    if (!std::strcmp(argv[a], "--steps")) steps = std::atol(value());
    else if (!std::strcmp(argv[a], "--warmup")) warmup = std::atol(value());
    else if (!std::strcmp(argv[a], "--chunk")) chunk = std::atol(value());
    else if (!std::strcmp(argv[a], "--dt")) dt = std::atof(value());
    else if (!std::strcmp(argv[a], "--packing")) packing_file = value();
    else if (!std::strcmp(argv[a], "--recompute-forces")) recompute = true;
    else if (!std::strcmp(argv[a], "--stress")) {
      const std::string which = value();
      if (which != "mean" && which != "last") {
        std::cerr << "bench_point_rve: --stress is mean or last\n";
        return 2;
      }
      sums = which == "last" ? SubstepStress::last : SubstepStress::mean;
    }
    else if (!std::strcmp(argv[a], "--grad")) {
      if (std::sscanf(value(), "%lf,%lf,%lf,%lf", &g[0], &g[1], &g[2], &g[3]) != 4) {
        std::cerr << "bench_point_rve: --grad needs gxx,gxy,gyx,gyy\n";
        return 2;
      }
    } else {
      std::cerr << "usage: bench_point_rve --packing FILE [--steps N] [--warmup N] [--chunk N] [--dt DT] "
                   "[--grad gxx,gxy,gyx,gyy] [--stress mean|last]\n";
      return 2;
    }
  }
  if (packing_file.empty() || steps < 1 || warmup < 0 || chunk < 1 || !(dt > 0)) {
    std::cerr << "bench_point_rve: needs --packing FILE; --steps, --chunk, --dt positive, --warmup not negative\n";
    return 2;
  }
  talus::coupling::PreparedPacking pk;
  try {
    pk = talus::coupling::io::read_prepared_packing(packing_file);
  } catch (const std::exception& e) {
    std::cerr << "bench_point_rve: " << e.what() << "\n";
    return 2;
  }
  Mat3 G = Mat3::Zero();  // plane strain, as the 2D MPM hands it
  G(0, 0) = g[0], G(0, 1) = g[1], G(1, 0) = g[2], G(1, 1) = g[3];
  Rve rve(pk.params, pk.state.particles, pk.state.L);
  if (dt > rve.critical_time_step()) {
    std::cerr << "bench_point_rve: dt " << dt << " s exceeds the critical step " << rve.critical_time_step() << " s\n";
    return 1;
  }
  Mat3 stress_sum = Mat3::Zero(), last_sum = Mat3::Zero();  // k x each call's mean; each call's last
  auto run = [&](long n, bool timed) {
    for (long done = 0; done < n;) {
      const long k = std::min(chunk, n - done);
      rve.mark_rollback();  // the coupled material's pattern: one mark per MPM step
      const StressAverage a = rve.advance(G, dt, static_cast<int>(k), sums);
      if (timed) stress_sum += static_cast<double>(k) * (a.contact + a.reynolds);
      if (timed) last_sum += a.last;
      done += k;
    }
  };
  run(warmup, false);
  if (recompute) {
    Rve copy = Rve::restore(pk.params, rve.state());  // bitwise the RVE (the rollback's restore)
    copy.measure(G);                                  // forces and torques recomputed from x, v, springs
    auto largest_off = [](const std::vector<Vec3>& a, const std::vector<Vec3>& b) {
      double off = 0.0, size = 0.0;
      for (std::size_t i = 0; i < a.size(); ++i) off = std::max(off, (a[i] - b[i]).norm()), size = std::max(size, b[i].norm());
      return off / size;
    };
    std::printf("recomputed forces: largest |f - f_kept| / largest |f_kept| = %.3g, torques %.3g\n",
                largest_off(copy.particles().force, rve.particles().force),
                largest_off(copy.particles().torque, rve.particles().torque));
    for (long done = 0; done < steps; done += chunk) {
      const int k = static_cast<int>(std::min(chunk, steps - done));
      const StressAverage a = rve.advance(G, dt, k), b = copy.advance(G, dt, k);
      const Mat3 sa = a.contact + a.reynolds, sb = b.contact + b.reynolds;
      if (done == 0 || done + k >= steps)
        std::printf("after %ld substeps: |sigma_copy - sigma| / |sigma| = %.3g (call mean)\n", done + k,
                    (sb - sa).norm() / sa.norm());
    }
    return 0;
  }
  const long allocated_before = allocations.load();
  const auto t0 = std::chrono::steady_clock::now();
  CALLGRIND_START_INSTRUMENTATION;
  run(steps, true);
  CALLGRIND_STOP_INSTRUMENTATION;
  const double seconds = std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
  const long allocated = allocations.load() - allocated_before;
  const double n = static_cast<double>(rve.particles().size());
  std::printf("bench_point_rve: %zu particles, %ld warm-up + %ld timed steps in calls of %ld (dt %g s), "
              "contacts %zu, listed pairs %zu, rebases %llu\n",
              rve.particles().size(), warmup, steps, chunk, dt, rve.contact_count(), rve.pair_count(),
              static_cast<unsigned long long>(rve.rebases()));
  std::printf("memory_bytes_per_particle %.0f\n", static_cast<double>(rve.memory_bytes()) / n);
  std::printf("allocations_in_timed_steps %ld (%ld calls)\n", allocated, (steps + chunk - 1) / chunk);
  const Mat3 s = stress_sum / static_cast<double>(steps);
  std::printf("mean_stress %.17g %.17g %.17g %.17g\n", s(0, 0), s(1, 1), s(2, 2), s(0, 1));
  const Mat3 l = last_sum / static_cast<double>((steps + chunk - 1) / chunk);  // what the coupled point gets
  std::printf("mean_last_stress %.17g %.17g %.17g %.17g\n", l(0, 0), l(1, 1), l(2, 2), l(0, 1));
  std::printf("particle_steps_per_second %.6g\n", n * static_cast<double>(steps) / seconds);
  return 0;
}
