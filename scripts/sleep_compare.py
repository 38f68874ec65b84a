#!/usr/bin/python3
"""What materials[].rve.sleep changed in a 2D run: the run with sleep against the one without.

Usage: scripts/sleep_compare.py BASE_RUN_DIR SLEEP_RUN_DIR [--output K] [--thickness H]
At one output of both runs (default: the last output both have written, so runs still going
compare too): the front (the last column of h(x) at least H m high, study_quantities.py's
deposit profile, plus half a point spacing; H = 0: the last point; a slope on a foundation
layer: H above the layer), the free surface h(x) (largest |dh| and the L2 difference over the base's L2),
the RVE particle-steps spent so far (sum of the points' rve_cost), and the sleeping run's slept
point-updates (rve_slept_updates) against all its point-updates.
"""
import os
import re
import sys

import numpy as np

sys.path.insert(0, os.path.dirname(os.path.abspath(__file__)))
import study_quantities as sq  # noqa: E402


def outputs(run_dir):
    """{index: (t, pvtu path)} of the outputs scene.pvd lists."""
    pvd = open(os.path.join(run_dir, "scene.pvd")).read()
    found = {}
    for t, f in re.findall(r'timestep="([^"]+)"[^>]*file="([^"]+)"', pvd):
        found[int(re.search(r"(\d+)\.pvtu$", f).group(1))] = (float(t), os.path.join(run_dir, f))
    return found


def points_of(pvtu):
    pieces = re.findall(r'<Piece\s+Source="([^"]+)"', open(pvtu).read())
    parts = [sq.read_vtu_points(os.path.join(os.path.dirname(pvtu), p)) for p in pieces]
    return {k: np.concatenate([p[k] for p in parts]) for k in parts[0] if all(k in p for p in parts)}


def main():
    args = sys.argv[1:]
    option = lambda name, default: type(default)(args[args.index(name) + 1]) if name in args else default
    base, sleep = args[0], args[1]
    ob, os_ = outputs(base), outputs(sleep)
    k = option("--output", sorted(set(ob) & set(os_))[-1])
    thickness = option("--thickness", 0.0)
    t, pb = ob[k]
    _, ps = os_[k]
    cell = sq.point_spacing(sq.scene_of(base))
    b, s = points_of(pb), points_of(ps)
    xb, hb = sq.deposit_profile(b["Points"], cell)
    xs, hs = sq.deposit_profile(s["Points"], cell)
    fb, fs = sq.front_of(xb, hb, cell, thickness), sq.front_of(xs, hs, cell, thickness)
    n = max(len(hb), len(hs))
    hb_, hs_ = np.pad(hb, (0, n - len(hb))), np.pad(hs, (0, n - len(hs)))
    dh = hs_ - hb_
    spent_b, spent_s = float(np.sum(b["rve_cost"])), float(np.sum(s["rve_cost"]))
    print(f"output {k}, t = {t:.4g} s")
    print(f"front: without sleep {fb:.5g} m, with {fs:.5g} m, change {fs - fb:+.3g} m ({(fs - fb) / fb:+.2%})")
    print(f"free surface h(x): largest |dh| {np.max(np.abs(dh)):.3g} m (point spacing {cell:.4g} m), "
          f"L2 change {np.linalg.norm(dh) / np.linalg.norm(hb_):.3%} of the base's")
    print(f"particle-steps so far: without sleep {spent_b:.4g}, with {spent_s:.4g} ({spent_s / spent_b if spent_b else float('nan'):.3f} x)")
    if "rve_slept_updates" in s:
        print(f"slept point-updates so far: {np.sum(s['rve_slept_updates']):.0f}, asleep now: {np.sum(s['rve_asleep']):.0f}"
              f" of {len(s['rve_asleep'])} points")


if __name__ == "__main__":
    main()
