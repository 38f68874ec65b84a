// A study file (talus study): a base scene, the keys to sweep, the reference
// configuration, repeats with seeds and the quantities; read, validated (every
// configuration's scene is loaded against its schema before anything runs) and
// expanded into the list of runs.
#pragma once

#include <map>
#include <string>
#include <vector>

namespace talus::app {

// One value of a swept key: as TOML text for --set, and as shown in tables.
struct SweepValue {
  std::string toml;
  bool operator==(const SweepValue&) const = default;
};

struct StudyRun {
  std::string name;                       // c003, or c003_r1 for a repeat
  std::string configuration;              // c003
  std::vector<SweepValue> values;         // one per swept key, in sweep order
  int repeat = 0;                         // 0 .. repeats-1
  long seed = 0;                          // the seed_key value of this repeat (when repeats > 1)
  bool reference = false;                 // the reference configuration
  std::vector<std::string> sets;          // --set arguments of its run (its packing_file is added at launch)
  std::vector<std::string> prepare_sets;  // --set arguments of its talus prepare ("" = none)
  int packing = -1;                       // index of its prepared packing, -1 = none
  double weight = 1.0;                    // projected cost (particle-steps) for the ETA
};

struct StudyPlan {
  std::string file;                     // the study file
  std::string command;                  // "rve" or "run"
  std::string base;                     // base scene path (as given, resolved against the study file)
  std::string prepare;                  // run scene whose packing talus prepare makes ("" = none)
  std::vector<std::string> keys;        // swept keys (dotted scene paths; prepare.* go to talus prepare)
  std::string combine;                  // product, zip, one_at_a_time
  int repeats = 1;
  std::string seed_key;
  long first_seed = 1;
  int ranks = 1;
  std::vector<std::string> quantities;
  std::vector<double> window;           // [t0, t1] s of the RVE quantities (empty: the second half)
  int blocks = 8;                       // blocks of the block average
  std::string profile_reference;        // collapse: reference run whose h(x) the profile L2 is against ("" = the study's)
  std::vector<double> collapse;         // collapse: L0, H0 (m), the initial column
  double deposit_thickness = 0.0;       // collapse: the front is where h(x) falls below this (m; 0 = the last point)
  std::string packing_key;              // the key its prepared packing is passed as ("" = none)
  std::vector<std::vector<std::string>> packing_sets;  // distinct prepare --set lists, one per packing
  std::vector<StudyRun> runs;
  // The study file's line of each key its runs --set (a `set` entry, a [[sweep]]; "prepare.KEY"
  // for a preparation key), so an error found in a configuration names where the user wrote it.
  std::map<std::string, long> key_lines;
};

// "FILE:LINE: KEY: " for the first key of `plan.key_lines` that `message` quotes ('KEY'), "" if none.
std::string study_key_location(const StudyPlan& plan, const std::string& message);

// The quantity names talus study knows (scripts/study_quantities.py extracts them).
const std::vector<std::string>& study_quantity_names();

// Reads and validates `file`. Throws InputError naming the key and the study
// file's line for any problem, and SceneError-derived messages of a
// configuration whose scene does not load.
StudyPlan read_study_plan(const std::string& file);

// A run's directory and a prepared packing's file, relative to the study directory.
std::string study_run_dir(const StudyRun& run);
std::string study_packing_file(int packing);
// The --set that passes a run its prepared packing, `file` where the run finds it.
std::string study_packing_set(const StudyPlan& plan, const std::string& file);

// The plan as JSON (study_plan.json: what scripts/study_report.py reads), its paths
// relative to the study directory. With `legacy_root`, the text an older talus wrote
// for a study in that absolute directory (absolute paths, the packing in `sets`), so
// such a plan can still be recognised.
std::string study_plan_json(const StudyPlan& plan, const std::string& legacy_root = "");

// How a study directory's stored study_plan.json relates to the plan of its study file now.
struct StoredPlan {
  enum Kind { same, appended, changed } kind = same;
  std::string legacy_root;  // the absolute directory an older talus's plan names ("" = a relative plan)
  std::size_t appended_runs = 0;
  std::string difference;   // changed: the first line that differs, stored against now
  std::string key;          // changed: "FILE:LINE: KEY: " of the --set that differs ("" = another line)
};
StoredPlan compare_stored_plan(const std::string& stored, const StudyPlan& plan);

}  // namespace talus::app
