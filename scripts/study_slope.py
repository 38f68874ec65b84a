#!/usr/bin/python3
"""Study 3's plot: a slope's largest point displacement, toe travel and fastest point at the end
against the face angle.

Usage: scripts/study_slope.py OUT.png STUDY_DIR[=LABEL] ... [--phi DEG[=LABEL] ...]
Each STUDY_DIR is a finished talus study of slopes (cases/studies/slope_angle_*.toml) whose swept
bodies.0.vertices are the slope polygon (0,0) (X,0) (X,0.05) (toe,0.05) (0.1,0.3) (0,0.3): the face
angle is atan(0.25 / (toe - 0.1)). Its study.csv gives displacement_max, front_travel and
speed_end; a study that
also sweeps materials.0.friction_angle is drawn as one series per angle. --phi draws the measured
friction angles as vertical lines. Prints the table it draws, and for each run the largest point
displacement every 0.1 s (a standing slope settles and stops; a failing one keeps sliding).
"""
import csv
import json
import math
import os
import sys

sys.path.insert(0, os.path.dirname(os.path.abspath(__file__)))
import study_quantities as sq  # noqa: E402


def face_angle(vertices):
    v = json.loads(vertices)
    return math.degrees(math.atan2(0.3 - v[7], v[6] - v[8]))


def displacement_history(run_dir, every=0.1):
    """[(t, largest displacement since the first output)] every `every` s of outputs."""
    steps = sq.history(run_dir, with_ids=True)
    out, next_t = [], every
    for step in steps[1:]:
        if step[0] >= next_t - 1e-9:
            out.append((step[0], sq.displacement_max([steps[0], step])))
            next_t += every
    return out


def series_of(study_dir, label):
    rows = list(csv.DictReader(open(os.path.join(study_dir, "study.csv"))))
    out = {}
    for r in rows:
        phi = r.get("materials.0.friction_angle")
        name = f"{label}, phi = {phi} deg" if phi else label
        out.setdefault(name, []).append((face_angle(r["bodies.0.vertices"]), float(r["front_travel"]),
                                         float(r["speed_end"]), float(r["cpu_seconds"]), r["run"],
                                         float(r["displacement_max"])))
    return {k: sorted(v) for k, v in out.items()}


def main():
    args = sys.argv[1:]
    if len(args) < 2 or args[0].startswith("--"):
        raise SystemExit(__doc__)
    out, studies, phis = args[0], [], []
    i = 1
    while i < len(args):
        if args[i] == "--phi":
            phis.append(args[i + 1])
            i += 2
        else:
            studies.append(args[i])
            i += 1
    import matplotlib
    matplotlib.use("Agg")
    import matplotlib.pyplot as plt
    fig, (a0, a1, a2) = plt.subplots(1, 3, figsize=(14, 4.5))
    for spec in studies:
        d, _, label = spec.partition("=")
        for name, pts in series_of(d, label or os.path.basename(d.rstrip("/"))).items():
            x = [p[0] for p in pts]
            marker = "o-" if "phi" not in name else "s--"
            a0.plot(x, [100 * p[5] for p in pts], marker, label=name, ms=5)
            a1.plot(x, [100 * p[1] for p in pts], marker, label=name, ms=5)
            a2.plot(x, [p[2] for p in pts], marker, label=name, ms=5)
            for p in pts:
                print(f"{name:40s} {p[4]:>5s} face {p[0]:5.1f} deg  largest displacement {100 * p[5]:6.2f} cm  "
                      f"toe travel {100 * p[1]:5.1f} cm  "
                      f"speed at the end {p[2]:.4f} m/s  {p[3]:.0f} CPU s")
                if "phi" not in name:
                    hist = displacement_history(os.path.join(d, "runs", p[4]))
                    print(" " * 47 + "largest displacement (cm) at t = " +
                          ", ".join(f"{t:.1f}: {100 * u:.2f}" for t, u in hist))
    for spec in phis:
        deg, _, label = spec.partition("=")
        for ax in (a0, a1, a2):
            ax.axvline(float(deg), color="gray", ls=":", lw=1)
        a0.annotate(label or f"{deg} deg", (float(deg), 0.97), xycoords=("data", "axes fraction"), rotation=90,
                    fontsize=7, va="top", ha="right", color="dimgray")
    a0.set_xlabel("face angle (deg)")
    a0.set_ylabel("largest point displacement (cm)")
    a0.set_yscale("log")
    a1.set_xlabel("face angle (deg)")
    a1.set_ylabel("toe travel at the end (cm)")
    a2.set_xlabel("face angle (deg)")
    a2.set_ylabel("fastest point at the end (m/s)")
    a2.set_yscale("log")
    a0.legend(fontsize=7)
    a1.set_title("slope 0.25 m high on a 5 cm foundation, 2 cm grid, at t = 0.5 s (released at 0.1 s)", fontsize=9)
    fig.tight_layout()
    fig.savefig(out, dpi=110)
    print(f"wrote {out}")


if __name__ == "__main__":
    main()
