#!/usr/bin/env python3
"""Six uncertain inputs: PCE and Monte Carlo Shapley effects against a quadrature reference.

The worked example of docs/uncertain-inputs.md (issue 15): the preset
docs/examples/six-inputs.toml (payload mass and cable length on the paper's
bounds, UAV mass +-10 %, x/y velocity gain +-20 %, attitude gain +-20 %, step
distance +-25 %), for the unshaped flight, the robust (ZVD) shaper and the
paper's GSA shaper (the standard two-input design). For each shaper:

  reference  build/bin/six_input_reference: a tensor product of composite
             Gauss-Legendre rules (--panels P in mass and length, split at
             L = 0.5 m; --points G Gauss points in the four smooth inputs); its
             accuracy is stated by the same rule with P/2 panels and with G-1
             points (the largest change);
  mc-ref     gsashape mc with N = --mc-reference-samples (N 2^6 flights), an
             independent check of the reference inside its 95 % intervals;
  pce        gsashape pce on Sobol' designs of 150, 300 (its automatic choice)
             and 500 flights;
  mc         gsashape mc at N = 63 .. 1000 (another seed): the flights Monte Carlo
             needs for the same accuracy.

Prints one row per (shaper, estimator, flights): the largest Shapley error over
inputs and outputs, and the largest relative errors of mean and standard
deviation, against the reference; writes everything to WORK/summary.json.

Usage: benchmarks/six_inputs.py [--bin build/bin] [--work six-inputs-work]
                                [--panels 8] [--points 3] [--mc-reference-samples 2500]
                                [--shapers none,robust,gsa]
"""
import argparse
import json
import os
import subprocess
import sys
import time

OUTPUTS = ["range_alpha_deg", "range_beta_deg"]
PCE_FLIGHTS = [150, 300, 500]
MC_BASE = [63, 125, 250, 500, 1000]  # N; flights N 2^6
REFERENCE_SEED = 20251214  # gsashape's default
COMPARISON_SEED = 7  # any other seed: the comparison runs are independent of the mc-ref


def run_json(cmd):
    t0 = time.monotonic()
    out = subprocess.run(cmd, check=True, capture_output=True, text=True).stdout
    return json.loads(out), time.monotonic() - t0


def compare(est, ref):
    """Largest |Shapley error|, and relative mean/std errors, over both outputs."""
    d_sh = d_mu = d_sd = 0.0
    for o in OUTPUTS:
        e, r = est["outputs"][o], ref["outputs"][o]
        d_sh = max(d_sh, max(abs(e["shapley"][k] - r["shapley"][k]) for k in r["shapley"]))
        d_mu = max(d_mu, abs(e["mean"] / r["mean"] - 1.0))
        d_sd = max(d_sd, abs(e["std"] / r["std"] - 1.0))
    return d_sh, d_mu, d_sd


def mc_halfwidths(ref):
    """Half-widths of a Monte Carlo run's 95 % intervals: Shapley (abs), mean and std (rel)."""
    sh = mu = sd = 0.0
    for o in OUTPUTS:
        r = ref["outputs"][o]
        sh = max(sh, max((hi - lo) / 2 for lo, hi in r["shapley_ci"].values()))
        mu = max(mu, (r["mean_ci"][1] - r["mean_ci"][0]) / 2 / r["mean"])
        sd = max(sd, (r["std_ci"][1] - r["std_ci"][0]) / 2 / r["std"])
    return sh, mu, sd


def inside_ci(ref, mc):
    """How many reference values lie inside the Monte Carlo run's 95 % intervals, of how many
    (mean, std and every Shapley effect of both outputs): about 95 % should."""
    inside = total = 0
    for o in OUTPUTS:
        r, m = ref["outputs"][o], mc["outputs"][o]
        pairs = [(m["mean_ci"], r["mean"]), (m["std_ci"], r["std"])]
        pairs += [(ci, r["shapley"][k]) for k, ci in m["shapley_ci"].items()]
        inside += sum(lo <= v <= hi for (lo, hi), v in pairs)
        total += len(pairs)
    return inside, total


def main():
    ap = argparse.ArgumentParser(description=__doc__.split("\n")[0])
    ap.add_argument("--bin", default="build/bin")
    ap.add_argument("--config", default="docs/examples/six-inputs.toml")
    ap.add_argument("--work", default="six-inputs-work")
    ap.add_argument("--panels", type=int, default=8)
    ap.add_argument("--points", type=int, default=3)
    ap.add_argument("--mc-reference-samples", type=int, default=2500)
    ap.add_argument("--shapers", default="none,robust,gsa")
    a = ap.parse_args()
    os.makedirs(a.work, exist_ok=True)
    g = [os.path.join(a.bin, "gsashape")]
    files = {"none": None, "robust": os.path.join(a.work, "shapers", "robust.json"),
             "gsa": os.path.join(a.work, "gsa.json")}
    shapers = a.shapers.split(",")
    if "robust" in shapers and not os.path.exists(files["robust"]):
        subprocess.run(g + ["shapers", "--out", os.path.join(a.work, "shapers")], check=True,
                       capture_output=True)
    if "gsa" in shapers and not os.path.exists(files["gsa"]):
        # The paper's standard design on its two inputs: a shaper designed without
        # knowing about the four other uncertainties.
        subprocess.run(g + ["design", "--out", files["gsa"]], check=True, capture_output=True)

    summary = {"config": a.config, "panels": a.panels, "points": a.points,
               "mc_reference_samples": a.mc_reference_samples, "cases": {}}
    print(f"{'shaper':8} {'estimator':10} {'flights':>8} {'max|dSh|':>9} {'|dmu|':>7} "
          f"{'|dsd|':>7} {'time':>7}")

    def row(s, name, j, d, t):
        print(f"{s:8} {name:10} {j['flights']:8d} {d[0]:9.4f} {100 * d[1]:6.2f}% "
              f"{100 * d[2]:6.2f}% {t:6.1f}s")
        sys.stdout.flush()

    for s in shapers:
        common = ["--config", a.config, "--json"]
        quad = [os.path.join(a.bin, "six_input_reference")]
        if files[s]:
            common += ["--shaper-file", files[s]]
            with open(files[s]) as f:
                j = json.load(f)
            sh = j.get("shaper", j)
            quad += ["--shaper", ",".join(repr(t) for t in sh["times"]) + ":" +
                     ",".join(repr(x) for x in sh["amplitudes"])]
        ref, t_ref = run_json(quad + ["--panels", str(a.panels), "--points", str(a.points)])
        coarse = [run_json(quad + ["--panels", str(a.panels // 2), "--points", str(a.points)]),
                  run_json(quad + ["--panels", str(a.panels), "--points", str(a.points - 1)])]
        err = [max(compare(c[0], ref)[k] for c in coarse) for k in range(3)]
        row(s, "reference", ref, err, t_ref)
        for c, label in zip(coarse, ["ref P/2", "ref G-1"]):
            row(s, label, c[0], compare(c[0], ref), c[1])
        mc_ref, t_mc = run_json(g + ["mc"] + common + [
            "--samples", str(a.mc_reference_samples), "--seed", str(REFERENCE_SEED),
            "--cache", os.path.join(a.work, f"mcref-{s}.cache")])
        hw = mc_halfwidths(mc_ref)
        inside = inside_ci(ref, mc_ref)
        row(s, "mc-ref", mc_ref, compare(mc_ref, ref), t_mc)
        print(f"{'':8} {'':10} {'':8} {'±%.4f' % hw[0]:>9} {'±%.2f%%' % (100 * hw[1]):>7} "
              f"{'±%.2f%%' % (100 * hw[2]):>7}  (its 95 % half-widths; reference inside: "
              f"{inside[0]} of {inside[1]})")
        case = {"reference": ref, "reference_error": {"shapley": err[0], "mean_rel": err[1],
                                                      "std_rel": err[2]},
                "mc_reference": {"flights": mc_ref["flights"], "halfwidths": hw,
                                 "reference_inside_ci": inside,
                                 "outputs": mc_ref["outputs"]},
                "rows": []}
        for n in PCE_FLIGHTS:
            j, t = run_json(g + ["pce"] + common + ["--design", "sobol", "--samples", str(n)])
            d = compare(j, ref)
            case["rows"].append({"estimator": "pce", "flights": j["flights"], "max_dshapley": d[0],
                                 "mean_rel": d[1], "std_rel": d[2], "wall_time_s": t,
                                 "outputs": j["outputs"]})
            row(s, "pce", j, d, t)
        for n in MC_BASE:
            j, t = run_json(g + ["mc"] + common + ["--samples", str(n), "--seed",
                                                  str(COMPARISON_SEED)])
            d = compare(j, ref)
            case["rows"].append({"estimator": "mc", "flights": j["flights"], "max_dshapley": d[0],
                                 "mean_rel": d[1], "std_rel": d[2], "wall_time_s": t,
                                 "outputs": j["outputs"]})
            row(s, "mc", j, d, t)
        summary["cases"][s] = case
    tmp = os.path.join(a.work, "summary.json.tmp")
    with open(tmp, "w") as f:
        json.dump(summary, f, indent=1)
    os.replace(tmp, os.path.join(a.work, "summary.json"))


if __name__ == "__main__":
    main()
