#!/usr/bin/python3
"""Plots talus rve stress.csv files in the layout of the paper's Figs. 8, 9, 13 and 14.

Usage: scripts/plot_rve_stress.py OUT.png DIR [DIR ...]
One DIR: contact-stress diagonal and off-diagonal components, Reynolds-stress diagonal
(Figs. 8a, 8b, 9). Several DIRs: pressure and sigma_xz of each (Figs. 13, 14).
"""
import csv
import os
import sys

import matplotlib

matplotlib.use("Agg")
import matplotlib.pyplot as plt  # noqa: E402


def read(directory):
    with open(os.path.join(directory, "stress.csv")) as f:
        rows = list(csv.DictReader(f))
    return {k: [float(r[k]) for r in rows] for k in rows[0]}


def main():
    if len(sys.argv) < 3:
        sys.exit(__doc__)
    out, dirs = sys.argv[1], sys.argv[2:]
    if len(dirs) == 1:
        d = read(dirs[0])
        fig, ax = plt.subplots(1, 3, figsize=(15, 4))
        for c in ("xx", "yy", "zz"):
            ax[0].plot(d["t"], d["sc_" + c], label=r"$\sigma^c_{%s}$" % c)
            ax[2].plot(d["t"], d["sr_" + c], label=r"$\sigma^R_{%s}$" % c)
        for c in ("xy", "xz", "yz", "yx", "zx", "zy"):
            ax[1].plot(d["t"], d["sc_" + c], label=r"$\sigma^c_{%s}$" % c)
        titles = ("contact stress, diagonal (Fig. 8a)", "contact stress, off-diagonal (Fig. 8b)",
                  "Reynolds stress, diagonal (Fig. 9)")
    else:
        fig, ax = plt.subplots(1, 2, figsize=(11, 4))
        for directory in dirs:
            d = read(directory)
            name = os.path.basename(os.path.normpath(directory))
            p = [-(a + b + c + e + f + g) / 3 for a, b, c, e, f, g in
                 zip(d["sc_xx"], d["sc_yy"], d["sc_zz"], d["sr_xx"], d["sr_yy"], d["sr_zz"])]
            ax[0].plot(d["t"], p, label=name)
            ax[1].plot(d["t"], [a + b for a, b in zip(d["sc_xz"], d["sr_xz"])], label=name)
        titles = ("pressure p = -tr(σ)/3 (Fig. 13)", r"$\sigma_{xz}$ (Fig. 14)")
    for a, title in zip(ax, titles):
        a.set_title(title)
        a.set_xlabel("t (s)")
        a.set_ylabel("Pa")
        a.grid(alpha=0.3)
        a.legend(fontsize=8)
    fig.tight_layout()
    fig.savefig(out, dpi=110)
    print("wrote", out)


if __name__ == "__main__":
    main()
