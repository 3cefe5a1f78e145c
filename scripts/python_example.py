#!/usr/bin/python3
"""The worked example of docs/python.md: its numbers (printed, as JSON) and its
figures (docs/figures/python_*.png).

  PYTHONPATH=build/python scripts/python_example.py [--out docs/figures]

1. A PCE of a user's vectorised model (the borehole function), its Shapley
   effects, and what Monte Carlo pick-freeze (SALib-style) costs for the same.
2. A shaper redesigned for a wider payload box, against the paper's robust
   shaper, in a few flights."""
import argparse
import json
import math
import os
import time

import matplotlib

matplotlib.use("Agg")
import matplotlib.pyplot as plt  # noqa: E402
import numpy as np  # noqa: E402

import gsashape  # noqa: E402

# The borehole function (Harper & Gupta 1983; the usual UQ benchmark): water
# flow [m^3/yr] through a borehole, eight inputs with their usual laws.
BOREHOLE = {
    "rw": gsashape.Normal(0.10, 0.0161812),     # borehole radius [m]
    "r": gsashape.Lognormal(7.71, 1.0056),      # radius of influence [m]
    "Tu": gsashape.Uniform(63070, 115600),      # upper aquifer transmissivity [m^2/yr]
    "Hu": gsashape.Uniform(990, 1110),          # upper potentiometric head [m]
    "Tl": gsashape.Uniform(63.1, 116),          # lower aquifer transmissivity [m^2/yr]
    "Hl": gsashape.Uniform(700, 820),           # lower potentiometric head [m]
    "L": gsashape.Uniform(1120, 1680),          # borehole length [m]
    "Kw": gsashape.Uniform(9855, 12045),        # hydraulic conductivity [m/yr]
}


def borehole(X):
    rw, r, Tu, Hu, Tl, Hl, L, Kw = X.T
    log_ratio = np.log(r / rw)
    return 2 * np.pi * Tu * (Hu - Hl) / (
        log_ratio * (1 + 2 * L * Tu / (log_ratio * rw ** 2 * Kw) + Tu / Tl))


def surrogate_part(out):
    names = list(BOREHOLE)
    # The reference: a large sparse PCE at a fixed degree (its LOO error says how
    # good it is); the hyperbolic q = 0.75 keeps the candidate terms few.
    ref = gsashape.pce(borehole, BOREHOLE, design="sobol", samples=4096, method="lars",
                       degree=7, qnorm=0.75, seed=1)
    pce_rows, mc_rows = [], []
    for n in (32, 64, 128, 256, 512, 1024):
        p = gsashape.pce(borehole, BOREHOLE, design="sobol", samples=n, method="lars",
                         qnorm=0.75, seed=2)
        err = max(abs(p.shapley[k] - ref.shapley[k]) for k in names)
        pce_rows.append({"runs": n, "max_shapley_error": err, "loo_error": p.loo_error,
                         "degree": p.degree, "terms": p.terms})
    for base in (8, 32, 128, 512):
        start = time.perf_counter()
        m = gsashape.mc(borehole, BOREHOLE, samples=base, seed=3, design="sobol")
        seconds = time.perf_counter() - start
        o = m["y"]
        err = max(abs(o.shapley[k] - ref.shapley[k]) for k in names)
        half = max((hi - lo) / 2 for lo, hi in o.shapley_ci.values())
        mc_rows.append({"base_samples": base, "runs": m.model_runs, "max_shapley_error": err,
                        "max_ci_half_width": half, "seconds": seconds})
    out["reference"] = {"runs": 4096, "loo_error": ref.loo_error, "degree": ref.degree,
                        "mean": ref.mean, "std": ref.std, "shapley": ref.shapley,
                        "sobol_first": ref.sobol_first, "sobol_total": ref.sobol_total}
    out["pce"] = pce_rows
    out["mc"] = mc_rows
    return ref, pce_rows, mc_rows


def plot_surrogate(ref, pce_rows, mc_rows, directory):
    fig, (a, b) = plt.subplots(1, 2, figsize=(10, 3.8))
    a.loglog([r["runs"] for r in pce_rows], [r["max_shapley_error"] for r in pce_rows], "o-",
             label="PCE (LARS, Sobol' design): exact Shapley of the surrogate")
    a.loglog([r["runs"] for r in mc_rows], [r["max_shapley_error"] for r in mc_rows], "s-",
             label="Monte Carlo pick-freeze, N 2^d runs")
    a.loglog([r["runs"] for r in mc_rows], [r["max_ci_half_width"] for r in mc_rows], "s:",
             color="C1", label="Monte Carlo: its 95% CI half-width")
    a.set_xlabel("model runs")
    a.set_ylabel("max |Shapley error| over the 8 inputs")
    a.set_title("Borehole: Shapley effects, error vs cost")
    a.legend(fontsize=7)
    a.grid(True, which="both", alpha=0.3)
    names = list(ref.shapley)
    x = np.arange(len(names))
    b.bar(x - 0.2, [ref.sobol_first[k] for k in names], 0.2, label="Sobol first")
    b.bar(x, [ref.shapley[k] for k in names], 0.2, label="Shapley")
    b.bar(x + 0.2, [ref.sobol_total[k] for k in names], 0.2, label="Sobol total")
    b.set_xticks(x, names)
    b.set_title("Borehole indices from the PCE (4096 runs)")
    b.legend(fontsize=8)
    fig.tight_layout()
    fig.savefig(os.path.join(directory, "python_borehole_shapley.png"), dpi=110)
    plt.close(fig)


def shaper_part(out):
    box = {"mass": (0.5, 2.0), "length": (0.5, 3.0)}  # a wider payload range than the paper's
    modes = gsashape.identify()  # the nominal flight's alpha and beta modes
    robust = gsashape.zvd(modes.modes)
    start = time.perf_counter()
    d = gsashape.design(mass=box["mass"], length=box["length"], impulses=9, max_evaluations=30,
                        random_starts=0, start="robust", check="none", comparison=False)
    seconds = time.perf_counter() - start
    out["design"] = {"objective": d.objective, "status": d.status, "flights": d.flights,
                     "seconds": seconds, "times": d.shaper.times.tolist(),
                     "amplitudes": d.shaper.amplitudes.tolist(),
                     "modes": [[m.frequency_hz, m.damping_ratio] for m in modes.modes]}
    # Both shapers over the same box: the PCE statistics of the swing ranges.
    inputs = {k: gsashape.Uniform(*v) for k, v in box.items()}
    stats = {}
    for name, s in (("unshaped", gsashape.Shaper()), ("robust ZVD", robust), ("GSA", d.shaper)):
        p = gsashape.pce(gsashape.FlightModel(shaper=s), inputs, nodes=6)
        stats[name] = {k: {"mean": v.mean, "std": v.std, "shapley": v.shapley}
                       for k, v in p.items()}
    out["comparison"] = stats
    return robust, d, stats


def plot_shaper(robust, d, directory):
    fig, axes = plt.subplots(1, 2, figsize=(10, 3.6), sharey=True)
    for ax, (m, L) in zip(axes, ((0.6, 1.0), (1.8, 2.8))):
        for name, s in (("unshaped", None), ("robust ZVD", robust), ("GSA redesign", d.shaper)):
            f = gsashape.simulate(mass=m, length=L, shaper=s)
            ax.plot(f.trace.t, f.trace.alpha_deg, label=f"{name}: R = {f.range_alpha_deg:.2f} deg")
        ax.set_title(f"m = {m} kg, L = {L} m")
        ax.set_xlabel("t [s]")
        ax.legend(fontsize=7)
        ax.grid(alpha=0.3)
    axes[0].set_ylabel("swing alpha [deg]")
    fig.tight_layout()
    fig.savefig(os.path.join(directory, "python_redesign.png"), dpi=110)
    plt.close(fig)


def main():
    ap = argparse.ArgumentParser()
    ap.add_argument("--out", default="docs/figures")
    a = ap.parse_args()
    os.makedirs(a.out, exist_ok=True)
    out = {"date_utc": time.strftime("%Y-%m-%d %H:%M", time.gmtime()),
           "load_average": os.getloadavg()}
    ref, pce_rows, mc_rows = surrogate_part(out)
    plot_surrogate(ref, pce_rows, mc_rows, a.out)
    robust, d, _ = shaper_part(out)
    plot_shaper(robust, d, a.out)
    print(json.dumps(out, indent=2))


if __name__ == "__main__":
    main()
