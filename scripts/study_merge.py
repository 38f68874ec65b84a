#!/usr/bin/python3
"""Merge the rows of a study run in a new directory into the tables and plots of its earlier runs,
whose run directories are gone (only their study.csv / study.json were kept, e.g. in docs/studies/).

Usage: scripts/study_merge.py OLD_PREFIX NEW_DIR [NEW_DIR ...] [--out OUT_PREFIX] [--profile-reference RUN_DIR]
  OLD_PREFIX: the kept tables, OLD_PREFIX.csv and OLD_PREFIX.json (study_report.py's study.csv/.json)
  NEW_DIR: a study directory of the same study file (talus study --only ... --out NEW_DIR; rows may
           have been appended to the file since the old rows ran, and sweep keys added)
  writes OUT_PREFIX.csv, OUT_PREFIX.json, OUT_PREFIX_<quantity>.png (OUT_PREFIX defaults to OLD_PREFIX)
A run of NEW_DIR is added when it has a summary.json and its name is not an old row (old rows are
kept as they are). Its quantities are read as study_report.py reads them, with the errors against
the old reference values (OLD_PREFIX.json), so old and new rows stand on one scale; profile_l2 needs
the reference's h(x): --profile-reference RUN_DIR, else the new study's reference run if it ran,
else it is NaN (the old reference's run directory is gone). An old row's swept values must equal the
new plan's row of that name (else the numbering moved: refused); keys the old rows lack are filled
from the plan. The "with" series of OLD_PREFIX.json (another study on the same plots) is kept.
"""
import csv
import json
import math
import os
import sys

sys.path.insert(0, os.path.dirname(os.path.abspath(__file__)))
import study_report as sr  # noqa: E402
import study_quantities as sq  # noqa: E402


def parse(args):
    opts = {"out": None, "profile_reference": None, "new": []}
    it = iter(args)
    for a in it:
        if a in ("--out", "--profile-reference"):
            opts[a[2:].replace("-", "_")] = next(it, None)
        elif a.startswith("--"):
            raise SystemExit(f"study_merge: unknown option {a}\n{__doc__}")
        else:
            opts["new"].append(a)
    if len(opts["new"]) < 2 or args[-1:] in (["--out"], ["--profile-reference"]):
        raise SystemExit(__doc__)
    opts["old"] = opts["new"].pop(0)
    opts["out"] = opts["out"] or opts["old"]
    return opts


def same_value(a, b):
    try:
        return math.isclose(float(a), float(b), rel_tol=1e-12)
    except ValueError:
        return str(a) == str(b)


def check_old_rows(old_rows, plan):
    """Every old row's swept values equal the plan's row of the same name (exits naming the first that does not)."""
    by_name = {r["name"]: r for r in plan["runs"]}
    for row in old_rows:
        run = by_name.get(row["run"])
        if run is None:
            raise SystemExit(f"study_merge: old row {row['run']} is not a run of the new plan")
        for k, v in zip(plan["keys"], run["values"]):
            if k in row and not same_value(row[k], v):
                raise SystemExit(f"study_merge: old row {row['run']}: {k} = {row[k]} in the old table, "
                                 f"{v} in the new plan (rows renumbered?)")


def reference_profile(opts, plans):
    if opts["profile_reference"]:
        return sq.profile_of(opts["profile_reference"])
    for plan in plans:
        for r in plan["runs"]:
            if r["reference"] and os.path.exists(os.path.join(r["dir"], "summary.json")):
                return sq.profile_of(r["dir"])
    return None


def points_of_entries(entries, plan_keys, label_of, ref_value):
    """Plot points (study_report.plot's form) of study.json entries."""
    per_q = {name: [] for name in ref_value}
    for e in entries:
        for name in ref_value:
            q = e.get(name) or {}
            err = q.get("error_vs_reference")
            bar = q.get("error_bar")
            scale = abs(ref_value[name]) if name != "profile_l2" and ref_value[name] else 1.0
            per_q[name].append({"id": e["configuration"], "label": label_of(e), "reference": e["reference"],
                                "cpu_seconds": e["cpu_seconds"],
                                "rel_error": math.nan if err is None else err / scale,
                                "rel_bar": math.nan if bar is None else bar / scale})
    return per_q


def with_points(others, ref_value):
    """The kept "with" series: labels against their own study's reference entry."""
    out = []
    for name, entries in others.items():
        ref = next((e["values"] for e in entries if e["reference"]), entries[0]["values"])
        keys = list(ref)

        def label_of(e, keys=keys, ref=ref):
            return sr.label({"keys": keys}, [e["values"][k] for k in keys], [ref[k] for k in keys])
        pts = points_of_entries(entries, keys, label_of, ref_value)
        for p in (p for ps in pts.values() for p in ps):
            p["reference"] = False
        out.append((name, pts))
    return out


def main():
    opts = parse(sys.argv[1:])
    old_rows = list(csv.DictReader(open(opts["old"] + ".csv")))
    old = json.load(open(opts["old"] + ".json"))
    plans = [sr.load_plan(d) for d in opts["new"]]
    plan = plans[0]
    if any(p["keys"] != plan["keys"] or p["study_file"] != plan["study_file"] for p in plans[1:]):
        raise SystemExit("study_merge: the new directories are not of one study file with one set of keys")
    check_old_rows(old_rows, plan)
    quantities = list(old["quantities"])
    ref_value = {n: old["quantities"][n]["reference_value"] for n in quantities}
    ref_values = next((r["values"] for r in plan["runs"] if r["reference"]), plan["runs"][0]["values"])

    profile = reference_profile(opts, plans)
    if profile is None and "profile_l2" in quantities:
        print("study_merge: no reference run directory: the new rows' profile_l2 is NaN", file=sys.stderr)
    # Each run of the plan, in its order: the old row where it finished there (exit 0, or 3: a result),
    # else the run of the first NEW_DIR that has its summary.json (NaN where none ran it).
    kept = {r["run"]: r for r in old_rows if r["exit"] in ("0", "3")}
    old_entry = {e["configuration"]: e for e in old["configurations"]}
    runs = []
    for r in plan["runs"]:
        if r["name"] in kept:
            runs.append(("old", r))
            continue
        ran = [p_r for p in plans for p_r in p["runs"] if p_r["name"] == r["name"]
               and os.path.exists(os.path.join(p_r["dir"], "summary.json"))]
        runs.append(("new", ran[0] if ran else r))
    new_runs = [r for kind, r in runs if kind == "new"]
    results = dict(zip((r["name"] for r in new_runs), (sr.extract(plan, r, profile) for r in new_runs)))

    header = ["run", "configuration", "repeat", "seed", "reference"] + plan["keys"]
    for name in quantities:
        header += [name, name + "_error_bar", name + "_error_vs_reference", name + "_relative_error"]
    cost_cols = ["wall_seconds", "cpu_seconds", "particle_steps", "peak_memory_bytes", "exit"]
    header += cost_cols
    rows, entries = [], []
    for kind, r in runs:
        if kind == "old":
            filled = dict(zip(plan["keys"], r["values"]))
            rows.append([kept[r["name"]].get(h, filled.get(h, "")) for h in header])
            entries.append(dict(old_entry[r["configuration"]], values=filled))
            continue
        q, c = results[r["name"]]
        rows.append(sr.csv_row(r, q, c, quantities, ref_value, cost_cols))
        # one run per configuration here (repeats of a merged study are not supported)
        entries += sr.per_configuration(dict(plan, runs=[r]), [(q, c)], quantities, lambda name, v: sr.error_vs_reference(name, v, ref_value), ref_value)[0]
    with open(opts["out"] + ".csv", "w", newline="") as f:
        w = csv.writer(f, lineterminator="\n")
        w.writerow(header)
        w.writerows(rows)

    added = [r["name"] for r in new_runs if os.path.exists(os.path.join(r["dir"], "summary.json"))]
    summary = {"study_file": plan["study_file"], "keys": plan["keys"], "quantities": old["quantities"],
               "configurations": entries, "merged": {"kept": opts["old"] + ".csv", "added_from": opts["new"],
                                                     "added": added}}
    if "with" in old:
        summary["with"] = old["with"]
    with open(opts["out"] + ".json", "w") as f:
        json.dump(summary, f, indent=1, default=lambda v: None)

    def label_of(e):
        return sr.label(plan, [e["values"][k] for k in plan["keys"]], ref_values)
    per_q = points_of_entries(entries, plan["keys"], label_of, ref_value)
    others = with_points(old.get("with", {}), ref_value)
    ref_cost = next((e["cpu_seconds"] for e in entries if e["reference"]), 0.0)
    for name in quantities:
        sr.plot(plan, name, per_q[name], ref_cost, f"{opts['out']}_{name}.png",
                [(n, q[name]) for n, q in others])
    print(f"study_merge: {opts['out']}.csv ({len(rows)} rows: {len(kept)} kept, {len(added)} added: "
          f"{', '.join(added) or 'none'}), .json, "
          + ", ".join(f"_{n}.png" for n in quantities))


if __name__ == "__main__":
    main()
