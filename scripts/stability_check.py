#!/usr/bin/python3
"""Checks the outputs of scripts/stability_suite.sh (issue 6 §3) and prints a
PASS/FAIL table with figures. Exit status 1 if any check fails.
   stability_check.py OUT_DIR CASE..."""
import csv, json, math, sys
import h5py

RHO = 2650.0  # kg/m³, the seed scenes' solid density


def rows(path):
    with open(path) as f:
        return [{k: float(v) for k, v in r.items()} for r in csv.DictReader(f)]


def state(path):
    """Particle count, whether every particle is finite and inside the box, the lattice."""
    with h5py.File(path, "r") as h:
        g = h["rve"] if "rve" in h else h
        x, L = g["particles/x"][()], g["L"][()]
        fields = [g["particles/" + k][()] for k in ("x", "v", "omega")]
    finite = all(math.isfinite(v) for a in fields for v in a.ravel())
    inside = all(abs(p[a]) <= 0.5 * L[a][a] for p in x for a in range(3))  # [-L/2, L/2): the face within round-off
    return len(x), finite, inside, L


def windows(values, n=4):
    """Means of n successive windows and their standard errors from the rows (batch means)."""
    k = len(values) // n
    out = []
    for w in range(n):
        v = values[w * k:(w + 1) * k]
        m = sum(v) / k
        var = sum((x - m) ** 2 for x in v) / (k - 1)
        out.append((m, math.sqrt(var / k)))
    return out


def stationary(values):
    """Consecutive windows within 4 combined standard errors (6e-5 false alarm for Gaussian batch means)."""
    w = windows(values)
    worst = max(abs(w[i][0] - w[i - 1][0]) / max(math.hypot(w[i][1], w[i - 1][1]), 1e-300) for i in range(1, len(w)))
    return worst < 4.0, worst, w


class Case:
    def __init__(self, out, name):
        self.dir, self.name, self.checks, self.figures = f"{out}/{name}", name, [], []
        self.exit = int(open(f"{out}/{name}.exit").read())

    def check(self, ok, what):
        self.checks.append((bool(ok), what))

    def common(self, count, gamma_of=None, steady_from=None, d=0.2, rate=None):
        """gamma_of(t): the imposed shear strain; rate: the shear rate of the steady state, 1/s."""
        """Count, box, finiteness, lattice history; steady-state window means when steady_from is given."""
        r = rows(f"{self.dir}/stress.csv")
        self.check(all(x["particles"] == count for x in r), f"{count} particles in every row")
        self.check(all(math.isfinite(v) for x in r for v in x.values()), "no NaN/inf in stress.csv")
        self.check(all(0 < x["porosity"] < 1 for x in r), "porosity in (0, 1)")
        n, finite, inside, L = state(f"{self.dir}/checkpoint.h5")
        self.check(n == count and finite and inside, "checkpoint: count, finite, every particle inside the box")
        if gamma_of is not None:
            g = gamma_of(r[-1]["t"])
            gamma = L[0][2] / L[2][2]
            self.check(abs(gamma - g) < 1e-9 * max(1.0, abs(g)), "Lxz/Lzz = γ (history kept)")
            self.figures.append(f"γ={gamma:.6g}")
        if steady_from is not None:
            steady = [x for x in r if gamma_of(x["t"]) > steady_from]
            for col in ("pressure", "sc_xz"):
                ok, worst, w = stationary([x[col] for x in steady])
                self.check(ok, f"{col} stationary over 4 windows")
                self.figures.append(f"{col} " + "/".join(f"{m:.4g}" for m, _ in w) + f" (max {worst:.1f} SE)")
            p = sum(x["pressure"] for x in steady) / len(steady)
            self.figures.append(f"I={abs(rate) * d * math.sqrt(RHO / p):.3g}")
        return r

    def summary(self):
        return json.load(open(f"{self.dir}/summary.json"))

    def energy(self, tol=1e-3):
        """Ledger closure: residual against the largest term (Verlet's O(dt²) error)."""
        e = self.summary()["energy"]
        scale = max(abs(e[k]) for k in ("imposed_work", "kinetic_change", "stored_change", "friction", "dashpot", "damping"))
        rel = abs(e["residual"]) / scale
        self.check(rel < tol, f"energy residual < {tol:g} of the largest term")
        self.figures.append(f"residual/scale={rel:.2g}")


def shear(c, count, gamma, steady, rate, tol=1e-3):
    c.check(c.exit == 0, "exit 0")
    if c.exit == 0:
        c.common(count, gamma, steady, rate=rate)
        c.energy(tol)


def reversal(c):
    """The trace of σ_R is −2K/V (peculiar kinetic energy), which does not care about the sense of
    the shear: with c kept it is continuous across the reversal; a kick (lab velocity kept,
    c → c + 2 G x) would add −(1/V) Σ m (2 γ̇ z)² ≈ −ρ(1−n)(2 γ̇)² Lzz²/12 at once.
    (σ_R,xz itself turns with the flow within a row of Δγ = 0.2: not a continuity test.)"""
    c.check(c.exit == 0, "both runs exit 0")
    fwd, both = rows(f"{c.dir}/stress_forward.csv"), rows(f"{c.dir}/stress.csv")
    after = both[len(fwd):]
    tr = lambda x: x["sr_xx"] + x["sr_yy"] + x["sr_zz"]
    steady = fwd[len(fwd) // 2:]
    step = max(abs(tr(steady[i]) - tr(steady[i - 1])) for i in range(1, len(steady)))
    jump = abs(tr(after[0]) - tr(fwd[-1]))
    kick = RHO * (1 - fwd[-1]["porosity"]) * (2 * 10.0) ** 2 * fwd[-1]["Lzz"] ** 2 / 12
    # Rows average Δγ = 0.2, so the first reversed row holds the packing's physical response too
    # (the per-step continuity is the quick test's); what must not be there is the kick: 5 % of it.
    c.check(jump < 0.05 * kick, "tr σ_R across the reversal: no velocity kick (< 5 % of one)")
    c.check(after[-1]["sc_xz"] < 0 < fwd[-1]["sc_xz"], "contact shear stress turned with the flow")
    c.figures.append(f"|Δ tr σ_R| {jump:.4g} Pa, largest steady step {step:.4g} Pa, a kick {kick:.3g} Pa")


def stopped(c, phrase):
    log = open(f"{c.dir}.log").read()
    c.check(c.exit == 3, "exit 3")
    c.check(phrase in log, f"message names '{phrase}'")
    n, finite, inside, L = state(f"{c.dir}/checkpoint.h5")
    c.check(finite and inside, "checkpoint of the last good state: finite, inside the box")
    c.figures.append(f"L=({L[0][0]:.4g},{L[1][1]:.4g},{L[2][2]:.4g})")
    return L


def main():
    out, names = sys.argv[1], sys.argv[2:]
    failed = False
    print(f"{'case':18} {'result':6} figures / failed checks")
    for name in names:
        c = Case(out, name)
        try:
            if name.startswith("shear_864_g1e"):  # γ = 10 at 10 1/s, then 20 1/s (restart)
                # The restart continues from the first run's last step (t1 = 3333 dt, just short of 1 s).
                t1 = max(x["t"] for x in rows(f"{c.dir}/stress.csv") if x["t"] <= 1.0 + 1e-9)
                # dt = 3e-4 s is twice the γ = 100 case's step: Verlet's O(dt²) residual, 2.1e-4 there,
                # is ~1e-3 here and grows with the strain (1000 against 100).
                shear(c, 864, lambda t: 10.0 * t if t <= t1 else 10.0 * t1 + 20.0 * (t - t1), 100.0, 20.0, tol=5e-3)
            elif name.startswith("shear_500_g1"):  # the loose packing from rest cools to a contactless flow (design.md)
                c.check(c.exit == 0, "exit 0")
                r = c.common(500, lambda t: 20.0 * t)
                w = windows([x["pressure"] for x in r if 20.0 * x["t"] > 20.0])
                c.check(all(w[i][0] <= w[i - 1][0] for i in range(1, 4)) and w[3][0] < 1e-2 * w[0][0],
                        "pressure decays window by window (no steady collisional state, no blow-up)")
                c.figures.append("pressure " + "/".join(f"{m:.3g}" for m, _ in w) + f"; contacts at end {r[-1]['contacts']:.0f}")
                c.energy()
            elif name.startswith("shear_"):
                count = int(name.split("_")[1])
                rate = 20.0 if count == 500 else 10.0
                shear(c, count, lambda t: rate * t, 20.0 if name.endswith("g100") else 1000.0, rate)
            elif name.startswith("dense_1372"):
                c.check(c.exit == 0, "exit 0")
                c.common(1372, lambda t: 0.5 * t, 2.0, rate=0.5)
                # At the largest accepted step the seed's start (layers meeting the sliding images)
                # makes impacts deeper than the start-up overlap the critical step is computed at:
                # Verlet closes the ledger only to ~4e-3 there, and converges with the step
                # (quick test: 929, 996, 176, 70 J of 3.4e5 J at crit, /4, /16, /32).
                c.energy(1e-2 if name == "dense_1372" else 1e-3)
            elif name == "polydisperse_3":
                c.check(c.exit == 0, "exit 0")
                c.common(600, lambda t: 2.0 * t, 20.0, d=0.2, rate=2.0)  # still rising at γ = 10-12
                c.energy()
            elif name == "reversal_864":
                reversal(c)
            elif name == "high_rate_guard":
                log = open(f"{c.dir}.log").read()
                c.check(c.exit == 3, "exit 3")
                c.check(any(p in log for p in ("overlap of particles", "relative to the imposed flow", "became unstable")),
                        "a guard's message")
                n, finite, inside, _ = state(f"{c.dir}/checkpoint.h5")
                c.check(n == 864 and finite and inside, "checkpoint whole")
            elif name == "thin_box":
                L = stopped(c, "too thin along z")
                c.check(L[2][2] >= 0.44, "kept state valid (Lzz >= 2 r_c)")
        except Exception as e:  # a missing or unreadable output is a failure, not a crash
            c.check(False, f"outputs unreadable: {e}")
        bad = [w for ok, w in c.checks if not ok]
        failed |= bool(bad)
        print(f"{name:18} {'FAIL' if bad else 'PASS':6} {'; '.join(c.figures)}" + (f"  FAILED: {'; '.join(bad)}" if bad else ""))
    sys.exit(1 if failed else 0)


main()
