#!/usr/bin/python3
"""Tables and plots of a talus study: study.csv, study.json, study_<quantity>.png in DIR.

Usage: scripts/study_report.py DIR [--with OTHER_DIR ...]
  (talus study calls it with DIR alone; rerun it on a finished study freely)
Reads DIR/study_plan.json (written by talus study) and each run's outputs in DIR/runs/<name>/.
study.csv: one row per configuration and repeat: the swept values, each quantity, its error bar,
its error against the reference (the reference configuration's mean over its repeats), the costs.
Each plot: |error against the reference| (relative) against CPU seconds on log axes, one point per
configuration (mean over repeats; error bar: the repeats' standard error, or the block-averaged
one of a single run), the Pareto front (no other point both cheaper and closer) drawn and its
points labelled with their settings (the other points too, smaller).
--with OTHER_DIR: another finished study of the same quantities (e.g. the Drucker-Prager column of
study 4 beside study 2) drawn on DIR's plots as a second series, its errors against DIR's
reference (values and profile), so both are read on one scale; listed in study.json under "with".
"""
import csv
import json
import math
import os
import sys

import numpy as np

sys.path.insert(0, os.path.dirname(os.path.abspath(__file__)))
import study_quantities as sq  # noqa: E402

UNITS = {"pressure": "Pa", "mu": "-", "mu_peak": "-", "coordination": "-", "porosity": "-", "reynolds_ratio": "-",
         "cost_per_strain": "s", "runout": "-", "height_axis": "-", "height_max": "-", "profile_l2": "-",
         "time_to_rest": "s", "front_travel": "m", "speed_end": "m/s",
         "displacement_max": "m"}


def load_plan(study_dir):
    """DIR/study_plan.json with each run's directory resolved (stored relative to DIR; an older
    talus stored absolute ones, which os.path.join keeps)."""
    plan = json.load(open(os.path.join(study_dir, "study_plan.json")))
    for r in plan["runs"]:
        r["dir"] = os.path.join(study_dir, r["dir"])
    return plan


def extract(plan, run, reference_profile):
    d = run["dir"]
    c = sq.costs(d)
    q = {}
    for name in plan["quantities"]:
        try:
            if plan["command"] == "rve":
                q[name] = sq.rve_quantity(name, d, plan["window"], plan["blocks"], c["cpu_seconds"])
            else:
                L0 = plan["collapse"][0]
                q[name] = sq.collapse_quantity(name, d, L0, plan["deposit_thickness"], reference_profile)
        except (FileNotFoundError, ValueError, KeyError, IndexError, ZeroDivisionError) as e:
            print(f"study_report: {run['name']}: {name}: {e}", file=sys.stderr)
            q[name] = (math.nan, None)
    return q, c


def label(plan, values, reference):
    """The settings that differ from the reference's (short key names), so labels stay readable."""
    diff = [f"{k.split('.')[-1]}={v}" for k, v, r in zip(plan["keys"], values, reference) if v != r]
    return ", ".join(diff) if diff else "as reference"


def pareto(points):
    """Indices of the (cost, error) points no other point dominates (as cheap and as close, and
    strictly better in one), by cost: a point that ties another in both cost and error stays on
    the front with it; one that only ties in cost (or error) and is worse in the other does not."""
    order = sorted(range(len(points)), key=lambda i: (points[i][0], points[i][1]))
    front, best = [], math.inf
    for i in order:
        tie = front and tuple(points[i]) == tuple(points[front[-1]])
        if points[i][1] < best or tie:
            front.append(i)
            best = points[i][1]
    return front


def label_offsets(x, y):
    """Offsets (points) of the point labels: neighbours along the log-x axis alternate above and
    below, and a point close to the previous one in both axes is pushed further out, so the
    short labels of a crowded corner do not print over each other."""
    order = np.argsort(np.log(x) + 1e-9 * np.log(y))
    offsets = [(4, 4)] * len(x)
    for k, i in enumerate(order):
        near = k > 0 and abs(math.log(x[i] / x[order[k - 1]])) < 0.15 and abs(math.log(y[i] / y[order[k - 1]])) < 0.3
        dy = (4 if k % 2 == 0 else -10) * (2 if near else 1)
        offsets[i] = (4, dy)
    return offsets


def plot(plan, name, configs, ref_cost, out, others=()):
    """configs: this study's points; others: (study name, points) drawn beside them, on the same front.
    Each point is labelled with its short id (c003; another study's with its series number); the
    settings of every id are listed beside the axes, the Pareto front's in bold."""
    import matplotlib
    matplotlib.use("Agg")
    import matplotlib.pyplot as plt
    fig = plt.figure(figsize=(10, 5))
    ax = fig.add_axes([0.08, 0.11, 0.52, 0.8])

    def usable(points, prefix):
        return [(c["cpu_seconds"], c["rel_error"], c["rel_bar"], prefix + c["id"], c["label"]) for c in points
                if not c["reference"] and c["rel_error"] >= 0 and c["cpu_seconds"] > 0 and math.isfinite(c["rel_error"])]

    series = [("configuration", "o", usable(configs, ""))] + [(f"{k + 2}: {n}", "s", usable(p, f"{k + 2}:"))
                                                             for k, (n, p) in enumerate(others)]
    # An error of exactly 0 (e.g. a run-out equal to the reference's on the same point spacing) has no
    # place on log axes: drawn as a triangle at half the smallest nonzero error, listed "= reference".
    positive = [p[1] for _, _, s in series for p in s if p[1] > 0]
    floor = 0.5 * min(positive) if positive else 1e-3
    series = [(n, m, [(x, y if y > 0 else floor, b, i, l if y > 0 else l + " (= reference)") for x, y, b, i, l in s])
              for n, m, s in series]
    pts = [p for _, _, s in series for p in s]
    for legend, marker, s in series:
        if s:
            x, y = np.array([p[0] for p in s]), np.array([p[1] for p in s])
            bar = np.array([p[2] if math.isfinite(p[2]) else 0.0 for p in s])
            ax.errorbar(x, y, yerr=[np.minimum(bar, 0.9 * y), bar], fmt=marker, capsize=3, label=legend)
            zero = y == floor
            if zero.any():
                ax.plot(x[zero], y[zero], "v", color="black", label=f"{legend}: error 0 (drawn at {floor:.2g})")
    front = []
    if pts:
        x = np.array([p[0] for p in pts])
        y = np.array([p[1] for p in pts])
        front = pareto(list(zip(x, y)))
        ax.plot(x[front], y[front], "-", color="tab:red", label="Pareto front")
        for i, off in enumerate(label_offsets(x, y)):
            ax.annotate(pts[i][3], (x[i], y[i]), textcoords="offset points", xytext=off, fontsize=7,
                        color="black" if i in front else "dimgray", fontweight="bold" if i in front else "normal")
        ax.set_xscale("log")
        ax.set_yscale("log")
    if ref_cost > 0:
        ax.axvline(ref_cost, ls="--", color="gray", label="reference's cost")
    ax.set_xlabel("CPU seconds (all ranks)")
    ax.set_ylabel(f"|{name} - reference| / |reference|")
    ax.set_title(f"{os.path.basename(plan['study_file'])}: {name} [{UNITS.get(name, '-')}] against cost", fontsize=9)
    ax.legend(fontsize=7)
    y0 = 0.91
    for i, p in enumerate(pts):  # the key: id, settings
        text = f"{p[3]}  {p[4]}"
        fig.text(0.62, y0, text if len(text) <= 68 else text[:67] + "…", fontsize=6.5, va="top",
                 fontweight="bold" if i in front else "normal", family="monospace")
        y0 -= 0.8 / max(len(pts), 22)
    fig.savefig(out, dpi=110)
    plt.close(fig)


def reference_profile_of(plan):
    """h(x) profile_l2 is measured against: profile_reference, else the study's reference run."""
    if plan["command"] != "run":
        return None
    ref_runs = [r for r in plan["runs"] if r["reference"]]
    src = plan.get("profile_reference") or (ref_runs[0]["dir"] if ref_runs else "")
    try:
        return sq.profile_of(src) if src else None
    except FileNotFoundError:
        return None


def per_configuration(plan, results, quantities, error, ref_value):
    """Mean over each configuration's repeats: (study.json entries, per-quantity plot points, reference's cost)."""
    runs = plan["runs"]
    ref_runs = [r for r in runs if r["reference"]]
    configs = {}
    for r, (q, c) in zip(runs, results):
        configs.setdefault(r["configuration"], []).append((r, q, c))
    entries, ref_cost = [], 0.0
    ref_values = ref_runs[0]["values"] if ref_runs else runs[0]["values"]
    per_q = {name: [] for name in quantities}
    for cname, members in configs.items():
        r0 = members[0][0]
        cpu = float(np.mean([c["cpu_seconds"] for _, _, c in members]))
        entry = {"configuration": cname, "values": dict(zip(plan["keys"], r0["values"])), "reference": r0["reference"],
                 "repeats": len(members), "cpu_seconds": cpu,
                 "wall_seconds": float(np.mean([c["wall_seconds"] for _, _, c in members])),
                 "particle_steps": float(np.mean([c["particle_steps"] for _, _, c in members]))}
        if r0["reference"]:
            ref_cost = cpu
        for name in quantities:
            vals = np.array([q[name][0] for _, q, _ in members], float)
            bars = [q[name][1] for _, q, _ in members]
            mean = float(np.nanmean(vals)) if np.isfinite(vals).any() else math.nan
            if len(vals) > 1:
                bar = float(np.nanstd(vals, ddof=1) / math.sqrt(len(vals)))
            else:
                bar = bars[0] if bars[0] is not None else math.nan
            err = error(name, mean)
            scale = abs(ref_value[name]) if name != "profile_l2" and ref_value[name] else 1.0
            entry[name] = {"value": mean, "error_bar": bar, "error_vs_reference": err}
            per_q[name].append({"id": cname, "label": label(plan, r0["values"], ref_values), "reference": r0["reference"], "cpu_seconds": cpu,
                                "rel_error": err / scale, "rel_bar": bar / scale})
        entries.append(entry)
    return entries, per_q, ref_cost


def overlay(other_dir, quantities, error, ref_value, reference_profile):
    """Another study's configurations with their errors against this study's reference (its own
    reference run is a point like the others)."""
    plan = load_plan(other_dir)
    name = os.path.splitext(os.path.basename(plan["study_file"]))[0]
    missing = [q for q in quantities if q not in plan["quantities"]]
    if missing:
        raise SystemExit(f"study_report: --with {other_dir}: the study has no {', '.join(missing)}")
    results = [extract(plan, r, reference_profile) for r in plan["runs"]]
    entries, per_q, _ = per_configuration(plan, results, quantities, error, ref_value)
    for points in per_q.values():
        for p in points:
            p["reference"] = False
    return name, entries, per_q



def error_vs_reference(name, v, ref_value):
    """The error of a value against the reference's (profile_l2 is itself that distance)."""
    return abs(v - ref_value[name]) if name != "profile_l2" else v


def csv_row(r, q, c, quantities, ref_value, cost_cols):
    """One study.csv row: the run, its swept values, each quantity with its error bar, its error
    against the reference (absolute; profile_l2 is itself that distance) and relative, the costs."""
    row = [r["name"], r["configuration"], r["repeat"], r["seed"], int(r["reference"])] + r["values"]
    for name in quantities:
        v, e = q[name]
        err = error_vs_reference(name, v, ref_value)
        rel = err / abs(ref_value[name]) if name != "profile_l2" and ref_value[name] else err
        row += [v, "" if e is None else e, err, rel]
    return row + [c.get(k, "") for k in cost_cols]

def main():
    args = sys.argv[1:]
    if not args or args[0].startswith("--") or len(args) % 2 == 0 or any(a != "--with" for a in args[1::2]):
        raise SystemExit("usage: scripts/study_report.py DIR [--with OTHER_DIR ...]")
    out, others = args[0], args[2::2]
    plan = load_plan(out)
    runs = plan["runs"]
    reference_profile = reference_profile_of(plan)
    results = [extract(plan, r, reference_profile) for r in runs]
    quantities = plan["quantities"]

    # Reference value of each quantity: the mean over the reference configuration's repeats.
    ref_value = {}
    for name in quantities:
        v = [q[name][0] for r, (q, _) in zip(runs, results) if r["reference"] and math.isfinite(q[name][0])]
        ref_value[name] = float(np.mean(v)) if v else math.nan
    if "profile_l2" in ref_value:
        ref_value["profile_l2"] = 0.0  # the quantity is itself the distance to the reference

    def error(name, v):
        return error_vs_reference(name, v, ref_value)

    cost_cols = ["wall_seconds", "cpu_seconds", "particle_steps", "peak_memory_bytes", "exit"]
    header = ["run", "configuration", "repeat", "seed", "reference"] + plan["keys"]
    for name in quantities:
        header += [name, name + "_error_bar", name + "_error_vs_reference", name + "_relative_error"]
    header += cost_cols
    rows = []
    for r, (q, c) in zip(runs, results):
        rows.append(csv_row(r, q, c, quantities, ref_value, cost_cols))
    with open(os.path.join(out, "study.csv"), "w", newline="") as f:
        w = csv.writer(f, lineterminator="\n")
        w.writerow(header)
        w.writerows(rows)

    # Per configuration (mean over repeats) for the plots and study.json.
    entries, per_q, ref_cost = per_configuration(plan, results, quantities, error, ref_value)
    summary = {"study_file": plan["study_file"], "keys": plan["keys"], "quantities": {}, "configurations": entries}
    with_points = []
    for other in others:
        name, other_entries, other_q = overlay(other, quantities, error, ref_value, reference_profile)
        summary.setdefault("with", {})[name] = other_entries
        with_points.append((name, other_q))
    for name in quantities:
        summary["quantities"][name] = {"unit": UNITS.get(name, "-"), "reference_value": ref_value[name]}
    with open(os.path.join(out, "study.json"), "w") as f:
        json.dump(summary, f, indent=1, default=lambda v: None)
    for name in quantities:
        plot(plan, name, per_q[name], ref_cost, os.path.join(out, f"study_{name}.png"),
             [(n, q[name]) for n, q in with_points])
    print(f"study_report: {out}/study.csv ({len(rows)} rows), study.json, "
          + ", ".join(f"study_{n}.png" for n in quantities))


if __name__ == "__main__":
    main()
