#!/usr/bin/python3
"""Coupled MPM x DEM rates of the default scene (issue 7, section 7 "Speed").

Runs cases/collapse/column_2d.toml (128 RVE points x 100 spheres) with each given
build, on 1 rank and then on 2 ranks (mpiexec, one run after the other, each in
its own --out directory), and prints from their summary.json: the wall time, the
RVE particle-steps in all and per wall second per rank (and per CPU second of all
ranks, measured here with getrusage), the time fraction outside
the RVEs, the 1-rank / 2-rank speed-up and the ratio to the 1.0e6 particle-steps
per second of richefeu/mpmxdem on one core of this machine.

  bench/coupled/coupled_rates.py build                   # the full 0.6 s scene (~2.5 min + ~1.5 min)
  bench/coupled/coupled_rates.py build --quick           # time.duration = 0.1 s (geostatic + early collapse)
  bench/coupled/coupled_rates.py build-base build        # two builds side by side, run in turn
  bench/coupled/coupled_rates.py build --duration 0.3 --ranks 1

Each build prepares its own packing first (`talus prepare`, outside the timed
runs: a change of round-off in dem/ changes the packing too). The machine is
shared: the wall-clock figures are only as quiet as the machine; compare builds
from one invocation.
"""
import argparse
import json
import os
import resource
import subprocess
import sys

MPMXDEM_RATE = 1.0e6  # RVE particle-steps per wall second on one core (richefeu/mpmxdem, measured here)
ROOT = os.path.dirname(os.path.dirname(os.path.dirname(os.path.abspath(__file__))))
SCENE = os.path.join(ROOT, "cases", "collapse", "column_2d.toml")


def run(cmd, log):
    with open(log, "w") as f:
        done = subprocess.run(cmd, stdout=f, stderr=subprocess.STDOUT)
    if done.returncode != 0:
        sys.exit(f"coupled_rates: {' '.join(cmd)} failed ({done.returncode}); see {log}")


def measure(build, ranks, packing, out, duration):
    talus = os.path.join(os.path.abspath(build), "talus")
    cmd = ["mpiexec", "--allow-run-as-root", "--oversubscribe", "-n", str(ranks), talus, "run", SCENE,
           "--out", out, "--overwrite", "--set", f"materials.0.rve.packing_file={packing}"]
    if duration is not None:
        cmd += ["--set", f"time.duration={duration}"]
    print("  " + " ".join(cmd), flush=True)
    before = resource.getrusage(resource.RUSAGE_CHILDREN)
    run(cmd, out + ".log")
    after = resource.getrusage(resource.RUSAGE_CHILDREN)
    with open(os.path.join(out, "summary.json")) as f:
        s = json.load(f)
    # CPU seconds of every rank (start-up included): the figure that a shared, noisy machine repeats.
    s["cpu_seconds"] = (after.ru_utime - before.ru_utime) + (after.ru_stime - before.ru_stime)
    return s


def main():
    ap = argparse.ArgumentParser(description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter)
    ap.add_argument("builds", nargs="+", help="build directories holding talus")
    ap.add_argument("--quick", action="store_true", help="time.duration = 0.1 s instead of the scene's 0.6 s")
    ap.add_argument("--duration", type=float, help="time.duration, s (overrides --quick)")
    ap.add_argument("--ranks", type=int, nargs="+", default=[1, 2], help="rank counts to run (default: 1 2)")
    ap.add_argument("--work", default=os.path.join(ROOT, "out", "bench_coupled"), help="output root")
    args = ap.parse_args()
    duration = args.duration if args.duration is not None else (0.1 if args.quick else None)

    rows = []
    for b, build in enumerate(args.builds):
        talus = os.path.join(os.path.abspath(build), "talus")
        if not os.access(talus, os.X_OK):
            sys.exit(f"coupled_rates: {talus} not built")
        work = os.path.join(os.path.abspath(args.work), f"{b}_{os.path.basename(os.path.abspath(build))}")
        os.makedirs(work, exist_ok=True)
        packing = os.path.join(work, "packing_sand.h5")
        print(f"== {build}: preparing the packing", flush=True)
        if os.path.exists(packing):
            os.remove(packing)
        run([talus, "prepare", SCENE, "--out", packing], os.path.join(work, "prepare.log"))
        wall = {}
        for n in args.ranks:
            s = measure(build, n, packing, os.path.join(work, f"np{n}"), duration)
            wall[n] = s["wall_seconds"]
            rows.append((build, n, s, wall[n] and wall[args.ranks[0]] / wall[n]))

    print()
    head = ("build", "ranks", "MPM steps", "sim time s", "wall s", "CPU s", "RVE particle-steps",
            "per wall s per rank", "x mpmxdem", "per CPU s", "outside RVEs", f"speed-up vs {args.ranks[0]} rank")
    print("| " + " | ".join(head) + " |")
    print("|" + "---|" * len(head))
    for build, n, s, speedup in rows:
        rate = s["rve_particle_steps_per_second_per_rank"]
        print(f"| {build} | {n} | {s['steps']} | {s['simulated_time']:.3f} | {s['wall_seconds']:.1f} | "
              f"{s['cpu_seconds']:.1f} | {s['rve_particle_steps']:.3e} | {rate:.3e} | {rate / MPMXDEM_RATE:.2f} | "
              f"{s['rve_particle_steps'] / s['cpu_seconds']:.3e} | {100 * (1 - s['rve_time_fraction']):.1f} % | "
              f"{speedup:.2f}x |")


if __name__ == "__main__":
    main()
