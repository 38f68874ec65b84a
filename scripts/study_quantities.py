"""Named quantity extractors of talus study (README "Studies" lists them with units).

Each extractor takes a run directory (and the study's settings) and returns (value, error):
error is the block-averaged standard error where the quantity is a time average, None where
it is a single value. scripts/study_report.py and scripts/study_extract.py use them.

RVE (talus rve: DIR/stress.csv), over the window [t0, t1] s (default: the run's second half),
split into `blocks` contiguous blocks; value = mean of the block means, error = their standard
deviation / sqrt(blocks) (blocks longer than the stress's correlation time make it honest):
  pressure        Pa  p = -tr(sigma)/3, contact + Reynolds
  mu              -   |sigma_dev| / p, |sigma_dev| = sqrt(s:s / 2) (= |sigma_xy| in a simple shear
                      with equal normal stresses; friction_angle.py's |s_xy|/p there)
  mu_peak         -   largest mu of one output row over the whole run
  coordination    -   contacts per particle
  porosity        -
  reynolds_ratio  -   |sigma_Reynolds| / |sigma_contact| (Frobenius norms)
  cost_per_strain s   CPU seconds per unit shear strain gamma = sqrt(2)|dev D| t
Collapse (talus run: the final checkpoint's points, the .pvtu outputs for the history):
  runout          -   (L_inf - L0) / L0, L_inf the front: the last column of h(x) at least
                      deposit_thickness thick (0: the last point), plus half a point spacing
  height_axis     -   H_inf / L0 at the symmetry wall (first column of h(x))
  height_max      -   highest h(x) / L0
  profile_l2      -   ||h - h_ref||_2 / ||h_ref||_2 over x (h = 0 beyond a deposit)
  time_to_rest    s   first output time after which the points' kinetic energy sum m v^2 / 2 stays
                      below 1 % of its peak (NaN: not at rest by the end of the run)
  front_travel    m   the front (as in runout) at the last output minus the front at the first: how
                      far a slope's toe moved (0 within a point spacing: it stands); a threshold on a
                      row of the first output's points is read half a spacing above it (between_rows)
  speed_end       m/s the largest point speed at the last output (a standing body is at rest)
  displacement_max m  the largest distance one material point moved from the first output to the
                      last (a standing slope only settles: mm; a failing one slides: cm)
Any run (talus study measures them per child process: wait4):
  wall_seconds s, cpu_seconds s (all ranks: mpirun's children included), particle_steps -
  (RVE particle-steps), peak_memory_bytes B (largest resident set of one process).
"""
import csv
import json
import math
import os
import re
import sys
import tomllib

import numpy as np

sys.path.insert(0, os.path.dirname(os.path.abspath(__file__)))
from friction_angle import s as stress_component  # noqa: E402
from collapse_runout import front_and_height  # noqa: E402

COMPONENTS = ("xx", "yy", "zz", "xy", "xz", "yz")


def read_rows(path):
    with open(path) as f:
        return list(csv.DictReader(f))


def scene_of(run_dir):
    with open(os.path.join(run_dir, "scene.toml"), "rb") as f:
        return tomllib.load(f)


def block_average(values, blocks):
    """Mean and standard error of the mean of `values` from `blocks` contiguous block means."""
    v = np.asarray(values, float)
    if len(v) < blocks:
        return (float(v.mean()) if len(v) else math.nan), math.nan
    means = np.array([b.mean() for b in np.array_split(v, blocks)])
    return float(means.mean()), float(means.std(ddof=1) / math.sqrt(blocks))


def stress_tensor(row, prefix=None):
    """3x3 stress of a row: total (prefix None), or the contact ("sc_") / Reynolds ("sr_") part."""
    t = np.zeros((3, 3))
    axes = "xyz"
    for a in range(3):
        for b in range(3):
            k = axes[a] + axes[b]
            k = k if k in COMPONENTS else k[::-1]
            t[a, b] = stress_component(row, axes[a], axes[b]) if prefix is None else float(row[prefix + k])
    return t


def mu_of(row):
    sig = stress_tensor(row)
    p = -np.trace(sig) / 3
    dev = sig + p * np.eye(3)
    return math.sqrt(0.5 * float(np.sum(dev * dev))) / p if p > 0 else math.nan


def window_rows(rows, window):
    t = [float(r["t"]) for r in rows]
    if not window:
        window = (0.5 * t[-1], t[-1])
    return [r for r, ti in zip(rows, t) if window[0] <= ti <= window[1] * (1 + 1e-12)]


def rve_quantity(name, run_dir, window, blocks, cpu_seconds):
    rows = read_rows(os.path.join(run_dir, "stress.csv"))
    w = window_rows(rows, window)
    if name == "mu_peak":
        return max(mu_of(r) for r in rows), None
    if name == "cost_per_strain":
        scene = scene_of(run_dir)
        G = np.array(scene["loading"]["velocity_gradient"], float)
        D = 0.5 * (G + G.T)
        rate = math.sqrt(2) * np.linalg.norm(D - np.trace(D) / 3 * np.eye(3))
        strain = rate * float(rows[-1]["t"])
        return (cpu_seconds / strain if strain > 0 else math.nan), None
    series = {
        "pressure": lambda r: float(r["pressure"]),
        "mu": mu_of,
        "coordination": lambda r: float(r["coordination"]),
        "porosity": lambda r: float(r["porosity"]),
        "reynolds_ratio": lambda r: np.linalg.norm(stress_tensor(r, "sr_")) / max(np.linalg.norm(stress_tensor(r, "sc_")), 1e-300),
    }[name]
    return block_average([series(r) for r in w], blocks)


# ---- collapse ----

def point_spacing(scene):
    g = scene["grid"]["spacing"]
    ppc = scene["bodies"][0].get("points_per_cell", 2)
    return float(g[0]) / ppc


def deposit_profile(x, cell):
    """h(x) of 2D points x: per column of width `cell` from x = 0, the highest point plus half a spacing.
    Points drift off their columns as they flow, so a column between two higher ones may hold none
    near the surface: it takes the lower neighbour's height (fills the gap, never moves the front)."""
    cols = np.floor(x[:, 0] / cell).astype(int)
    n = cols.max() + 1
    h = np.zeros(n)
    np.maximum.at(h, cols, x[:, 1] + 0.5 * cell)
    if n > 2:
        h[1:-1] = np.maximum(h[1:-1], np.minimum(h[:-2], h[2:]))
    centres = (np.arange(n) + 0.5) * cell
    return centres, h


def final_positions(run_dir):
    import h5py
    for name in ("checkpoint_final.h5",):
        f = os.path.join(run_dir, name)
        if os.path.exists(f):
            with h5py.File(f, "r") as h:
                return h["points/position"][:]
    raise FileNotFoundError(f"{run_dir}: no checkpoint_final.h5 (the run did not finish)")


def front_of(xc, h, cell, thickness):
    thick = np.nonzero(h >= thickness)[0] if thickness > 0 else np.nonzero(h > 0)[0]
    return (xc[thick[-1]] + 0.5 * cell) if len(thick) else math.nan


def between_rows(y_first, cell, thickness):
    """The deposit threshold moved off the points' rows: h(x) of a column is its top point's height
    plus half a spacing, so on a point lattice it takes the rows' values exactly, and a threshold on
    one of them (the 1 cm slope's foundation top, 5 cm) puts the front wherever a point of that row
    jiggles by a micron. A threshold within a quarter spacing of a row of the first output's points
    is raised by half a spacing, between that row and the next ("thicker than that row")."""
    if thickness <= 0:
        return thickness
    rows = np.unique(np.round((np.asarray(y_first) + 0.5 * cell) / cell, 6))
    k = thickness / cell
    on_row = rows[np.abs(rows - k) < 0.25]
    return (on_row[0] + 0.5) * cell if len(on_row) else thickness


def front_travel(x_first, x_last, cell, thickness):
    """How far the front (read as for runout, at a threshold off the point rows) moved between two outputs."""
    t = between_rows(x_first[:, 1], cell, thickness)
    fronts = [front_of(*deposit_profile(x, cell), cell, t) for x in (x_first, x_last)]
    return fronts[1] - fronts[0]


def read_vtu_points(path):
    """Points and point fields of a talus .vtu piece (raw appended binary, no compression)."""
    data = open(path, "rb").read()
    start = data.index(b"<AppendedData")
    base = data.index(b"_", start) + 1
    header = data[:start].decode("latin-1")
    htype = np.uint64 if 'header_type="UInt64"' in header else np.uint32
    out = {}
    for m in re.finditer(r"<DataArray([^>]*)>", header):
        attrs = dict(re.findall(r'(\w+)="([^"]*)"', m.group(1)))
        if "offset" not in attrs:
            continue
        off = base + int(attrs["offset"])
        nbytes = int(np.frombuffer(data, htype, 1, off)[0])
        dtype = {"Float64": np.float64, "Float32": np.float32, "Int32": np.int32, "Int64": np.int64,
                 "UInt8": np.uint8, "UInt32": np.uint32, "UInt64": np.uint64}[attrs["type"]]
        arr = np.frombuffer(data, dtype, nbytes // np.dtype(dtype).itemsize, off + np.dtype(htype).itemsize)
        comps = int(attrs.get("NumberOfComponents", 1))
        name = attrs.get("Name", "Points")
        out.setdefault(name, arr.reshape(-1, comps) if comps > 1 else arr)
    return out


def history(run_dir, with_ids=False):
    """(t, positions, velocities, masses) of every output of a talus run, from scene.pvd; with_ids:
    (t, positions, velocities, masses, point ids) (the pieces' order changes as points migrate)."""
    pvd = open(os.path.join(run_dir, "scene.pvd")).read()
    steps = []
    for t, f in re.findall(r'timestep="([^"]+)"[^>]*file="([^"]+)"', pvd):
        pvtu_path = os.path.join(run_dir, f)
        pieces = re.findall(r'<Piece\s+Source="([^"]+)"', open(pvtu_path).read())
        xs, vs, ms, ids = [], [], [], []
        for p in pieces:
            d = read_vtu_points(os.path.join(os.path.dirname(pvtu_path), p))
            xs.append(d["Points"])
            vs.append(d["velocity"])
            ms.append(d["mass"])
            ids.append(d["id"])
        step = (float(t), np.vstack(xs), np.vstack(vs), np.concatenate(ms))
        steps.append(step + (np.concatenate(ids),) if with_ids else step)
    return steps


def displacement_max(steps):
    """Largest distance one point moved between the first output and the last (matched by id)."""
    (_, x0, _, _, id0), (_, x1, _, _, id1) = steps[0], steps[-1]
    start = x0[np.argsort(id0)]
    end = x1[np.argsort(id1)]
    if not np.array_equal(np.sort(id0), np.sort(id1)):
        raise ValueError("the first and last outputs hold different points")
    return float(np.sqrt(((end - start) ** 2).sum(axis=1)).max())


def time_to_rest(steps):
    energy = [(t, 0.5 * float(np.sum(m * np.sum(v * v, axis=1)))) for t, _, v, m in steps]
    peak = max(e for _, e in energy)
    if peak == 0:
        return math.nan
    rest = math.nan
    for t, e in reversed(energy):
        if e >= 0.01 * peak:
            break
        rest = t
    return rest


def collapse_quantity(name, run_dir, L0, thickness, reference_profile):
    scene = scene_of(run_dir)
    cell = point_spacing(scene)
    x = final_positions(run_dir)
    xc, h = deposit_profile(x, cell)
    if name == "runout":
        return (front_of(xc, h, cell, thickness) - L0) / L0, None
    if name == "height_axis":
        return h[0] / L0, None
    if name == "height_max":
        return h.max() / L0, None
    if name == "profile_l2":
        if reference_profile is None:
            return math.nan, None
        rx, rh = reference_profile
        grid = np.linspace(0, max(rx.max(), xc.max()) + cell, 2000)
        a = np.interp(grid, xc, h, right=0.0)
        b = np.interp(grid, rx, rh, right=0.0)
        return float(np.sqrt(np.trapz((a - b) ** 2, grid) / np.trapz(b ** 2, grid))), None
    if name == "time_to_rest":
        return time_to_rest(history(run_dir)), None
    if name == "front_travel":
        steps = history(run_dir)
        return front_travel(steps[0][1], steps[-1][1], cell, thickness), None
    if name == "displacement_max":
        return displacement_max(history(run_dir, with_ids=True)), None
    if name == "speed_end":
        return float(np.sqrt(np.sum(history(run_dir)[-1][2] ** 2, axis=1)).max()), None
    raise KeyError(name)


def profile_of(run_dir):
    scene = scene_of(run_dir)
    return deposit_profile(final_positions(run_dir), point_spacing(scene))


# ---- costs ----

def costs(run_dir):
    """wall_seconds, cpu_seconds, peak_memory_bytes (summed over attempts: a resumed run counts both), exit,
    particle_steps."""
    c = {"wall_seconds": 0.0, "cpu_seconds": 0.0, "peak_memory_bytes": 0.0, "exit": None}
    path = os.path.join(run_dir, "study_cost.csv")
    if os.path.exists(path):
        for r in read_rows(path):
            c["wall_seconds"] += float(r["wall_seconds"])
            c["cpu_seconds"] += float(r["cpu_seconds"])
            c["peak_memory_bytes"] = max(c["peak_memory_bytes"], float(r["peak_rss_bytes"]))
            c["exit"] = int(r["exit"])
    path = os.path.join(run_dir, "summary.json")
    if not os.path.exists(path):
        c["particle_steps"] = math.nan
        return c
    summary = json.load(open(path))
    if "rve_particle_steps" in summary:
        c["particle_steps"] = float(summary["rve_particle_steps"] or 0)
    else:
        c["particle_steps"] = float(summary.get("particles", 0)) * float(summary.get("steps", 0))
    return c
