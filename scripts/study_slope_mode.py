#!/usr/bin/env python3
"""Where and how a slope run's points move (docs/studies/slope_1cm_growth.md), per output:
kinetic energy, the points past 1 cm/s (how many, where they started, their mean velocity), the
body's mean horizontal displacement (points that start above y = 0.06 m, as scripts/study_slope.py),
and whether the fastest 5 % move with or against their four lattice neighbours (the median cosine of
a point's velocity with its neighbours' mean: -1 a grid-scale checkerboard, +1 a smooth field).

usage: study_slope_mode.py RUN_DIR [RUN_DIR ...] [--x0 FIRST_RUN_DIR] [--every 0.025]
Several RUN_DIRs are one run's restarts, merged by time; --x0 names the run whose first output holds
the starting positions (a restarted run's outputs begin at its restart).
"""
import os
import sys

import numpy as np

sys.path.insert(0, os.path.dirname(os.path.abspath(__file__)))
import study_quantities as sq  # noqa: E402


def frames(run_dir):
    """(t, positions, velocities, masses) of every output, sorted by point id."""
    out = []
    for t, x, v, m, ids in sq.history(run_dir, with_ids=True):
        o = np.argsort(ids)
        out.append((t, x[o, :2], v[o, :2], m[o]))
    return out


def neighbour_cosine(x0, v, spacing):
    """Per point: cosine between its velocity and the mean of its (up to four) lattice neighbours'."""
    d = np.linalg.norm(x0[:, None, :] - x0[None, :, :], axis=2)
    near = (d > 0) & (d < 1.05 * spacing)
    mean = (near @ v) / np.maximum(near.sum(1), 1)[:, None]
    return np.sum(v * mean, 1) / (np.linalg.norm(v, axis=1) * np.linalg.norm(mean, axis=1) + 1e-300)


def main():
    args, x0_dir, every = [], None, 0.025
    it = iter(sys.argv[1:])
    for a in it:
        if a == "--x0":
            x0_dir = next(it)
        elif a == "--every":
            every = float(next(it))
        else:
            args.append(a)
    if not args:
        raise SystemExit(__doc__)
    spacing = sq.point_spacing(sq.scene_of(args[0]))
    x0 = frames(x0_dir or args[0])[0][1]
    body = x0[:, 1] > 0.06
    merged = {}
    for d in args:
        for f in frames(d):
            merged[round(f[0], 6)] = f
    for t in sorted(merged):
        if abs(t / every - round(t / every)) > 1e-6:
            continue
        _, x, v, m = merged[t]
        s = np.linalg.norm(v, axis=1)
        line = f"t={t:.3f} KE={1e3 * 0.5 * np.sum(m * s**2):.3g} mJ/m <dx body>={1e3 * (x - x0)[body, 0].mean():.3f} mm"
        if s.max() > 0:
            top = s >= np.percentile(s, 95)
            cos = neighbour_cosine(x0, v, spacing)
            line += f" fastest 5%: {1e3 * np.median(s[top]):.2f} mm/s, cos {np.median(cos[top]):+.2f} (all {np.median(cos):+.2f})"
        fast = s > 0.01
        if fast.any():
            line += (f" | {fast.sum()} past 1 cm/s from x0 {x0[fast, 0].min():.2f}-{x0[fast, 0].max():.2f},"
                     f" y0 {x0[fast, 1].min():.3f}-{x0[fast, 1].max():.3f}, mean v ({1e3 * v[fast, 0].mean():.1f},"
                     f" {1e3 * v[fast, 1].mean():.1f}) mm/s")
        print(line)


if __name__ == "__main__":
    main()
