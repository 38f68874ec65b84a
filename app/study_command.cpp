// `talus study STUDY.toml [--out DIR] [--resume]`: runs every configuration of a study
// as its own talus process (rve: `ranks` at a time; run: one at a time under
// `mpirun -np ranks`), resumable, with progress and an ETA over the sweep; then
// scripts/study_report.py extracts the quantities and writes study.csv, study.json
// and the plots. `talus study --extract RUN_DIR`: the quantities of one finished run.
#include <fcntl.h>
#include <sys/prctl.h>
#include <sys/resource.h>
#include <sys/wait.h>
#include <unistd.h>

#include <algorithm>
#include <cerrno>
#include <cmath>
#include <chrono>
#include <csignal>
#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <iostream>
#include <map>
#include <sstream>

#include "app/commands.hpp"
#include "app/duration_text.hpp"
#include "app/study_plan.hpp"

namespace fs = std::filesystem;

namespace talus::app {
namespace {

volatile std::sig_atomic_t g_signal = 0, g_signals = 0;  // the last signal, how many arrived
void on_signal(int sig) {
  g_signal = sig;
  g_signals = g_signals + 1;
}

std::string text_of(const fs::path& f) {
  std::ifstream in(f);
  std::stringstream s;
  s << in.rdbuf();
  return s.str();
}

void write_atomically(const fs::path& f, const std::string& text) {
  const fs::path tmp = f.string() + ".tmp";
  {
    std::ofstream o(tmp);
    o << text;
    if (!o) throw std::runtime_error("cannot write " + tmp.string());
  }
  fs::rename(tmp, f);
}

// The executable of this process (talus itself is run for every configuration).
fs::path self_executable() { return fs::read_symlink("/proc/self/exe"); }

// scripts/NAME beside the source tree: found from the executable (build/talus ->
// ../scripts) or the source directory compiled in.
fs::path find_script(const std::string& name) {
  const fs::path candidates[] = {self_executable().parent_path().parent_path() / "scripts" / name,
                                 fs::path(TALUS_SOURCE_DIR) / "scripts" / name};
  for (const auto& c : candidates)
    if (fs::is_regular_file(c)) return c;
  throw std::runtime_error("cannot find scripts/" + name + " (looked in " + candidates[0].string() + " and " +
                           candidates[1].string() + ")");
}

fs::path find_on_path(const std::string& program) {
  const char* path = std::getenv("PATH");
  std::stringstream dirs(path ? path : "/usr/bin:/bin");
  for (std::string d; std::getline(dirs, d, ':');)
    if (!d.empty() && access((fs::path(d) / program).c_str(), X_OK) == 0) return fs::path(d) / program;
  return {};
}

struct Outcome {
  int exit_code = -1;  // 128 + signal when a signal ended it
  double wall = 0, cpu = 0, peak_rss_bytes = 0;
  int adopted = 0;         // orphaned descendants reaped for it (mpirun's ranks after an interruption)
  double adopted_cpu = 0;  // their CPU seconds (part of cpu)
};

double cpu_seconds(const rusage& ru) {
  return double(ru.ru_utime.tv_sec + ru.ru_stime.tv_sec) + 1e-6 * double(ru.ru_utime.tv_usec + ru.ru_stime.tv_usec);
}

// The exit status, CPU and peak memory of a reaped child (its reaped descendants' CPU included).
Outcome outcome_of(int status, const rusage& ru) {
  Outcome o;
  o.exit_code = WIFEXITED(status) ? WEXITSTATUS(status) : 128 + WTERMSIG(status);
  o.cpu = cpu_seconds(ru);
  o.peak_rss_bytes = 1024.0 * double(ru.ru_maxrss);
  return o;
}

// A descendant reparented to the study (a subreaper, below) counts towards the run it came from.
void adopt(Outcome& o, const rusage& ru) {
  o.cpu += cpu_seconds(ru);
  o.adopted_cpu += cpu_seconds(ru);
  o.peak_rss_bytes = std::max(o.peak_rss_bytes, 1024.0 * double(ru.ru_maxrss));
  ++o.adopted;
}

// One child process: argv, stdout and stderr to `log`, in its own process group (the
// study forwards a signal once; a Ctrl-C to the terminal reaches only the study).
pid_t spawn(const std::vector<std::string>& argv, const fs::path& log) {
  const pid_t pid = fork();
  if (pid < 0) throw std::runtime_error("fork failed");
  if (pid == 0) {
    setpgid(0, 0);
    const int fd = open(log.c_str(), O_WRONLY | O_CREAT | O_APPEND, 0644);
    if (fd >= 0) dup2(fd, 1), dup2(fd, 2), close(fd);
    std::vector<char*> a;
    for (const auto& s : argv) a.push_back(const_cast<char*>(s.c_str()));
    a.push_back(nullptr);
    execvp(a[0], a.data());
    _exit(127);
  }
  setpgid(pid, pid);
  return pid;
}

Outcome run_to_end(const std::vector<std::string>& argv, const fs::path& log) {
  const auto t0 = std::chrono::steady_clock::now();
  const pid_t pid = spawn(argv, log);
  int status = 0;
  rusage ru{};
  bool forwarded = false;
  while (wait4(pid, &status, 0, &ru) < 0)
    if (errno == EINTR && g_signal && !forwarded) kill(pid, g_signal), forwarded = true;
  Outcome o = outcome_of(status, ru);
  o.wall = std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
  return o;
}

// A run's summary.json says it finished ("completed" for talus rve, "finished" for talus run).
bool finished(const fs::path& dir) {
  const std::string s = text_of(dir / "summary.json");
  return s.find("\"status\": \"completed\"") != std::string::npos || s.find("\"status\": \"finished\"") != std::string::npos;
}

// The checkpoint an interrupted run continues from ("" = start afresh).
fs::path resume_checkpoint(const fs::path& dir, const std::string& command) {
  if (command == "rve") return fs::is_regular_file(dir / "checkpoint.h5") ? dir / "checkpoint.h5" : fs::path();
  fs::path best;
  fs::file_time_type newest{};
  if (fs::is_directory(dir))
    for (const auto& e : fs::directory_iterator(dir)) {
      const std::string n = e.path().filename().string();
      if (n.rfind("checkpoint_", 0) == 0 && e.path().extension() == ".h5" && n != "checkpoint_trouble.h5" &&
          (best.empty() || e.last_write_time() > newest))
        best = e.path(), newest = e.last_write_time();
    }
  return best;
}

// A run that stopped on numerical trouble (exit 3) is a result too: never rerun.
bool failed_for_good(const fs::path& dir) {
  const std::string s = text_of(dir / "study_cost.csv");
  return s.find(",3,") != std::string::npos;
}

std::vector<std::string> run_argv(const StudyPlan& plan, const StudyRun& run, const fs::path& out,
                                  const fs::path& exe) {
  const fs::path dir = out / study_run_dir(run);
  std::vector<std::string> a;
  if (plan.command == "run" && plan.ranks > 1) {
    a = {"mpirun", "-np", std::to_string(plan.ranks)};
    if (geteuid() == 0) a.push_back("--allow-run-as-root");  // containers run as root; Open MPI refuses it otherwise
    // On SIGINT Open MPI's mpirun waits odls_base_sigkill_timeout (1 s), sends SIGTERM, and
    // SIGKILLs after as long again: too short for a loaded machine to finish the step and write
    // checkpoint_interrupted.h5 (seen: only its .tmp left). The user's own setting wins.
    if (!std::getenv("OMPI_MCA_odls_base_sigkill_timeout")) a.insert(a.end(), {"--mca", "odls_base_sigkill_timeout", "10"});
  }
  a.insert(a.end(), {exe.string(), plan.command, plan.base, "--out", dir.string()});
  for (const auto& s : run.sets) a.insert(a.end(), {"--set", s});
  if (run.packing >= 0) a.insert(a.end(), {"--set", study_packing_set(plan, (out / study_packing_file(run.packing)).string())});
  const fs::path checkpoint = resume_checkpoint(dir, plan.command);
  if (!checkpoint.empty()) a.insert(a.end(), {"--restart", checkpoint.string()});
  else if (fs::exists(dir)) a.push_back("--overwrite");
  return a;
}

void append_cost(const fs::path& dir, const Outcome& o) {
  const fs::path f = dir / "study_cost.csv";
  const bool fresh = !fs::exists(f);
  const bool adopted_columns = fresh || text_of(f).find("adopted_processes") != std::string::npos;  // not an older talus's
  std::ofstream out(f, std::ios::app);
  if (fresh) out << "attempt_end,exit,wall_seconds,cpu_seconds,peak_rss_bytes,adopted_processes,adopted_cpu_seconds\n";
  out << std::time(nullptr) << "," << o.exit_code << "," << o.wall << "," << o.cpu << "," << o.peak_rss_bytes;
  if (adopted_columns) out << "," << o.adopted << "," << o.adopted_cpu;
  out << "\n";
}

std::string command_line(const std::vector<std::string>& argv) {
  std::string s;
  for (const auto& a : argv) s += (s.empty() ? "" : " ") + (a.find_first_of(" \"'[") == std::string::npos ? a : "'" + a + "'");
  return s;
}

// Whether this lane runs `name`: every run without --only, else the runs it names.
bool in_lane(const std::vector<std::string>& only, const std::string& name) {
  return only.empty() || std::find(only.begin(), only.end(), name) != only.end();
}

// The talus prepare of each distinct packing (skipped when its file exists).
// --only: the packings of the named runs alone (a lane prepares what it runs).
void prepare_packings(const StudyPlan& plan, const fs::path& out, const fs::path& exe,
                      const std::vector<std::string>& only) {
  for (std::size_t i = 0; i < plan.packing_sets.size(); ++i) {
    const fs::path file = out / study_packing_file(int(i));
    const fs::path log = fs::path(file).replace_extension(".log");
    const bool needed = std::any_of(plan.runs.begin(), plan.runs.end(),
                                    [&](const StudyRun& r) { return r.packing == int(i) && in_lane(only, r.name); });
    if (fs::is_regular_file(file) || !needed) continue;
    std::vector<std::string> a{exe.string(), "prepare", plan.prepare, "--out", file.string()};  // run studies: prepare = base
    for (const auto& s : plan.packing_sets[i]) a.insert(a.end(), {"--set", s});
    std::cerr << "talus study: preparing packing " << i + 1 << "/" << plan.packing_sets.size() << ": "
              << command_line(a) << "\n";
    const Outcome o = run_to_end(a, log);
    if (o.exit_code != 0) {
      if (g_signal) throw std::runtime_error("interrupted while preparing " + file.string());
      throw std::runtime_error("talus prepare of " + file.string() + " ended with exit " +
                               std::to_string(o.exit_code) + ": see " + log.string());
    }
  }
}

struct Running {
  std::size_t run;
  std::chrono::steady_clock::time_point start;
  fs::file_time_type started;  // on the file clock: a summary.json written since is this attempt's
};

// Passes the study's signal to each running configuration, once, but not to a run that has
// already left its time loop (its summary.json written by this attempt: finished, or stopped on
// numerical trouble) and is only exiting: mpirun aborts a job when one rank exits non-zero (exit 3)
// and is then still waiting for the other ranks, and a SIGINT in that state crashed mpirun itself
// (exit 139 with a backtrace, study 2's c009) although the run had written its result.
void forward_signal(const StudyPlan& plan, const std::map<pid_t, Running>& running, const fs::path& out, int sig) {
  for (const auto& [pid, r] : running) {
    const fs::path summary = out / study_run_dir(plan.runs[r.run]) / "summary.json";
    std::error_code ec;
    if (fs::exists(summary) && fs::last_write_time(summary, ec) >= r.started && !ec) {
      std::cerr << "talus study: " << plan.runs[r.run].name << " has written its summary.json: not signalled, it is "
                << "exiting by itself\n";
      continue;
    }
    kill(pid, sig);
  }
}

// Runs the plan's configurations that have not finished, `slots` at a time.
// Returns 0, or the exit status that stopped the study (2: a run refused its input,
// 130/143: interrupted).
// The pid of the talus study running `dir`'s run now (its study_running file), 0 for none.
pid_t running_elsewhere(const fs::path& dir) {
  std::ifstream in(dir / "study_running");
  long pid = 0;
  if (!(in >> pid) || pid <= 0 || pid == long(getpid())) return 0;
  return kill(pid_t(pid), 0) == 0 || errno == EPERM ? pid_t(pid) : 0;
}

// What a plan's weights count (the ETA's unit).
std::string work_unit(const StudyPlan& plan) {
  if (plan.command == "rve") return "RVE particle-steps";
  return "(relative work for the ETA: simulated s x RVE-backed points x spheres per RVE / (time_scale x DEM step "
         "estimate); without RVEs, points / grid spacing)";
}

// --plan: every run's settings and projected work, its share of the study; nothing runs or is written.
void print_plan(const StudyPlan& plan) {
  double total = 0;
  for (const auto& r : plan.runs) total += r.weight;
  std::cout << "talus study: " << plan.file << ": " << plan.runs.size() << " runs, projected " << total << " "
            << work_unit(plan) << "\n";
  for (const auto& r : plan.runs) {
    std::cout << "  " << r.name << (r.reference ? " (reference)" : "") << "  " << r.weight << "  "
              << std::llround(100.0 * r.weight / total) << " %  ";
    for (std::size_t k = 0; k < plan.keys.size(); ++k) std::cout << (k ? ", " : "") << plan.keys[k] << "=" << r.values[k].toml;
    std::cout << "\n";
  }
}

// Reaps every remaining child (the study runs none other now): descendants of the run that
// just ended, reparented to the study. mpirun interrupted exits without reaping its ranks, which
// then finish their checkpoints as orphans; their CPU is the attempt's. A second signal stops
// the wait (they are left to finish alone).
void collect_orphans(Outcome& orphans) {
  const int signals_at_start = g_signals;
  for (;;) {
    int status = 0;
    rusage ru{};
    if (wait4(-1, &status, 0, &ru) > 0) adopt(orphans, ru);
    else if (errno != EINTR || g_signals != signals_at_start) return;
  }
}

int run_all(const StudyPlan& plan, const fs::path& out, const fs::path& exe, const std::vector<std::string>& only) {
  std::vector<std::size_t> todo;
  double total = 0, done_weight = 0;
  std::size_t already = 0;
  for (std::size_t i = 0; i < plan.runs.size(); ++i) {
    total += plan.runs[i].weight;
    const fs::path dir = out / study_run_dir(plan.runs[i]);
    const bool mine = in_lane(only, plan.runs[i].name);
    if (finished(dir) || failed_for_good(dir)) done_weight += plan.runs[i].weight, ++already;
    else if (const pid_t other = running_elsewhere(dir))
      std::cerr << "talus study: " << plan.runs[i].name << " is being run by another talus study (pid " << other
                << "): skipped\n";
    else if (mine) todo.push_back(i);
  }
  std::cerr << "talus study: " << plan.runs.size() << " runs (" << already << " already done, never rerun"
            << (todo.size() + already < plan.runs.size() ? "; " + std::to_string(todo.size()) + " to run here" : "") << "), "
            << "projected " << total
            << " " << work_unit(plan) << "\n";
  const std::size_t slots = plan.command == "rve" ? std::size_t(plan.ranks) : 1;
  const auto t0 = std::chrono::steady_clock::now();
  const double weight_at_start = done_weight;
  std::map<pid_t, Running> running;
  Outcome orphans;  // reaped descendants of the running configuration, not yet booked
  std::size_t next = 0, finished_count = already;
  int stop = 0;
  while (next < todo.size() || !running.empty()) {
    while (!stop && !g_signal && next < todo.size() && running.size() < slots) {
      const StudyRun& r = plan.runs[todo[next]];
      const fs::path dir = out / study_run_dir(r);
      const auto argv = run_argv(plan, r, out, exe);
      fs::create_directories(dir);
      std::ofstream(dir / "study_command.txt") << command_line(argv) << "\n";
      std::ofstream(dir / "study_running") << getpid() << "\n";  // another lane leaves this run alone
      std::cerr << "talus study: start " << r.name << (r.reference ? " (reference)" : "") << ": "
                << command_line(argv) << "\n";
      running[spawn(argv, dir / "log.txt")] = {todo[next], std::chrono::steady_clock::now(),
                                               fs::file_time_type::clock::now()};
      ++next;
    }
    int status = 0;
    rusage ru{};
    const pid_t pid = wait4(-1, &status, 0, &ru);
    if (pid < 0) {
      if (errno == EINTR && g_signal && !stop) {
        stop = g_signal == SIGINT ? 130 : 143;
        forward_signal(plan, running, out, g_signal);
        std::cerr << "talus study: interrupted: the running configurations write their checkpoints; "
                     "talus study --resume continues\n";
      }
      if (errno == ECHILD) break;
      continue;
    }
    const auto it = running.find(pid);
    if (it == running.end()) {  // an orphaned descendant: one run at a time under mpirun, so it is that run's
      adopt(orphans, ru);
      continue;
    }
    const StudyRun& r = plan.runs[it->second.run];
    const fs::path dir = out / study_run_dir(r);
    Outcome o = outcome_of(status, ru);
    const auto started = it->second.start;
    running.erase(it);
    if (running.empty()) collect_orphans(orphans);  // its ranks may outlive an interrupted mpirun
    o.wall = std::chrono::duration<double>(std::chrono::steady_clock::now() - started).count();
    o.cpu += orphans.cpu, o.adopted = orphans.adopted, o.adopted_cpu = orphans.adopted_cpu;
    o.peak_rss_bytes = std::max(o.peak_rss_bytes, orphans.peak_rss_bytes);
    orphans = {};
    append_cost(dir, o);
    fs::remove(dir / "study_running");
    if (o.exit_code == 0 || o.exit_code == 3) {
      ++finished_count;
      done_weight += r.weight;
      const double elapsed = std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
      const double rate = (done_weight - weight_at_start) / elapsed;
      std::cerr << "talus study: done " << finished_count << "/" << plan.runs.size() << ": " << r.name << " in "
                << duration_text(o.wall) << (o.exit_code == 3 ? " (stopped on numerical trouble: kept as a result)" : "")
                << "; elapsed " << duration_text(elapsed) << ", ETA "
                << duration_text(rate > 0 ? (total - done_weight) / rate : -1) << "\n";
    } else if (!stop) {
      stop = o.exit_code == 2 ? 2 : (o.exit_code == 130 || o.exit_code == 143) ? o.exit_code : 1;
      std::cerr << "talus study: " << r.name << " ended with exit " << o.exit_code << ": see " << (dir / "log.txt").string()
                << "\n";
      forward_signal(plan, running, out, SIGINT);
    }
  }
  return stop;
}

int run_script(const std::string& script, const std::vector<std::string>& args, const std::string& what) {
  // Debian's python3 carries the plotting stack (python3-matplotlib, python3-h5py); another on PATH may not.
  const fs::path python = fs::exists("/usr/bin/python3") ? fs::path("/usr/bin/python3") : find_on_path("python3");
  if (python.empty())
    throw std::runtime_error("python3 is not on PATH: it writes " + what +
                             " (Debian: apt-get install python3-matplotlib python3-h5py)");
  std::vector<std::string> a{python.string(), find_script(script).string()};
  a.insert(a.end(), args.begin(), args.end());
  const pid_t pid = fork();
  if (pid == 0) {
    std::vector<char*> v;
    for (const auto& s : a) v.push_back(const_cast<char*>(s.c_str()));
    v.push_back(nullptr);
    execv(v[0], v.data());
    _exit(127);
  }
  int status = 0;
  while (waitpid(pid, &status, 0) < 0 && errno == EINTR) {
  }
  return WIFEXITED(status) ? WEXITSTATUS(status) : 1;
}

}  // namespace

int study_command(const StudyArgs& args) {
  if (const char* size = std::getenv("OMPI_COMM_WORLD_SIZE"); size && std::string(size) != "1")
    throw InputError("talus study runs without mpirun: it starts each configuration itself (ranks = N in the "
                     "study file: talus rve configurations N at a time, talus run ones under mpirun -np N)");
  if (!args.extract.empty()) {
    if (!fs::is_directory(args.extract)) throw InputError("--extract: no such run directory " + args.extract);
    const std::string out = args.out.empty() ? args.extract : args.out;
    return run_script("study_extract.py", {args.extract, out}, "the extracted profile and plot") == 0 ? 0 : 1;
  }
  if (args.study.empty()) throw InputError("talus study needs a study file (or --extract RUN_DIR)");
  const fs::path out = args.out.empty() ? fs::path("out") / fs::path(args.study).stem() : fs::path(args.out);
  const fs::path abs_out = fs::absolute(out).lexically_normal();
  const StudyPlan plan = read_study_plan(args.study);
  for (const auto& name : args.only)
    if (std::none_of(plan.runs.begin(), plan.runs.end(), [&](const StudyRun& r) { return r.name == name; }))
      throw InputError("--only " + name + ": no such run in " + args.study + " (runs are c000, c001, ...; c003_r1 for a repeat)");
  if (args.plan) {
    print_plan(plan);
    return 0;
  }
  const std::string plan_json = study_plan_json(plan);
  const fs::path plan_file = abs_out / "study_plan.json";
  if (fs::exists(plan_file)) {
    if (!args.resume)
      throw InputError(out.string() + " holds a study already: pass --resume to continue it (finished runs are "
                                      "kept), or choose another --out");
    const StoredPlan stored = compare_stored_plan(text_of(plan_file), plan);
    if (stored.kind == StoredPlan::changed)
      throw InputError(stored.key + out.string() + "/study_plan.json: the study file " + args.study +
                       " has changed since this study started (its configurations differ; appending zipped rows is "
                       "the one change --resume takes):\n  " + stored.difference + "\nchoose another --out");
    if (!stored.legacy_root.empty())
      std::cerr << "talus study: " << plan_file.string() << " was written by an older talus in " << stored.legacy_root
                << " (absolute paths): rewritten with paths relative to the study directory\n";
    if (stored.kind == StoredPlan::appended)
      std::cerr << "talus study: the study file appends " << stored.appended_runs
                << " run(s) to the study: they run, the others keep their results\n";
  } else if (fs::exists(abs_out) && !fs::is_empty(abs_out)) {
    throw InputError(out.string() + " exists and is not a study's directory: choose another --out");
  }
  fs::create_directories(abs_out / "runs");
  write_atomically(plan_file, plan_json);

  struct sigaction sa {};
  sa.sa_handler = on_signal;  // no SA_RESTART: the wait returns EINTR, so the study can forward the signal
  sigemptyset(&sa.sa_mask);
  sigaction(SIGINT, &sa, nullptr);
  sigaction(SIGTERM, &sa, nullptr);
  // Descendants orphaned by their parent (mpirun interrupted leaves its ranks) are reparented to the
  // study, which reaps them and books their CPU to the run (study_cost.csv adopted_processes).
  prctl(PR_SET_CHILD_SUBREAPER, 1);
  const fs::path exe = self_executable();
  if (!plan.prepare.empty()) {
    fs::create_directories(abs_out / "packings");
    prepare_packings(plan, abs_out, exe, args.only);
  }
  const int stop = run_all(plan, abs_out, exe, args.only);
  if (stop) return stop;
  std::cerr << "talus study: extracting the quantities and writing the plots\n";
  if (run_script("study_report.py", {abs_out.string()}, "study.csv, study.json and the plots") != 0)
    throw std::runtime_error("scripts/study_report.py failed: the runs are kept in " + out.string() +
                             "/runs; fix the cause and rerun with --resume (nothing reruns)");
  std::cout << "talus study: wrote " << out.string() << "/ (study.csv, study.json, study_*.png; runs/ holds each run)\n";
  return 0;
}

}  // namespace talus::app
