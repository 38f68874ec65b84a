#!/usr/bin/python3
"""Final deposits of several finished 2D column collapses on one plot (h/L0 against x/L0).

Usage: scripts/study_profiles.py OUT.png RUN_DIR[=LABEL] ...
Each run's h(x) is study_quantities.profile_of (the top envelope per column of one point
spacing); L0, H0 from the first run's first body; the published scaling of study_extract.py.
"""
import os
import sys

sys.path.insert(0, os.path.dirname(os.path.abspath(__file__)))
import study_extract  # noqa: E402
import study_quantities as sq  # noqa: E402


def main():
    if len(sys.argv) < 3 or not sys.argv[1].endswith(".png"):
        raise SystemExit("usage: scripts/study_profiles.py OUT.png RUN_DIR[=LABEL] ...")
    runs = [a.split("=", 1) if "=" in a else (a, os.path.basename(os.path.normpath(a))) for a in sys.argv[2:]]
    body = sq.scene_of(runs[0][0])["bodies"][0]
    L0, H0 = body["max"][0] - body["min"][0], body["max"][1] - body["min"][1]
    a = H0 / L0
    pr, ph = study_extract.published(a)

    import matplotlib
    matplotlib.use("Agg")
    import matplotlib.pyplot as plt
    fig, ax = plt.subplots(figsize=(9, 4))
    for run, label in runs:
        xc, h = sq.profile_of(run)
        ax.step(xc / L0, h / L0, where="mid", label=label, lw=1.2)
    ax.plot([0, 1, 1], [a, a, 0], ":", color="gray", label=f"initial column (a = {a:.3g})")
    ax.axvline(1 + pr, color="tab:red", ls="--", lw=0.8, label=f"published run-out 1 + {pr:.2g}")
    ax.axhline(ph, color="tab:green", ls="--", lw=0.8, label=f"published H_inf/L0 = {ph:.2g}")
    ax.set_xlabel("x / L0")
    ax.set_ylabel("h / L0")
    ax.set_title("final deposits h(x) (top envelope per point spacing)")
    ax.legend(fontsize=7, ncol=2)
    fig.tight_layout()
    fig.savefig(sys.argv[1], dpi=110)
    print(f"wrote {sys.argv[1]} ({len(runs)} runs)")


if __name__ == "__main__":
    main()
