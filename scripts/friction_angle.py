#!/usr/bin/python3
"""Steady friction of a simple shear from a talus rve stress.csv.

Usage: scripts/friction_angle.py STRESS_CSV [t_from] [plane]
Averages the rows with t > t_from (default 1 s) and prints, for the shear plane
(default "xy": dv_x/dy), mu = |sigma_xy| / p (p the mean pressure, contact + Reynolds)
with three standard errors of the row means, and the Mohr-Coulomb friction angle of
that plane, phi = asin(R / s), R the radius and s the centre of the in-plane Mohr
circle (compression positive). For non-dilatant steady flow the shear plane is a
zero-extension plane and its stress ratio is sin(phi), so phi is the angle a
Mohr-Coulomb or Drucker-Prager (plane-strain fit) model of the same material takes.
"""
import csv
import math
import sys


def s(r, a, b):
    """Total (contact + Reynolds) stress component ab of a stress.csv row, Pa (study_quantities.py uses it too)."""
    k = a + b if a + b in ("xx", "yy", "zz", "xy", "xz", "yz") else b + a
    return float(r["sc_" + k]) + float(r["sr_" + k])


def main():
    path = sys.argv[1]
    t_from = float(sys.argv[2]) if len(sys.argv) > 2 else 1.0
    i, j = sys.argv[3] if len(sys.argv) > 3 else "xy"
    rows = [r for r in csv.DictReader(open(path)) if float(r["t"]) > t_from]
    if len(rows) < 2:
        sys.exit(f"{path}: fewer than two rows after t = {t_from} s")

    mean = lambda f: sum(f(r) for r in rows) / len(rows)
    sii, sjj, sij = mean(lambda r: s(r, i, i)), mean(lambda r: s(r, j, j)), mean(lambda r: s(r, i, j))
    p = mean(lambda r: float(r["pressure"]))
    mus = [abs(s(r, i, j)) / float(r["pressure"]) for r in rows]
    m = sum(mus) / len(mus)
    err = 3 * (sum((x - m) ** 2 for x in mus) / (len(mus) - 1)) ** 0.5 / len(mus) ** 0.5
    centre, radius = -(sii + sjj) / 2, math.hypot((sii - sjj) / 2, sij)
    print(f"{len(rows)} rows after t = {t_from} s: p = {p:.4g} Pa  mu = |s_{i}{j}|/p = {abs(sij) / p:.3f} "
          f"(+- {err:.3f})  Mohr-Coulomb phi = asin(R/s) = {math.degrees(math.asin(radius / centre)):.1f} deg  "
          f"atan(mu) = {math.degrees(math.atan(abs(sij) / p)):.1f} deg")


if __name__ == "__main__":
    main()
