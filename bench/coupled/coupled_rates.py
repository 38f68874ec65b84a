#!/usr/bin/python3
"""Coupled MPM x DEM rates of the default scene (issue 7 section 7, issue 11 section 2).

Runs cases/collapse/column_2d.toml (128 RVE points x 100 spheres) with each given
build, on 1 rank and then on 2 ranks (mpiexec, one run after the other, each in
its own --out directory), --repeat rounds of that, and prints from their summary.json:
the wall time, the RVE particle-steps in all and per wall second per rank (and per
CPU second of all ranks, measured here with getrusage), the shares of the wall time
outside the RVEs, inside the replicated grid's allreduce, waiting at the collective
points (for the slowest rank), in the rest of the grid step and in output, the RVE
imbalance (slowest rank's RVE wall seconds / the mean) and, with --set
parallel.rank_cpu=true, the compute imbalance (the same from each rank's CPU
seconds: not inflated by a loaded machine, but its clock reads shift where the
machine's preemptions are booked, so the shares are taken without it), the
speed-up over the first rank count of the same round, and the ratio to the 1.0e6
particle-steps per second of richefeu/mpmxdem on one core of this machine. A last
table gives the median [min-max] over the rounds.

  bench/coupled/coupled_rates.py build                   # the full 0.6 s scene (~2.5 min + ~1.5 min)
  bench/coupled/coupled_rates.py build --quick           # time.duration = 0.1 s (geostatic + early collapse)
  bench/coupled/coupled_rates.py build --quick --repeat 3  # three rounds: the spread on a shared machine
  bench/coupled/coupled_rates.py build-base build        # two builds side by side, run in turn
  bench/coupled/coupled_rates.py build --duration 0.3 --ranks 1
  bench/coupled/coupled_rates.py build --quick --set parallel.rank_cpu=true   # + each rank's CPU seconds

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


def measure(build, ranks, packing, out, duration, sets):
    talus = os.path.join(os.path.abspath(build), "talus")
    cmd = ["mpiexec", "--allow-run-as-root", "--oversubscribe", "-n", str(ranks), talus, "run", SCENE,
           "--out", out, "--overwrite", "--set", f"materials.0.rve.packing_file={packing}"]
    if duration is not None:
        cmd += ["--set", f"time.duration={duration}"]
    for kv in sets:
        cmd += ["--set", kv]
    print("  " + " ".join(cmd), flush=True)
    before = resource.getrusage(resource.RUSAGE_CHILDREN)
    run(cmd, out + ".log")
    after = resource.getrusage(resource.RUSAGE_CHILDREN)
    with open(os.path.join(out, "summary.json")) as f:
        s = json.load(f)
    # CPU seconds of every rank (start-up included): the figure that a shared, noisy machine repeats.
    s["cpu_seconds"] = (after.ru_utime - before.ru_utime) + (after.ru_stime - before.ru_stime)
    return s


def shares(s):
    """Fractions of the wall time (per rank: phase_seconds are means over ranks) and the RVE imbalance."""
    ph, wall = s.get("phase_seconds", {}), s["wall_seconds"]
    f = lambda k: ph.get(k, float("nan")) / wall if wall > 0 else float("nan")
    rve = ph.get("rve_stepping", 0)
    return {"outside": 1 - s["rve_time_fraction"], "allreduce": f("grid_allreduce"), "waiting": f("waiting"),
            "grid": f("grid"), "output": f("output"),
            "rve_imbalance": ph.get("rve_stepping_max", float("nan")) / rve if rve > 0 else float("nan"),
            "compute_imbalance": s.get("compute_imbalance", float("nan"))}


def spread(values):
    """median [min-max] of a list, as text."""
    v = sorted(values)
    med = v[len(v) // 2] if len(v) % 2 else 0.5 * (v[len(v) // 2 - 1] + v[len(v) // 2])
    return med, v[0], v[-1]


def main():
    ap = argparse.ArgumentParser(description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter)
    ap.add_argument("builds", nargs="+", help="build directories holding talus")
    ap.add_argument("--quick", action="store_true", help="time.duration = 0.1 s instead of the scene's 0.6 s")
    ap.add_argument("--duration", type=float, help="time.duration, s (overrides --quick)")
    ap.add_argument("--ranks", type=int, nargs="+", default=[1, 2], help="rank counts to run (default: 1 2)")
    ap.add_argument("--repeat", type=int, default=1, help="rounds; each round runs every build and rank count in turn")
    ap.add_argument("--set", action="append", default=[], metavar="KEY=VALUE",
                    help="scene override for every run (repeatable), e.g. parallel.rank_cpu=true")
    ap.add_argument("--work", default=os.path.join(ROOT, "out", "bench_coupled"), help="output root")
    args = ap.parse_args()
    duration = args.duration if args.duration is not None else (0.1 if args.quick else None)

    works, packings = [], []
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
        works.append(work)
        packings.append(packing)

    rows = []  # (round, build, ranks, summary, speed-up against the round's first rank count)
    for r in range(args.repeat):
        for b, build in enumerate(args.builds):
            wall = {}
            for n in args.ranks:
                s = measure(build, n, packings[b], os.path.join(works[b], f"round{r}_np{n}"), duration, args.set)
                wall[n] = s["wall_seconds"]
                rows.append((r, build, n, s, wall[n] and wall[args.ranks[0]] / wall[n]))

    print()
    head = ("round", "build", "ranks", "MPM steps", "sim time s", "wall s", "CPU s", "RVE particle-steps",
            "per wall s per rank", "x mpmxdem", "per CPU s", "outside RVEs", "grid allreduce", "waiting",
            "grid", "output", "RVE imbalance", "compute imbalance", f"speed-up vs {args.ranks[0]} rank")
    print("| " + " | ".join(head) + " |")
    print("|" + "---|" * len(head))
    for r, build, n, s, speedup in rows:
        rate = s["rve_particle_steps_per_second_per_rank"]
        sh = shares(s)
        print(f"| {r} | {build} | {n} | {s['steps']} | {s['simulated_time']:.3f} | {s['wall_seconds']:.1f} | "
              f"{s['cpu_seconds']:.1f} | {s['rve_particle_steps']:.3e} | {rate:.3e} | {rate / MPMXDEM_RATE:.2f} | "
              f"{s['rve_particle_steps'] / s['cpu_seconds']:.3e} | {100 * sh['outside']:.1f} % | "
              f"{100 * sh['allreduce']:.2f} % | {100 * sh['waiting']:.1f} % | {100 * sh['grid']:.1f} % | "
              f"{100 * sh['output']:.1f} % | {sh['rve_imbalance']:.3f} | {sh['compute_imbalance']:.3f} | {speedup:.2f}x |")

    print()
    print("Median [min-max] over the rounds:")
    print()
    head = ("build", "ranks", "per CPU s", "outside RVEs %", "grid allreduce %", "waiting %", "RVE imbalance",
            "compute imbalance", "speed-up")
    print("| " + " | ".join(head) + " |")
    print("|" + "---|" * len(head))
    for build in args.builds:
        for n in args.ranks:
            mine = [(s, sp) for _, b, k, s, sp in rows if b == build and k == n]
            cols = [spread([s["rve_particle_steps"] / s["cpu_seconds"] for s, _ in mine])]
            cols += [spread([100 * shares(s)[k] for s, _ in mine]) for k in ("outside", "allreduce", "waiting")]
            cols += [spread([shares(s)[k] for s, _ in mine]) for k in ("rve_imbalance", "compute_imbalance")]
            cols += [spread([sp for _, sp in mine])]
            fmt = ["{:.3e}", "{:.1f}", "{:.2f}", "{:.1f}", "{:.3f}", "{:.3f}", "{:.2f}"]
            text = [f"{f.format(m)} [{f.format(lo)}-{f.format(hi)}]" for f, (m, lo, hi) in zip(fmt, cols)]
            print(f"| {build} | {n} | " + " | ".join(text) + " |")


if __name__ == "__main__":
    main()
