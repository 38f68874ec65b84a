#include "app/rve_summary.hpp"

#include <iostream>
#include <sstream>

#include "app/inertial_number_warning.hpp"
#include "app/json_text.hpp"
#include "coupling/dem_rve_material.hpp"

namespace talus::app {

template <int D>
std::string rve_summary_json(const mpm::MaterialTable& materials, const mpm::MaterialPoints<D>& points,
                             double wall_seconds, MPI_Comm comm) {
  // This invocation's cost (the rates) from the materials; the run's totals (a restart
  // included) from the points, which carry theirs through checkpoints and migrations.
  double segment_particle_steps = 0, seconds = 0;
  bool any = false;
  for (const auto& m : materials)
    if (const auto* rve = dynamic_cast<const coupling::DemRve*>(m.get())) {
      any = true;
      segment_particle_steps += rve->statistics().particle_steps;
      seconds += rve->statistics().seconds;
    }
  if (!any) return "";
  coupling::RveStatistics sum;
  // Memory of the RVEs this rank holds (an RVE and its one rollback copy).
  double bytes = 0, rves = 0;
  for (const auto& s : points.state_object)
    if (const auto* r = dynamic_cast<const coupling::RvePointState*>(s.get())) {
      bytes += double(r->memory_bytes()), rves += 1;
      sum.particle_steps += r->particle_steps;
      sum.updates += r->run.updates;
      sum.resets += static_cast<std::uint64_t>(r->resets);
      sum.without_pressure += r->run.without_pressure;
      sum.slept_updates += r->run.slept_updates;
      sum.sleeps += r->run.sleeps;
      sum.particle_steps_saved += r->run.particle_steps_saved;
      sum.largest_inertial_number = std::max(sum.largest_inertial_number, r->run.largest_inertial_number);
      sum.largest_physical = std::max(sum.largest_physical, r->run.largest_physical);
      for (std::size_t b = 0; b < coupling::RveStatistics::kBins; ++b)
        sum.histogram[b] += r->run.histogram[b], sum.physical_histogram[b] += r->run.physical_histogram[b];
    }
  int ranks = 1, rank = 0;
  MPI_Comm_size(comm, &ranks);
  MPI_Comm_rank(comm, &rank);
  double local[11] = {sum.particle_steps, seconds, double(sum.updates), double(sum.without_pressure), bytes, rves,
                      double(sum.resets), segment_particle_steps, double(sum.slept_updates), double(sum.sleeps),
                      sum.particle_steps_saved};
  double total[11];
  MPI_Reduce(local, total, 11, MPI_DOUBLE, MPI_SUM, 0, comm);
  double largest_local[2] = {sum.largest_inertial_number, sum.largest_physical}, largest_all[2] = {0, 0};
  MPI_Reduce(largest_local, largest_all, 2, MPI_DOUBLE, MPI_MAX, 0, comm);
  const double largest = largest_all[0], largest_phys = largest_all[1];
  coupling::RveStatistics all;
  MPI_Reduce(sum.histogram.data(), all.histogram.data(), coupling::RveStatistics::kBins, MPI_DOUBLE, MPI_SUM, 0, comm);
  MPI_Reduce(sum.physical_histogram.data(), all.physical_histogram.data(), coupling::RveStatistics::kBins, MPI_DOUBLE,
             MPI_SUM, 0, comm);
  all.largest_inertial_number = largest;
  if (rank != 0) return "";
  const double p95 = all.quantile(0.95);
  const double p95_phys = coupling::RveStatistics::quantile(all.physical_histogram, 0.95, largest_phys);
  auto num = [](double v) { return json_number(v, 10); };
  std::ostringstream j;
  j << "  \"rve_particle_steps\": " << num(total[0]) << ",\n"
    << "  \"rve_particle_steps_per_second_per_rank\": " << num(wall_seconds > 0 ? total[7] / wall_seconds / ranks : 0)
    << ",\n"
    << "  \"rve_time_fraction\": " << num(wall_seconds > 0 ? total[1] / (wall_seconds * ranks) : 0) << ",\n"
    << "  \"rve_updates\": " << num(total[2]) << ",\n"
    << "  \"rve_updates_without_pressure\": " << num(total[3]) << ",\n"
    << "  \"rve_thin_box_resets\": " << num(total[6]) << ",\n"
    << "  \"rve_slept_updates\": " << num(total[8]) << ",\n"
    << "  \"rve_sleeps\": " << num(total[9]) << ",\n"
    << "  \"rve_particle_steps_saved\": " << num(total[10]) << ",\n"
    << "  \"inertial_number_max\": " << num(largest) << ",\n"
    << "  \"inertial_number_p95\": " << num(p95) << ",\n"
    << "  \"inertial_number_physical_max\": " << num(largest_phys) << ",\n"
    << "  \"inertial_number_physical_p95\": " << num(p95_phys) << ",\n"
    << "  \"inertial_number_note\": \"I = gamma_dot d sqrt(rho_s / p): inertial_number_* is the RVEs' I_RVE (time_scale included), "
       "inertial_number_physical_* the flow's own I_phys = I_RVE / time_scale; over every point update with p above 1 % of the preparation pressure (below: rve_updates_without_pressure, a granular gas); p95 is the upper edge of its 0.1-decade bin\",\n"
    << "  \"rve_memory_bytes_per_point\": " << num(total[5] > 0 ? total[4] / total[5] : 0) << ",\n";
  std::cerr << inertial_number_warning(p95, largest, p95_phys, largest_phys);
  return j.str();
}

template std::string rve_summary_json<2>(const mpm::MaterialTable&, const mpm::MaterialPoints<2>&, double, MPI_Comm);
template std::string rve_summary_json<3>(const mpm::MaterialTable&, const mpm::MaterialPoints<3>&, double, MPI_Comm);

}  // namespace talus::app
