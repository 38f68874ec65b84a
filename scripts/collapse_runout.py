#!/usr/bin/python3
"""Run-out and final height of a 2D column collapse from a talus run checkpoint.

Usage: scripts/collapse_runout.py CHECKPOINT.h5 L0 H0 [cell]
The front is the largest x of a material point plus half a point spacing (`cell`,
the point spacing, default 0.0125 m); the height is the largest y plus the same.
Prints a = H0/L0, (L_inf - L0)/L0 and H_inf/L0 beside the published 2D scaling
for a < ~3 (Lube et al. 2005: (L_inf - L0)/L0 ~ 1.2 a; Lajeunesse et al. 2005: ~1.2 a,
H_inf/L0 ~ a for a < 0.7 and falling below it after).
"""
import sys

import h5py
import numpy as np



def front_and_height(x, cell):
    """Front (largest x) and height (largest y) of point positions x (N x 2+), each plus half a point spacing, m."""
    return x[:, 0].max() + 0.5 * cell, x[:, 1].max() + 0.5 * cell


def main():
    path, L0, H0 = sys.argv[1], float(sys.argv[2]), float(sys.argv[3])
    cell = float(sys.argv[4]) if len(sys.argv) > 4 else 0.0125
    x = h5py.File(path, "r")["points/position"][:]
    front, height = front_and_height(x, cell)
    a = H0 / L0
    print(f"a = {a:.3g}  run-out (L_inf - L0)/L0 = {(front - L0) / L0:.3g}  (published 1.2 a = {1.2 * a:.3g})"
          f"  final height H_inf/L0 = {height / L0:.3g}  front at {front:.4g} m")


if __name__ == "__main__":
    main()
