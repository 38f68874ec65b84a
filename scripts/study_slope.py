#!/usr/bin/python3
"""Study 3's plot: a slope's largest point displacement, toe travel and fastest point at the end
and its slide against the face angle.

Usage: scripts/study_slope.py OUT.png STUDY_DIR[=LABEL] ... [--phi DEG[=LABEL] ...]
Each STUDY_DIR is a finished talus study of slopes (cases/studies/slope_angle_*.toml) whose swept
bodies.0.vertices are the slope polygon (0,0) (X,0) (X,0.05) (toe,0.05) (0.1,0.3) (0,0.3): the face
angle is atan(0.25 / (toe - 0.1)). Its study.csv gives displacement_max, front_travel and
speed_end, its runs' outputs the slide (the body's mean horizontal speed over t = 0.1-0.2 s, the
first 0.1 s after the geostatic stage, and over the last 0.1 s); a study that
also sweeps materials.0.friction_angle is drawn as one series per angle. --phi draws the measured
friction angles as vertical lines. Prints the table it draws, and for each run the largest point
displacement and the mean horizontal displacement of the slope body (the points that started above
the foundation) every 0.1 s: a standing slope settles and stops, a failing one slides faster and
faster.
"""
import csv
import json
import math
import os
import sys

import numpy as np

sys.path.insert(0, os.path.dirname(os.path.abspath(__file__)))
import study_quantities as sq  # noqa: E402


def face_angle(vertices):
    v = json.loads(vertices)
    return math.degrees(math.atan2(0.3 - v[7], v[6] - v[8]))


def displacement_history(run_dir, every=0.1, above=0.06):
    """[(t, largest displacement, mean horizontal displacement of the points that started above
    y = `above` (the slope body, not its foundation), kinetic energy (J/m))] since the first
    output, every `every` s."""
    steps = sq.history(run_dir, with_ids=True)
    x0 = steps[0][1][np.argsort(steps[0][4])]
    body = x0[:, 1] > above
    out, next_t = [], every
    for step in steps[1:]:
        if step[0] >= next_t - 1e-9:
            x = step[1][np.argsort(step[4])]
            ke = 0.5 * float(np.sum(step[3] * np.sum(step[2] ** 2, axis=1)))
            out.append((step[0], sq.displacement_max([steps[0], step]), float((x - x0)[body, 0].mean()), ke))
            next_t += every
    return out


def series_of(study_dir, label):
    """{series name: [(face angle, row, displacement history)]} sorted by angle; unfinished runs left out."""
    rows = list(csv.DictReader(open(os.path.join(study_dir, "study.csv"))))
    out = {}
    for r in rows:
        if not math.isfinite(float(r["displacement_max"])):
            continue
        phi = r.get("materials.0.friction_angle")
        name = f"{label}, phi = {phi} deg" if phi else label
        hist = displacement_history(os.path.join(study_dir, "runs", r["run"]))
        out.setdefault(name, []).append((face_angle(r["bodies.0.vertices"]), r, hist))
    return {k: sorted(v, key=lambda p: p[0]) for k, v in out.items()}


def slide_speed(hist, window=-1):
    """The slope body's mean horizontal speed (m/s) over the 0.1 s that ends at hist[window]: the
    last by default; window=1: t = 0.1-0.2 s, the first 0.1 s after a 0.1 s geostatic stage."""
    (t0, _, u0, _), (t1, _, u1, _) = hist[window - 1], hist[window]
    return (u1 - u0) / (t1 - t0)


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
            a0.plot(x, [100 * float(r["displacement_max"]) for _, r, _ in pts], marker, label=name, ms=5)
            line = a1.plot(x, [1000 * slide_speed(h, 1) for _, _, h in pts], marker, label=f"{name}: t = 0.1-0.2 s",
                           ms=5)[0]
            a1.plot(x, [1000 * slide_speed(h) for _, _, h in pts], marker[0], ls=":", color=line.get_color(),
                    alpha=0.4, ms=3, label=f"{name}: t = 0.4-0.5 s")
            a2.plot(x, [float(r["speed_end"]) for _, r, _ in pts], marker, label=name, ms=5)
            for angle, r, h in pts:
                print(f"{name:34s} {r['run']:>5s} face {angle:4.1f} deg: largest displacement "
                      f"{100 * float(r['displacement_max']):5.2f} cm, slide {1000 * slide_speed(h, 1):5.2f} mm/s at 0.1-0.2 s, "
                      f"{1000 * slide_speed(h):5.2f} at 0.4-0.5 s, "
                      f"toe travel {100 * float(r['front_travel']):4.1f} cm, fastest point {float(r['speed_end']):.3f} m/s, "
                      f"{float(r['cpu_seconds']):.0f} CPU s, {float(r['wall_seconds']):.0f} wall s")
                print(" " * 40 + "largest / body's mean horizontal displacement (cm) / kinetic energy (mJ/m) at t = " +
                      ", ".join(f"{t:.1f}: {100 * u:.2f} / {100 * ux:.3f} / {1000 * ke:.2g}" for t, u, ux, ke in h))
    for spec in phis:
        deg, _, label = spec.partition("=")
        for ax in (a0, a1, a2):
            ax.axvline(float(deg), color="gray", ls=":", lw=1)
        a1.annotate(label or f"{deg} deg", (float(deg), 0.03), xycoords=("data", "axes fraction"), rotation=90,
                    fontsize=7, va="bottom", ha="right", color="dimgray")
    a0.set_xlabel("face angle (deg)")
    a0.set_ylabel("largest point displacement (cm)")
    a0.set_yscale("log")
    a1.set_xlabel("face angle (deg)")
    a1.set_ylabel("slope body's mean horizontal speed (mm/s)")
    a1.legend(fontsize=6)
    a1.set_yscale("symlog", linthresh=1.0)
    for level, text in ((1.0, "stands below"), (3.0, "fails above")):
        a1.axhline(level, color="black", lw=0.6, ls="--")
        a1.annotate(text, (0.01, level), xycoords=("axes fraction", "data"), fontsize=7, va="bottom")
    a2.set_xlabel("face angle (deg)")
    a2.set_ylabel("fastest point at the end (m/s)")
    a2.set_yscale("log")
    a0.legend(fontsize=7)
    fig.suptitle("slope 0.25 m high on a 5 cm foundation (grid as labelled), at t = 0.5 s (released at 0.1 s); "
                 "dotted: the packing's friction angles", fontsize=9)
    fig.tight_layout()
    fig.savefig(out, dpi=110)
    print(f"wrote {out}")


if __name__ == "__main__":
    main()
