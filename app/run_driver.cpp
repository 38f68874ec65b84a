#include "app/run_driver.hpp"

#include <algorithm>
#include <chrono>
#include <cmath>
#include <cstdio>
#include <ctime>
#include <fstream>
#include <iomanip>
#include <iostream>
#include <limits>
#include <numeric>
#include <sstream>

#include "app/rve_summary.hpp"
#include "coupling/dem_rve_material.hpp"
#include "coupling/rve_effects.hpp"
#include "mpm/effects_in_force.hpp"
#include "app/duration_text.hpp"
#include "app/interrupt.hpp"
#include "app/json_text.hpp"
#include "app/output_series.hpp"
#include "dem/rve.hpp"
#include "mpm/io/vtk_output.hpp"
#include "mpm/parallel/cost_partition.hpp"
#include "mpm/parallel/grid_reduction.hpp"
#include "mpm/parallel/point_distribution.hpp"
#include "mpm/parallel/step_sync.hpp"
#include "mpm/point_output.hpp"
#include "mpm/time_reached.hpp"

namespace talus::app {

namespace fs = std::filesystem;
using Clock = std::chrono::steady_clock;

std::string first_error(MPI_Comm comm, const std::string& local_error) {
  int rank = 0, size = 1;
  MPI_Comm_rank(comm, &rank);
  MPI_Comm_size(comm, &size);
  const int mine = local_error.empty() ? size : rank;
  int first = size;
  MPI_Allreduce(&mine, &first, 1, MPI_INT, MPI_MIN, comm);
  if (first == size) return "";
  int length = static_cast<int>(local_error.size());
  MPI_Bcast(&length, 1, MPI_INT, first, comm);
  std::string message = rank == first ? local_error : std::string(static_cast<std::size_t>(length), ' ');
  MPI_Bcast(message.data(), length, MPI_CHAR, first, comm);
  return size > 1 && first != 0 ? "(rank " + std::to_string(first) + ") " + message : message;
}

namespace {

template <int D>
class Run {
 public:
  Run(mpm::Solver<D>& solver, const RunSetup& setup)
      : solver_(solver), setup_(setup), sync_(MPI_COMM_WORLD), distribution_(MPI_COMM_WORLD, solver.grid()),
        reducer_(MPI_COMM_WORLD, solver.grid().num_nodes(),
                 {{0, 1},
                  {solver.grid().num_nodes(), D},
                  {(1 + D) * solver.grid().num_nodes(), D}}),
        points_pvd_(setup.out / "scene.pvd"), grid_pvd_(setup.out / "grid.pvd"), rve_output_(setup.rve_points) {
    MPI_Comm_rank(MPI_COMM_WORLD, &rank_);
    MPI_Comm_size(MPI_COMM_WORLD, &size_);
  }

  int run();

 private:
  void hook_up();
  void start();
  void write_output();
  void write_checkpoint(const fs::path& file, const std::string& reason);
  void progress(bool force);
  void write_summary(const std::string& status, const std::string& message);
  int interrupted(int signal);
  // Phases of run():
  void announce();
  void schedule_from_start();
  bool step_everywhere(std::string& trouble);  // false: this or another rank failed the step
  void outputs_due();
  int stopped_by_trouble(const std::string& trouble);
  int finish();
  std::uint64_t total_points() const;
  void say(const std::string& line) const {
    if (rank_ == 0) std::cout << line << std::endl;
  }

  mpm::Solver<D>& solver_;
  const RunSetup& setup_;
  int rank_ = 0, size_ = 1;
  mpm::parallel::StepSync sync_;
  mpm::parallel::PointDistribution<D> distribution_;
  mpm::parallel::ActiveNodeReducer reducer_;
  mpm::io::VtkMpiSession vtk_;
  mpm::io::PvdSeries points_pvd_, grid_pvd_;
  RvePointOutput<D> rve_output_;
  OutputSeries outputs_{0, 0.0, 0.0}, checkpoints_{1, 0.0, 0.0};  // set by schedule_from_start()
  std::uint64_t start_steps_ = 0, rebalances_ = 0, migrated_ = 0;
  double start_time_ = 0, first_dt_ = 0;
  Clock::time_point wall_start_, last_progress_;
  std::string last_checkpoint_;
  std::uint64_t points_total_ = 0;
  double last_output_time_ = -1;
  double comm_seconds_ = 0;  // this rank's time in grid sums and dt agreement
  double grid_sum_seconds_ = 0;  // the part of it inside the grid's allreduce (the rest is waiting)
  // The fastest grid sum and their count: calls x fastest is the allreduce's cost on a quiet machine.
  double grid_sum_fastest_ = std::numeric_limits<double>::infinity();
  std::uint64_t grid_sums_ = 0;
  // parallel.rank_cpu: this rank's CPU seconds inside step() and inside its collective points; their
  // difference is the rank's own work, which a loaded machine does not inflate as it does wall time.
  double step_cpu_ = 0, comm_cpu_ = 0;
  double* cpu(double& seconds) { return setup_.rank_cpu ? &seconds : nullptr; }
  // summary.json's phase times, this rank's wall seconds: inside solver_.step(), re-balancing
  // (communication), writing outputs and checkpoints.
  double step_seconds_ = 0, rebalance_seconds_ = 0, output_seconds_ = 0;
  std::string effects_json() const;
  std::string phase_seconds_json();
  std::string rank_cpu_json();
};

double thread_cpu_seconds() {
  timespec t{};
  clock_gettime(CLOCK_THREAD_CPUTIME_ID, &t);
  return static_cast<double>(t.tv_sec) + 1e-9 * static_cast<double>(t.tv_nsec);
}

// Adds the wall time of its scope to `into` (and the thread's CPU time to `*cpu`), however the scope ends.
struct AddSeconds {
  double& into;
  double* cpu = nullptr;
  Clock::time_point t0 = Clock::now();
  double c0 = cpu ? thread_cpu_seconds() : 0.0;
  ~AddSeconds() {
    into += std::chrono::duration<double>(Clock::now() - t0).count();
    if (cpu) *cpu += thread_cpu_seconds() - c0;
  }
};

template <int D>
std::uint64_t Run<D>::total_points() const {
  std::uint64_t local = solver_.points().size(), total = 0;
  MPI_Allreduce(&local, &total, 1, MPI_UINT64_T, MPI_SUM, MPI_COMM_WORLD);
  return total;
}

template <int D>
void Run<D>::hook_up() {
  auto& grid = solver_.grid();
  // Time inside the hooks is communication plus waiting for the slowest rank.
  solver_.hooks.min_over_ranks = [this](double dt) {
    const AddSeconds timed{comm_seconds_, cpu(comm_cpu_)};
    return sync_.min(dt);
  };
  solver_.hooks.sum_over_ranks = [this](std::span<double> values) {
    const AddSeconds timed{comm_seconds_, cpu(comm_cpu_)};
    sync_.check();  // a collective point: stop here if another rank failed
    if (size_ > 1)
      MPI_Allreduce(MPI_IN_PLACE, values.data(), static_cast<int>(values.size()), MPI_DOUBLE, MPI_SUM, MPI_COMM_WORLD);
  };
  solver_.hooks.sum_grid = [this, &grid](std::span<double> values) {
    const AddSeconds timed{comm_seconds_, cpu(comm_cpu_)};
    sync_.check();  // a collective point: stop here if another rank failed
    const auto t1 = Clock::now();  // every rank is here: what follows is the allreduce alone
    const std::size_t first = static_cast<std::size_t>(values.data() - grid.transfer_block().data());
    reducer_.sum(values, first);
    const double took = std::chrono::duration<double>(Clock::now() - t1).count();
    grid_sum_seconds_ += took;
    grid_sum_fastest_ = std::min(grid_sum_fastest_, took);
    ++grid_sums_;
  };
  solver_.hooks.log = [this](const std::string& line) { say(line); };
}

template <int D>
void Run<D>::start() {
  auto& points = solver_.points();
  if (setup_.restart) {
    const auto& r = *setup_.restart;
    solver_.restore_clock(r.header.time, r.header.steps);
    points_pvd_.load_existing(r.header.time);
    grid_pvd_.load_existing(r.header.time);
    if (!r.same_ranks) {  // points arrive grouped by the writer's ranks: re-balance now
      migrated_ += distribution_.rebalance(points, solver_.materials());
      ++rebalances_;
    }
    std::ostringstream m;
    m << "restart: " << setup_.restart_file << " (t = " << r.header.time << " s, step " << r.header.steps << ", "
      << r.header.points << " points written by " << r.header.ranks << " rank(s)"
      << (r.same_ranks ? "" : "; re-partitioned for " + std::to_string(size_) + " ranks") << ")";
    say(m.str());
  } else {
    distribution_.keep_initial_share(points);
  }
  rve_output_.resolve(points, MPI_COMM_WORLD);
  start_steps_ = solver_.steps();
  start_time_ = solver_.time();
}

template <int D>
void Run<D>::write_output() {
  const AddSeconds timed{output_seconds_};
  const auto& pts = solver_.points();
  const std::size_t n = pts.size();
  std::vector<double> pos(3 * n, 0.0), vel(3 * n, 0.0), stress(9 * n), pressure(n), cost(n);
  std::vector<std::int32_t> rank(n, rank_), id(n), material(n);
  for (std::size_t p = 0; p < n; ++p) {
    for (int d = 0; d < D; ++d) {
      pos[3 * p + d] = pts.x(p)[d];
      vel[3 * p + d] = pts.v(p)[d];
    }
    const auto s = pts.sigma(p);
    for (int i = 0; i < 3; ++i)
      for (int j = 0; j < 3; ++j) stress[9 * p + 3 * i + j] = s(i, j);  // row-major, as VTK tensors
    pressure[p] = -s.trace() / 3;
    cost[p] = pts.cost[p];
    id[p] = static_cast<std::int32_t>(pts.id[p]);
    material[p] = pts.material[p];
  }
  std::vector<mpm::io::Field> fields = {{"stress", 9, stress},    {"velocity", 3, vel},
                                       {"mass", 1, pts.mass},     {"volume", 1, pts.volume},
                                       {"pressure", 1, pressure}, {"cost", 1, cost}};
  const std::vector<mpm::io::IntField> int_fields = {{"rank", rank}, {"id", id}, {"material", material}};
  // Then the fields the materials declare (the same list on every rank: the table is).
  const auto declared = mpm::output_fields(solver_.materials());
  const auto declared_values = mpm::output_field_values(pts, solver_.materials(), declared);
  for (std::size_t k = 0; k < declared.size(); ++k) {
    const auto clash = [&](const auto& f) { return f.name == declared[k].name; };
    if (std::any_of(fields.begin(), fields.end(), clash) || std::any_of(int_fields.begin(), int_fields.end(), clash))
      throw std::logic_error("material output field '" + declared[k].name + "' has the name of a fixed point field");
    fields.push_back({declared[k].name, declared[k].components, declared_values[k]});
  }
  std::ostringstream stem;
  stem << "points_" << std::setw(5) << std::setfill('0') << outputs_.number();
  mpm::io::write_points_pvtu(setup_.out / (stem.str() + ".pvtu"), pos, fields, int_fields);
  const double t = solver_.time();
  std::ostringstream gstem;
  gstem << "grid_" << std::setw(5) << std::setfill('0') << outputs_.number();
  if (rank_ == 0) {
    // The grid is replicated and already summed, so rank 0 holds all of it.
    const auto& grid = solver_.grid();
    const auto& npd = grid.nodes_per_dim();
    std::array<double, 3> origin{0, 0, 0}, spacing{1, 1, 1};
    std::array<int, 3> nodes{1, 1, 1};
    for (int d = 0; d < D; ++d) {
      origin[d] = grid.origin()[d] - mpm::Grid<D>::kGhost * grid.spacing()[d];
      spacing[d] = grid.spacing()[d];
      nodes[d] = npd[d];
    }
    const std::size_t nn = grid.num_nodes();
    std::vector<double> gmass(grid.mass().begin(), grid.mass().end()), gvel(3 * nn, 0.0);
    // Ghosts behind slip/fixed walls hold images of mass already folded into their mirrors.
    for (std::size_t k = 0; k < nn; ++k)
      if (mpm::image_node<D>(solver_.walls(), grid, k)) gmass[k] = 0;
    const auto vn = grid.velocity_new();
    for (std::size_t k = 0; k < nn; ++k)
      if (gmass[k] > 0)
        for (int d = 0; d < D; ++d) gvel[3 * k + d] = vn[D * k + d];
    mpm::io::write_grid_vtr(setup_.out / (gstem.str() + ".vtr"), origin, spacing, nodes,
                            {{"mass", 1, gmass}, {"velocity", 3, gvel}});
    points_pvd_.add(t, stem.str() + ".pvtu");
    grid_pvd_.add(t, gstem.str() + ".vtr");
  }
  rve_output_.write(pts, t, setup_.out);
  MPI_Barrier(MPI_COMM_WORLD);
  if (setup_.record_outputs) setup_.record_outputs();
  last_output_time_ = t;
  outputs_.written(t);
}

template <int D>
void Run<D>::write_checkpoint(const fs::path& file, const std::string& reason) {
  const AddSeconds timed{output_seconds_};
  const auto& pts = solver_.points();
  std::vector<std::size_t> slots(pts.size());
  std::iota(slots.begin(), slots.end(), std::size_t{0});
  std::vector<std::byte> packed;
  pts.pack(slots, packed);
  mpm::io::CheckpointHeader h;
  h.dimension = D;
  h.time = solver_.time();
  h.steps = solver_.steps();
  h.dt = solver_.dt();
  h.next_output = outputs_.number();
  h.next_checkpoint = checkpoints_.number();
  h.reason = reason;
  h.scene = setup_.scene_toml;
  mpm::io::CheckpointView view{pts.id, pts.mass, pts.volume, pts.position, pts.velocity, pts.stress};
  mpm::io::write_checkpoint(MPI_COMM_WORLD, file, h, packed, pts.size(), view);
  last_checkpoint_ = file.string();
  if (setup_.record_outputs) setup_.record_outputs();
}

template <int D>
void Run<D>::progress(bool force) {
  if (rank_ != 0) return;
  const auto now = Clock::now();
  if (!force && now - last_progress_ < std::chrono::seconds(2)) return;
  last_progress_ = now;
  const double wall = std::chrono::duration<double>(now - wall_start_).count();
  const double done = solver_.time() - start_time_;
  const double left = solver_.settings().duration - solver_.time();
  const double steps = static_cast<double>(solver_.steps() - start_steps_);
  const double pps = wall > 0 ? steps * static_cast<double>(points_total_) / wall : 0;
  std::ostringstream o;
  o << "step " << solver_.steps() << "  t = " << std::setprecision(4) << solver_.time() << " / "
    << solver_.settings().duration << " s  dt = " << std::setprecision(3) << solver_.dt() << " s  "
    << std::setprecision(3) << pps << " points/s  ETA " << duration_text(done > 0 ? std::max(left, 0.0) * wall / done : NAN);
  std::cout << o.str() << std::endl;
}

template <int D>
void Run<D>::write_summary(const std::string& status, const std::string& message) {
  const double wall = std::chrono::duration<double>(Clock::now() - wall_start_).count();
  double local_cost = std::accumulate(solver_.points().cost.begin(), solver_.points().cost.end(), 0.0);
  const double imbalance = mpm::parallel::imbalance(MPI_COMM_WORLD, local_cost);
  double ke_local = solver_.kinetic_energy(), ke = 0, comm_max = 0;
  MPI_Reduce(&ke_local, &ke, 1, MPI_DOUBLE, MPI_SUM, 0, MPI_COMM_WORLD);
  MPI_Reduce(&comm_seconds_, &comm_max, 1, MPI_DOUBLE, MPI_MAX, 0, MPI_COMM_WORLD);
  const std::string rve_json = rve_summary_json<D>(solver_.materials(), solver_.points(), wall, MPI_COMM_WORLD);
  const std::string phases = phase_seconds_json();  // collective
  if (rank_ != 0) return;
  const std::uint64_t steps = solver_.steps() - start_steps_;
  std::ofstream f(setup_.out / "summary.json");
  f << std::setprecision(10);
  f << "{\n"
    << "  \"scene\": " << json_string(setup_.scene_name) << ",\n"
    << "  \"status\": " << json_string(status) << ",\n"
    << "  \"message\": " << json_string(message) << ",\n"
    << "  \"dimension\": " << D << ",\n"
    << "  \"material_points\": " << points_total_ << ",\n"
    << "  \"ranks\": " << size_ << ",\n"
    << "  \"steps\": " << steps << ",\n"
    << "  \"total_steps\": " << solver_.steps() << ",\n"
    << "  \"simulated_time\": " << solver_.time() << ",\n"
    << "  \"start_time\": " << start_time_ << ",\n"
    << "  \"wall_seconds\": " << wall << ",\n"
    << "  \"points_per_second\": " << (wall > 0 ? static_cast<double>(steps * points_total_) / wall : 0) << ",\n"
    << "  \"communication_seconds\": " << comm_max << ",\n"
    << effects_json() << phases
    << "  \"dt\": " << solver_.dt() << ",\n"
    << "  \"first_dt\": " << first_dt_ << ",\n"
    << "  \"kinetic_energy\": " << ke << ",\n"
    << rve_json
    << "  \"rebalances\": " << rebalances_ << ",\n"
    << "  \"migrated_points\": " << migrated_ << ",\n"
    << "  \"cost_imbalance\": " << imbalance << ",\n"
    << "  \"restart_from\": " << json_string(setup_.restart_file) << ",\n"
    << "  \"last_checkpoint\": " << json_string(last_checkpoint_) << "\n"
    << "}\n";
  f.close();
  if (setup_.record_outputs) setup_.record_outputs();
}

// "effects": the MPM effects of the run and the RVE effects of each dem_rve material.
template <int D>
std::string Run<D>::effects_json() const {
  std::string rve;
  const auto& materials = solver_.materials();
  for (std::size_t m = 0; m < materials.size(); ++m)
    if (const auto* r = dynamic_cast<const coupling::DemRve*>(materials[m].get()))
      rve += (rve.empty() ? "" : ", ") + std::string("\"materials.") + std::to_string(m) +
             "\": " + coupling::json_name_list(coupling::rve_effects_in_force(r->packing().params));
  return "  \"effects\": {\"mpm\": " +
         coupling::json_name_list(mpm::effects_in_force<D>(solver_.settings(), solver_.walls())) + ", \"rve\": {" +
         rve + "}},\n";
}

// "phase_seconds": the mean over ranks of each rank's wall seconds per phase (collective).
// rve_stepping is the time inside Rve::advance (neighbour_search is part of it, and so is the
// RVE's rollback copy since the mark became lazy: docs/benchmarks.md `markfree`); grid is
// the rest of the MPM step outside its communication; communication adds re-balancing and
// splits into grid_allreduce (the grid sums themselves) and waiting (at the collective
// points, mostly for the rank with the dearest RVEs, plus re-balancing); rve_stepping_max is the
// slowest rank's.
template <int D>
std::string Run<D>::phase_seconds_json() {
  double rve = 0, search = 0;
  for (const auto& m : solver_.materials())
    if (const auto* r = dynamic_cast<const coupling::DemRve*>(m.get()))
      rve += r->statistics().seconds, search += r->statistics().search_seconds;
  const double comm = comm_seconds_ + rebalance_seconds_;
  double local[7] = {rve, search, step_seconds_ - rve - comm_seconds_, comm, output_seconds_, grid_sum_seconds_,
                     comm - grid_sum_seconds_};
  double sum[7], rve_max = 0;
  MPI_Reduce(local, sum, 7, MPI_DOUBLE, MPI_SUM, 0, MPI_COMM_WORLD);
  MPI_Reduce(&rve, &rve_max, 1, MPI_DOUBLE, MPI_MAX, 0, MPI_COMM_WORLD);
  double fastest = grid_sums_ > 0 ? grid_sum_fastest_ : 0.0, fastest_max = 0;
  MPI_Reduce(&fastest, &fastest_max, 1, MPI_DOUBLE, MPI_MAX, 0, MPI_COMM_WORLD);
  const std::string cpu_json = rank_cpu_json();  // collective
  if (rank_ != 0) return "";
  std::ostringstream o;
  o << std::setprecision(6) << "  \"phase_seconds\": {\"rve_stepping\": " << sum[0] / size_
    << ", \"neighbour_search\": " << sum[1] / size_ << ", \"grid\": " << sum[2] / size_
    << ", \"communication\": " << sum[3] / size_ << ", \"output\": " << sum[4] / size_
    << ", \"grid_allreduce\": " << sum[5] / size_ << ", \"waiting\": " << sum[6] / size_
    << ", \"rve_stepping_max\": " << rve_max << "},\n"
    << "  \"phase_note\": \"mean over ranks of wall seconds; rve_stepping includes neighbour_search and each RVE's "
       "rollback copy, which its first Rve::advance of an MPM step takes (the step's mark is lazy); grid is the "
       "MPM step outside the RVEs and communication; communication includes re-balancing and is grid_allreduce (the "
       "grid sums) plus waiting (for the slowest rank, at the collective points, and re-balancing); output includes "
       "checkpoints; "
       "rve_stepping_max is the slowest rank's rve_stepping\",\n"
    << "  \"grid_allreduce_calls\": " << grid_sums_ << ",\n"
    << "  \"grid_allreduce_fastest_seconds\": " << fastest_max << ",\n"
    << "  \"grid_allreduce_note\": \"the fastest grid sum of a run (the slowest rank's): calls x fastest is what "
       "the allreduce costs on a quiet machine\",\n"
    << cpu_json;
  return o.str();
}

// parallel.rank_cpu: each rank's CPU seconds of work and their max / mean (collective; "" without it).
template <int D>
std::string Run<D>::rank_cpu_json() {
  if (!setup_.rank_cpu) return "";
  const double compute = step_cpu_ - comm_cpu_;
  std::vector<double> computes(static_cast<std::size_t>(size_));
  MPI_Gather(&compute, 1, MPI_DOUBLE, computes.data(), 1, MPI_DOUBLE, 0, MPI_COMM_WORLD);
  if (rank_ != 0) return "";
  const double mean = std::accumulate(computes.begin(), computes.end(), 0.0) / size_;
  std::ostringstream o;
  o << std::setprecision(6) << "  \"rank_compute_cpu_seconds\": [";
  for (std::size_t r = 0; r < computes.size(); ++r) o << (r ? ", " : "") << computes[r];
  o << "],\n  \"compute_imbalance\": " << (mean > 0 ? *std::max_element(computes.begin(), computes.end()) / mean : 1.0)
    << ",\n  \"compute_note\": \"parallel.rank_cpu: each rank's CPU seconds in its MPM steps outside the collective "
       "points (its own work, not inflated by other processes as wall time is); compute_imbalance = max / mean\",\n";
  return o.str();
}

// After SIGINT/SIGTERM on any rank, at the end of a completed step on all of them: the
// state into checkpoint_interrupted.h5, summary.json "interrupted", the restart command.
template <int D>
int Run<D>::interrupted(int signal) {
  const fs::path file = setup_.out / "checkpoint_interrupted.h5";
  write_checkpoint(file, "interrupted");
  std::ostringstream m;
  m << "interrupted by " << InterruptGuard::name(signal) << " at t = " << solver_.time() << " s (step "
    << solver_.steps() << ")";
  write_summary("interrupted", m.str());
  say("talus run: " + m.str() + "; state written to " + file.string() + "\ntalus run: continue with " +
      setup_.restart_command);
  return InterruptGuard::exit_code(signal);
}

template <int D>
void Run<D>::announce() {
  std::ostringstream m;
  m << "talus run: " << setup_.scene_name << ": " << points_total_ << " material points on " << size_
    << " rank(s), " << D << "D, t = " << solver_.time() << " .. " << solver_.settings().duration << " s";
  say(m.str());
  if (!setup_.projection.empty()) say("talus run: projected " + setup_.projection);
}

template <int D>
void Run<D>::schedule_from_start() {
  const auto& settings = solver_.settings();
  // A restart numbers its files on from the checkpoint's and writes them at its own (maybe
  // changed) intervals after the checkpoint time, as a fresh run at those intervals would.
  const mpm::io::CheckpointHeader* h = setup_.restart ? &setup_.restart->header : nullptr;
  outputs_ = OutputSeries(h ? h->next_output : 0, solver_.time(), settings.output_every);
  checkpoints_ = OutputSeries(h ? h->next_checkpoint : 1, solver_.time(), settings.checkpoint_every);
  // output.every = 0 still writes the first and the last state.
  if (!h) write_output();
}

template <int D>
bool Run<D>::step_everywhere(std::string& trouble) {
  // Re-balance on a fixed step schedule, so a restarted run re-balances where the original did.
  const long every_steps = setup_.rebalance_every;
  if (every_steps > 0 && solver_.steps() > 0 && solver_.steps() % static_cast<std::uint64_t>(every_steps) == 0) {
    const AddSeconds timed{rebalance_seconds_};
    migrated_ += distribution_.rebalance(solver_.points(), solver_.materials());
    ++rebalances_;
  }
  bool failed = false, stepped = false;
  try {
    const AddSeconds timed{step_seconds_, cpu(step_cpu_)};
    solver_.step();
    stepped = true;
    const AddSeconds waited{comm_seconds_, cpu(comm_cpu_)};  // where the ranks wait for the slowest one's RVEs
    sync_.check();  // end of step: the collective point that meets a failure after the last hook
  } catch (const mpm::parallel::RemoteTrouble&) {
    failed = true;
  } catch (const dem::RveCancelled&) {  // SIGINT/SIGTERM inside an RVE: the step is undone, not trouble
    sync_.report_trouble();
    failed = true;
  } catch (const std::exception& e) {
    sync_.report_trouble();
    failed = true;
    trouble = e.what();
  }
  // A step() that threw has restored its start itself; a rank whose step completed
  // before it learnt of the failure elsewhere undoes it, so that every rank holds the
  // state at the start of the failing step (the trouble checkpoint restarts into it).
  if (failed && stepped) solver_.undo_step();
  return !failed;
}

template <int D>
void Run<D>::outputs_due() {
  const double t = solver_.time();
  if (outputs_.due(t)) write_output();
  if (checkpoints_.due(t) && !mpm::time_reached(t, solver_.settings().duration)) {
    std::ostringstream name;
    name << "checkpoint_" << std::setw(5) << std::setfill('0') << checkpoints_.number() << ".h5";
    checkpoints_.written(t);  // before writing: the checkpoint stores the next number
    write_checkpoint(setup_.out / name.str(), "interval");
  }
}

template <int D>
int Run<D>::stopped_by_trouble(const std::string& trouble) {
  const std::string message = first_error(MPI_COMM_WORLD, trouble);
  const fs::path file = setup_.out / "checkpoint_trouble.h5";
  std::string written = file.string();
  try {
    write_checkpoint(file, "trouble: " + message);
  } catch (const std::exception& e) {
    written = std::string("(could not be written: ") + e.what() + ")";
  }
  write_summary("numerical trouble", message);
  if (rank_ == 0)
    std::cerr << "talus run: stopped in step " << solver_.steps() + 1 << " (from t = " << solver_.time()
              << " s): " << message << "\n  state at the start of that step: " << written
              << "\n  (a change of time.*, output.* or parallel.* keys continues it: --restart it with --set; any other key, "
                 "such as materials.N.rve.dt, is part of the stored physics: change it in the scene and run afresh)"
              << (last_checkpoint_.empty() || last_checkpoint_ == written ? "" : "\n  last good checkpoint: ")
              << (last_checkpoint_ == written ? "" : last_checkpoint_) << "\n";
  return kExitTrouble;
}

template <int D>
int Run<D>::finish() {
  progress(true);
  if (last_output_time_ != solver_.time()) write_output();  // the final state, once
  write_checkpoint(setup_.out / "checkpoint_final.h5", "final");
  write_summary("finished", "");
  std::ostringstream m;
  m << "talus run: " << solver_.steps() - start_steps_ << " steps, dt = " << first_dt_ << " s (first), t = "
    << solver_.time() << " s; results in "
    << setup_.out.string() << "/ (scene.pvd, grid.pvd, summary.json, checkpoint_final.h5)";
  say(m.str());
  return kExitOk;
}

template <int D>
int Run<D>::run() {
  hook_up();
  start();
  points_total_ = total_points();
  wall_start_ = last_progress_ = Clock::now();
  const double duration = solver_.settings().duration;
  solver_.settings().land_on_schedule = true;  // the last step ends at time.duration (mpm/landing_step.hpp)
  announce();
  schedule_from_start();
  const InterruptGuard interrupts;  // SIGINT/SIGTERM: every rank stops after the same step
  std::string trouble;
  auto signal_anywhere = [this] {
    int signal = InterruptGuard::signal_received();
    if (size_ > 1) MPI_Allreduce(MPI_IN_PLACE, &signal, 1, MPI_INT, MPI_MAX, MPI_COMM_WORLD);
    return signal;
  };
  while (!mpm::time_reached(solver_.time(), duration)) {
    if (!step_everywhere(trouble)) {
      // A signal that cancelled the step on some rank: every rank holds its start.
      if (const int signal = signal_anywhere(); signal != 0) return interrupted(signal);
      break;
    }
    if (first_dt_ == 0) first_dt_ = solver_.dt();
    outputs_due();
    progress(false);
    if (const int signal = signal_anywhere(); signal != 0) return interrupted(signal);
  }
  // Did any rank fail? (A RemoteTrouble rank has an empty message; the failing rank's wins.)
  int failed_local = !trouble.empty() || !mpm::time_reached(solver_.time(), duration), failed_any = 0;
  MPI_Allreduce(&failed_local, &failed_any, 1, MPI_INT, MPI_MAX, MPI_COMM_WORLD);
  return failed_any ? stopped_by_trouble(trouble) : finish();
}

}  // namespace

template <int D>
int run_distributed(mpm::Solver<D>& solver, const RunSetup& setup) {
  Run<D> run(solver, setup);
  return run.run();
}

template int run_distributed<2>(mpm::Solver<2>&, const RunSetup&);
template int run_distributed<3>(mpm::Solver<3>&, const RunSetup&);

}  // namespace talus::app
