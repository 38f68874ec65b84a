#!/usr/bin/python3
"""A finished study's quantities along one-at-a-time lines: value +- error bar against each line's
swept key (log axis), one row of panels per line, one column per quantity; and the Markdown table
of every configuration (mean over its repeats +- their standard error, CPU s, error against the
reference) on stdout.

Usage: scripts/study_lines.py DIR OUT.png --line KEY=c000,c001,... [--line KEY=...]
                              [--quantities mu,pressure,...]
  DIR   a study directory after scripts/study_report.py (reads its study.json)
  KEY   the swept key the line's configurations differ in (its values are the x axis)
The reference configuration's value is drawn as a dashed line with its error band on every panel.
"""
import json
import math
import os
import sys


def parse(argv):
    if len(argv) < 3 or not argv[1].endswith(".png"):
        raise SystemExit(__doc__)
    out = {"dir": argv[0], "png": argv[1], "lines": [], "quantities": None}
    rest = argv[2:]
    while rest:
        flag, value = rest[0], rest[1] if len(rest) > 1 else None
        if value is None or flag not in ("--line", "--quantities"):
            raise SystemExit(__doc__)
        if flag == "--line":
            key, _, configs = value.partition("=")
            out["lines"].append((key, configs.split(",")))
        else:
            out["quantities"] = value.split(",")
        rest = rest[2:]
    if not out["lines"]:
        raise SystemExit(__doc__)
    return out


def number(text):
    return float(str(text).strip("[]").split(",")[0])


def table(summary, quantities):
    """Markdown: one row per configuration, its settings, each quantity value +- bar, CPU s, errors."""
    configs = summary["configurations"]
    ref = next(c for c in configs if c["reference"])
    keys = summary["keys"]
    short = [k.split(".")[-1] for k in keys]
    head = ["config"] + short + quantities + ["CPU s"] + [f"{q} error" for q in quantities]
    lines = ["| " + " | ".join(head) + " |", "|" + "---|" * len(head)]
    for c in configs:
        row = [c["configuration"] + (" (reference)" if c["reference"] else "")]
        row += [str(c["values"][k]) for k in keys]
        for q in quantities:
            v, b = c[q]["value"], c[q]["error_bar"]
            row.append(f"{v:.4g} ± {b:.2g}" if b is not None and math.isfinite(b) else f"{v:.4g}")
        row.append(f"{c['cpu_seconds']:.1f}")
        for q in quantities:
            r = ref[q]["value"]
            row.append("–" if c["reference"] else f"{100 * (c[q]['value'] - r) / abs(r):+.1f} %")
        lines.append("| " + " | ".join(row) + " |")
    return "\n".join(lines)


def main():
    a = parse(sys.argv[1:])
    summary = json.load(open(os.path.join(a["dir"], "study.json")))
    quantities = a["quantities"] or list(summary["quantities"])
    by_id = {c["configuration"]: c for c in summary["configurations"]}
    ref = next(c for c in summary["configurations"] if c["reference"])
    print(table(summary, quantities))

    import matplotlib
    matplotlib.use("Agg")
    import matplotlib.pyplot as plt
    import matplotlib.ticker
    rows, cols = len(a["lines"]), len(quantities)
    fig, axes = plt.subplots(rows, cols, figsize=(3.2 * cols, 2.6 * rows), squeeze=False)
    for i, (key, ids) in enumerate(a["lines"]):
        missing = [c for c in ids if c not in by_id]
        if missing:
            raise SystemExit(f"study_lines: {', '.join(missing)}: no such configuration in {a['dir']}/study.json")
        x = [number(by_id[c]["values"][key]) for c in ids]
        for j, q in enumerate(quantities):
            ax = axes[i][j]
            y = [by_id[c][q]["value"] for c in ids]
            bar = [by_id[c][q]["error_bar"] or 0.0 for c in ids]
            ax.errorbar(x, y, yerr=bar, fmt="o-", capsize=3, ms=4)
            for xi, yi, c in zip(x, y, ids):
                ax.annotate(c, (xi, yi), textcoords="offset points", xytext=(3, 3), fontsize=6)
            r, rb = ref[q]["value"], ref[q]["error_bar"] or 0.0
            ax.axhline(r, ls="--", color="gray", lw=0.8)
            ax.axhspan(r - rb, r + rb, color="gray", alpha=0.15, lw=0)
            ax.set_xscale("log")
            ax.set_xticks(sorted(set(x)), [f"{v:.3g}" for v in sorted(set(x))])  # the swept values, no minor labels
            ax.xaxis.set_minor_formatter(matplotlib.ticker.NullFormatter())
            ax.set_xlabel(key.split(".")[-1], fontsize=8)
            ax.set_ylabel(f"{q} [{summary['quantities'][q]['unit']}]", fontsize=8)
            ax.tick_params(labelsize=7)
    fig.suptitle(f"{os.path.basename(summary['study_file'])}: mean of the repeats ± their standard error; "
                 f"dashed: the reference ({ref['configuration']})", fontsize=9)
    fig.tight_layout()
    fig.savefig(a["png"], dpi=110)
    print(f"study_lines: wrote {a['png']}", file=sys.stderr)


if __name__ == "__main__":
    main()
