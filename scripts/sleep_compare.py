#!/usr/bin/python3
"""What materials[].rve.sleep changed in a 2D run: the run with sleep against the one without.

Usage: scripts/sleep_compare.py BASE_RUN_DIR SLEEP_RUN_DIR [--output K] [--thickness H] [--why]
At one output of both runs (default: the last output both have written, so runs still going
compare too): the front (the last column of h(x) at least H m high, study_quantities.py's
deposit profile, plus half a point spacing; H = 0: the last point; a slope on a foundation
layer: H above the layer), the free surface h(x) (largest |dh| and the L2 difference over the base's L2),
the stress field (the points' stress matched by id: the Frobenius norm of the difference over the
base's, and the median |dp|/p of a point), the RVE particle-steps spent so far (sum of the points'
rve_cost), and the sleeping run's slept
point-updates (rve_slept_updates) against all its point-updates.
When both runs finished (checkpoint_final.h5, summary.json): run-out (L_inf - L0)/L0 and H_inf/L0
(collapse_runout.py's front and height: the last point plus half a spacing; L0, H0 the first
body's extent, a box), the final profile's L2 difference (study_quantities.py's profile_l2, the
base as its reference), the largest point displacement (first output to last) and the slope body's
mean horizontal displacement (study_slope.py: points that started above y = 0.06 m), and from
summary.json wall seconds, RVE particle-steps, point-updates asleep and particle-steps saved.
--why: at every output of the sleeping run, the share of its points that pass each of the sleep
tests (rve_strain_increment, rve_unbalanced_force, rve_kinetic_ratio against the scene's
sleep_* tolerances) and the medians of the three measures: which test keeps the points awake.
"""
import json
import os
import re
import sys

import numpy as np

sys.path.insert(0, os.path.dirname(os.path.abspath(__file__)))
import study_quantities as sq  # noqa: E402
import study_slope  # noqa: E402

DEFAULTS = {"sleep_strain_increment": 1e-7, "sleep_unbalanced_force": 1e-3, "sleep_kinetic_energy": 1e-6}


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


def compare_output(base, sleep, k, thickness):
    ob, os_ = outputs(base), outputs(sleep)
    t, pb = ob[k]
    cell = sq.point_spacing(sq.scene_of(base))
    b, s = points_of(pb), points_of(os_[k][1])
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
    ib, is_ = np.argsort(b["id"]), np.argsort(s["id"])
    sb, ss = b["stress"][ib], s["stress"][is_]
    pb, ps = -(sb[:, 0] + sb[:, 4] + sb[:, 8]) / 3, -(ss[:, 0] + ss[:, 4] + ss[:, 8]) / 3
    held = pb > 0  # a point without pressure (a granular gas) has no relative change
    print(f"stress field (points matched by id): Frobenius change {np.linalg.norm(ss - sb) / np.linalg.norm(sb):.3%} of the"
          f" base's, median point |dp| / p {np.median(np.abs(ps - pb)[held] / pb[held]):.3%}")
    if "rve_slept_updates" in s:
        print(f"slept point-updates so far: {np.sum(s['rve_slept_updates']):.0f}, asleep now: {np.sum(s['rve_asleep']):.0f}"
              f" of {len(s['rve_asleep'])} points")


def compare_final(base, sleep):
    scene = sq.scene_of(base)
    cell = sq.point_spacing(scene)
    body = scene["bodies"][0]
    print("finished runs (checkpoint_final.h5, summary.json):")
    if body.get("shape", "box") == "box":
        L0, H0 = body["max"][0] - body["min"][0], body["max"][1] - body["min"][1]
        for name, d in (("without", base), ("with", sleep)):
            front, height = sq.front_and_height(sq.final_positions(d), cell)
            print(f"  {name:7s} sleep: run-out (L_inf - L0)/L0 {(front - L0) / L0:.4g}, H_inf/L0 {height / L0:.4g}"
                  f" (front {front:.4g} m, L0 {L0:.3g}, H0 {H0:.3g})")
    l2, _ = sq.collapse_quantity("profile_l2", sleep, 1.0, 0.0, sq.profile_of(base))
    print(f"  final profile L2 difference (profile_l2, the base as reference): {l2:.4f}")
    for name, d in (("without", base), ("with", sleep)):
        hist = study_slope.displacement_history(d)
        steps = sq.history(d, with_ids=True)
        print(f"  {name:7s} sleep: largest point displacement {100 * sq.displacement_max(steps):.3f} cm; slope body's mean"
              f" horizontal displacement (cm) at t = " + ", ".join(f"{t:.1f}: {100 * ux:.3f}" for t, _, ux, _ in hist))
    sb, ss = (json.load(open(os.path.join(d, "summary.json"))) for d in (base, sleep))
    print(f"  wall s {sb['wall_seconds']:.1f} -> {ss['wall_seconds']:.1f}; RVE particle-steps {sb['rve_particle_steps']:.4g}"
          f" -> {ss['rve_particle_steps']:.4g} ({ss['rve_particle_steps'] / sb['rve_particle_steps']:.4f} x, saved"
          f" {ss['rve_particle_steps_saved']:.3g}); point-updates asleep {ss['rve_slept_updates']} of {ss['rve_updates']}"
          f" ({ss['rve_slept_updates'] / ss['rve_updates']:.2%}), sleeps {ss['rve_sleeps']}")


def why(sleep):
    rve = sq.scene_of(sleep)["materials"][0]["rve"]
    tol = {k: float(rve.get(k, v)) for k, v in DEFAULTS.items()}
    print(f"sleep tests per output ({', '.join(f'{k} {v:g}' for k, v in tol.items())}): share of points passing,"
          " [median measure]; all three: may sleep")
    for k, (t, p) in sorted(outputs(sleep).items()):
        s = points_of(p)
        if "rve_strain_increment" not in s:
            continue
        tests = [s["rve_strain_increment"] <= tol["sleep_strain_increment"],
                 s["rve_unbalanced_force"] <= tol["sleep_unbalanced_force"],
                 s["rve_kinetic_ratio"] <= tol["sleep_kinetic_energy"]]
        meds = [np.nanmedian(s[f]) for f in ("rve_strain_increment", "rve_unbalanced_force", "rve_kinetic_ratio")]
        print(f"  t {t:5.3f}: strain {tests[0].mean():5.1%} [{meds[0]:.2g}]  unbalanced {tests[1].mean():5.1%} [{meds[1]:.2g}]"
              f"  kinetic {tests[2].mean():5.1%} [{meds[2]:.2g}]  all {np.logical_and.reduce(tests).mean():5.1%}"
              f"  asleep {np.mean(s['rve_asleep']):5.1%}")


def main():
    args = sys.argv[1:]
    if len(args) < 2:
        raise SystemExit(__doc__)
    option = lambda name, default: type(default)(args[args.index(name) + 1]) if name in args else default
    base, sleep = args[0], args[1]
    k = option("--output", sorted(set(outputs(base)) & set(outputs(sleep)))[-1])
    compare_output(base, sleep, k, option("--thickness", 0.0))
    if all(os.path.exists(os.path.join(d, f)) for d in (base, sleep) for f in ("checkpoint_final.h5", "summary.json")):
        compare_final(base, sleep)
    if "--why" in args:
        why(sleep)


if __name__ == "__main__":
    main()
