#!/usr/bin/python3
"""The result of one finished 2D column collapse (talus study --extract RUN_DIR [--out DIR]).

Usage: scripts/study_extract.py RUN_DIR [OUT_DIR]
Writes into OUT_DIR (default RUN_DIR):
  extract_profile.csv  x (m), h (m): the final free surface h(x), per column of one point spacing
  extract_history.csv  t (s), front (m), axis_height (m), max_speed (m/s), kinetic_energy (J/m, plane strain) of every output
  extract_profile.png  the final h(x)/L0 against x/L0 beside the published 2D scaling
                       (Lube et al. 2005: (L_inf - L0)/L0 = 1.2 a for a < 2.3, 1.9 a^(2/3) above;
                       H_inf/L0 = a for a < 1.15, a^(2/5) above; a = H0/L0)
and prints run-out, H_inf/L0 (axis and highest) and the time to rest (study_quantities.py).
L0, H0 are the first body's width and height (scene.toml).
"""
import csv
import os
import sys

import numpy as np

sys.path.insert(0, os.path.dirname(os.path.abspath(__file__)))
import study_quantities as sq  # noqa: E402


def published(a):
    runout = 1.2 * a if a < 2.3 else 1.9 * a ** (2 / 3)
    height = a if a < 1.15 else a ** 0.4
    return runout, height


def main():
    run = sys.argv[1]
    out = sys.argv[2] if len(sys.argv) > 2 else run
    os.makedirs(out, exist_ok=True)
    scene = sq.scene_of(run)
    body = scene["bodies"][0]
    L0 = body["max"][0] - body["min"][0]
    H0 = body["max"][1] - body["min"][1]
    cell = sq.point_spacing(scene)
    xc, h = sq.profile_of(run)
    with open(os.path.join(out, "extract_profile.csv"), "w", newline="") as f:
        w = csv.writer(f, lineterminator="\n")
        w.writerow(["x", "h"])
        w.writerows(zip(xc, h))
    steps = sq.history(run)
    with open(os.path.join(out, "extract_history.csv"), "w", newline="") as f:
        w = csv.writer(f, lineterminator="\n")
        w.writerow(["t", "front", "axis_height", "max_speed", "kinetic_energy"])
        for t, x, v, m in steps:
            cx, ch = sq.deposit_profile(x, cell)
            front, _ = sq.front_and_height(x, cell)
            w.writerow([t, front, ch[0], float(np.linalg.norm(v, axis=1).max()), 0.5 * float(np.sum(m * np.sum(v * v, axis=1)))])
    a = H0 / L0
    runout = (sq.front_of(xc, h, cell, 0.0) - L0) / L0
    rest = sq.time_to_rest(steps)
    pr, ph = published(a)
    print(f"a = {a:.3g}: run-out (L_inf - L0)/L0 = {runout:.3g} (published {pr:.3g}), H_inf/L0 at the axis "
          f"{h[0] / L0:.3g}, highest {h.max() / L0:.3g} (published {ph:.3g}), time to rest {rest:.3g} s")

    import matplotlib
    matplotlib.use("Agg")
    import matplotlib.pyplot as plt
    fig, ax = plt.subplots(figsize=(8, 3.5))
    ax.step(xc / L0, h / L0, where="mid", label="talus: final h(x)")
    ax.plot([0, 1, 1], [a, a, 0], ":", color="gray", label=f"initial column (a = {a:.3g})")
    ax.axvline(1 + pr, color="tab:red", ls="--", label=f"published run-out 1 + {pr:.2g}")
    ax.axhline(ph, color="tab:green", ls="--", label=f"published H_inf/L0 = {ph:.2g}")
    ax.set_xlabel("x / L0")
    ax.set_ylabel("h / L0")
    ax.set_title(f"{os.path.basename(os.path.normpath(run))}: deposit (Lube et al. 2005 scaling)")
    ax.legend(fontsize=7)
    fig.tight_layout()
    fig.savefig(os.path.join(out, "extract_profile.png"), dpi=110)
    print(f"wrote {out}/extract_profile.csv, extract_history.csv, extract_profile.png")


if __name__ == "__main__":
    main()
