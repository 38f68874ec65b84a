#!/usr/bin/python3
"""The measurement behind RunCompare.CoupledRunsAgreeAcrossRankCountsAndRestartBitwise's bounds.

For each packing seed of the small coupled collapse (small_rve_collapse.toml), at the test's
fixed step: 1, 2 and 3 ranks, and one rank with gravity 1 ulp stronger and weaker. Prints the
stress differences (largest |a - b| over the field / largest |a|, as the test computes
them) at t = 0.04 s and at the end, and the same for the positions. Measured (seeds 3, 4, 5): 1 vs 2 and 1 vs 3 ranks 1.0e-7, 7.7e-8; 1.1e-6, 2.0e-6;
1.0e-7, 1.5e-3; gravity +-1 ulp 1.7e-4, 2.5e-7; 0.090, 0.084; 0.030, 2.5e-8. Gravity perturbs
every RVE (the rank count only those at the ranks' borders), so it is no yardstick for the rank
count: the test's bounds are set from the rank-count ensemble. Needs python3-h5py; about 15 runs
of ~20 CPU s.

  /usr/bin/python3 tests/mpm_parallel/rank_roundoff_ensemble.py build --seeds 3 4 5 --out /tmp/ens
"""
import argparse
import os
import subprocess
import sys

import h5py

HERE = os.path.dirname(os.path.abspath(__file__))
SCENE = os.path.join(HERE, "small_rve_collapse.toml")
DT = "2.4e-4"  # s: the CFL step is 2.5e-4 s or more all run (test_run_compare.cpp)
G_UP, G_DOWN = "-9.810000000000002", "-9.809999999999999"  # 9.81 + 1 ulp, - 1 ulp


def fields_by_id(run, checkpoint):
    """{field: {point id: values}} of the stress and the position in run/checkpoint."""
    with h5py.File(os.path.join(run, checkpoint), "r") as f:
        ids = f["points/id"][:]
        out = {k: f["points/" + k][:].reshape(len(ids), -1) for k in ("stress", "position")}
    return {k: {int(i): v for i, v in zip(ids, values)} for k, values in out.items()}


def relative_difference(a, b):
    diff = max(abs(x - y) for i in a for x, y in zip(a[i], b[i]))
    scale = max(abs(x) for s in a.values() for x in s)
    return diff / scale if scale > 0 else diff


def main():
    ap = argparse.ArgumentParser()
    ap.add_argument("build")
    ap.add_argument("--seeds", type=int, nargs="+", default=[3, 4, 5])
    ap.add_argument("--out", default="/tmp/talus_rank_roundoff_ensemble")
    a = ap.parse_args()
    talus = os.path.join(os.path.abspath(a.build), "talus")
    env = dict(os.environ, OMPI_ALLOW_RUN_AS_ROOT="1", OMPI_ALLOW_RUN_AS_ROOT_CONFIRM="1")
    os.makedirs(a.out, exist_ok=True)
    print("seed  checkpoint           field     1v2 ranks  1v3 ranks  g+1ulp    g-1ulp")
    for seed in a.seeds:
        packing = os.path.join(a.out, "packing_%d.h5" % seed)
        sets = ["--set", "materials.0.rve.packing.seed=%d" % seed]
        if not os.path.exists(packing):
            subprocess.run([talus, "prepare", SCENE, "--out", packing] + sets, env=env, check=True,
                           stdout=subprocess.DEVNULL)
        sets += ["--set", 'materials.0.rve.packing_file="%s"' % packing, "--set", "time.dt_max=" + DT]
        runs = {"np1": (1, []), "np2": (2, []), "np3": (3, []),
                "up": (1, ["--set", "mpm.gravity=[0.0, %s]" % G_UP]),
                "down": (1, ["--set", "mpm.gravity=[0.0, %s]" % G_DOWN])}
        stress = {}
        for name, (ranks, extra) in runs.items():
            out = os.path.join(a.out, "s%d_%s" % (seed, name))
            if os.path.exists(os.path.join(out, "checkpoint_final.h5")):  # an earlier call's (rerun with --overwrite)
                stress[name] = out
                continue
            cmd = ["mpiexec", "--allow-run-as-root", "--oversubscribe", "-n", str(ranks), talus, "run", SCENE,
                   "--out", out, "--overwrite"] + sets + extra
            subprocess.run(cmd, env=env, check=True, stdout=subprocess.DEVNULL, stderr=subprocess.DEVNULL)
            stress[name] = out
        for checkpoint in ("checkpoint_00001.h5", "checkpoint_final.h5"):  # t = 0.04 s and the end
            f = {name: fields_by_id(run, checkpoint) for name, run in stress.items()}
            for field in ("stress", "position"):
                d = {k: relative_difference(f["np1"][field], f[k][field]) for k in ("np2", "np3", "up", "down")}
                print("%4d  %-19s  %-8s  %9.3g  %9.3g  %8.3g  %8.3g" %
                      (seed, checkpoint, field, d["np2"], d["np3"], d["up"], d["down"]))
        sys.stdout.flush()


if __name__ == "__main__":
    main()
