#!/usr/bin/python3
"""The Python module's overhead and its OpenTURNS peer (docs/benchmarks.md, "Python bindings").

1. gsashape.fit against the same fit in C++ (build/bin/bench_python_fit, built from
   apps/python/benchmark/), on the same runs: target within 5 %.
2. gsashape.pce with a vectorised Python model: the time it spends beyond the fit
   and the model's own cost, relative to that cost: target <= 5 %.
3. OpenTURNS (python3-openturns) on the same OLS fit, in the same run: target
   gsashape at least as fast, with the same coefficients.

usage: PYTHONPATH=build/python benchmarks/python_bindings.py [--build build] [--repeats 15]
Prints one JSON object."""
import argparse
import json
import math
import os
import statistics
import subprocess
import sys
import tempfile
import time

import numpy as np

import gsashape


def median_time(fn, repeats):
    """Median and minimum wall time of fn(), and the same in the calling thread's
    CPU time (what a loaded machine disturbs least: preemption adds wall time, not
    CPU time). Every call here runs in the calling thread, the library's too."""
    wall, cpu, proc = [], [], []
    for _ in range(repeats):
        start, cpu_start, proc_start = time.perf_counter(), time.thread_time(), time.process_time()
        fn()
        cpu.append(time.thread_time() - cpu_start)
        proc.append(time.process_time() - proc_start)
        wall.append(time.perf_counter() - start)
    # process_time: CPU of every thread (OpenTURNS' BLAS may use several).
    return {"median_s": statistics.median(wall), "min_s": min(wall),
            "cpu_median_s": statistics.median(cpu), "cpu_min_s": min(cpu),
            "process_cpu_median_s": statistics.median(proc)}


def combine(blocks):
    """Medians of the blocks' medians, minima of their minima."""
    return {k: (min if k.endswith("min_s") else statistics.median)(b[k] for b in blocks)
            for k in ("median_s", "min_s", "cpu_median_s", "cpu_min_s")}


def fit_runs(dim, n, seed):
    """Runs of a smooth model of `dim` uniform(-1, 1) inputs on a seeded LHS."""
    inputs = {f"x{i}": gsashape.Uniform(-1, 1) for i in range(dim)}
    X = gsashape.JointDistribution(inputs).sample(n, seed=seed, design="lhs")
    y = np.exp(0.3 * X.sum(axis=1)) + np.sin(2 * X[:, 0]) * X[:, 1] ** 2
    return inputs, X, y


def bench_fit(build, repeats, dim, n, method, degree):
    inputs, X, y = fit_runs(dim, n, seed=5)
    with tempfile.TemporaryDirectory() as tmp:
        path = os.path.join(tmp, "runs.csv")
        with open(path, "w") as f:
            f.write(",".join(list(inputs) + ["y"]) + "\n")
            for row, v in zip(X, y):
                f.write(",".join(repr(float(a)) for a in [*row, v]) + "\n")
        data = np.loadtxt(path, delimiter=",", skiprows=1)
        X, y = data[:, :dim], data[:, dim]
        specs = [f"{k}={d}" for k, d in inputs.items()]
        # Alternating blocks of C++ and Python repeats, so that a change of the
        # machine's load hits both sides alike.
        cxx_blocks, py_blocks = [], []
        for _ in range(3):
            cxx_blocks.append(json.loads(subprocess.run(
                [os.path.join(build, "bin", "bench_python_fit"), path, str(repeats), method,
                 str(degree), *specs], check=True, capture_output=True, text=True).stdout))
            py_blocks.append(median_time(
                lambda: gsashape.fit(X, y, inputs, method=method, degree=degree), repeats))
    cxx, py = combine(cxx_blocks), combine(py_blocks)
    p = gsashape.fit(X, y, inputs, method=method, degree=degree)
    assert all(p.mean == b["mean"] and p.variance == b["variance"] for b in cxx_blocks), \
        "not the same fit"
    out = {"runs": n, "inputs": dim, "method": method, "degree": degree, "terms": p.terms,
           "repeats": 3 * repeats}
    for k in ("median_s", "min_s", "cpu_median_s", "cpu_min_s"):
        out["cxx_" + k], out["python_" + k] = cxx[k], py[k]
        out["overhead_" + k[:-2]] = py[k] / cxx[k] - 1
    return out


def oscillator_overshoot(X, steps=400):
    """A vectorised simulator: the peak |x| after t = 2 of a damped oscillator
    x'' + 2 zeta w x' + w^2 x = 0 from x(0) = 1 (RK4), per point (w, zeta)."""
    w, zeta = X[:, 0], X[:, 1]
    x, v = np.ones(len(X)), np.zeros(len(X))
    dt = 10.0 / steps
    peak = np.zeros(len(X))
    for k in range(steps):
        def f(x, v):
            return v, -2 * zeta * w * v - w * w * x
        k1 = f(x, v)
        k2 = f(x + dt / 2 * k1[0], v + dt / 2 * k1[1])
        k3 = f(x + dt / 2 * k2[0], v + dt / 2 * k2[1])
        k4 = f(x + dt * k3[0], v + dt * k3[1])
        x = x + dt / 6 * (k1[0] + 2 * k2[0] + 2 * k3[0] + k4[0])
        v = v + dt / 6 * (k1[1] + 2 * k2[1] + 2 * k3[1] + k4[1])
        if (k + 1) * dt > 2.0:
            peak = np.maximum(peak, np.abs(x))
    return peak


def bench_model(repeats, n, batch_size):
    inputs = {"w": gsashape.Uniform(2, 6), "zeta": gsashape.Uniform(0.05, 0.3)}
    joint = gsashape.JointDistribution(inputs)
    seed, degree = 9, 8
    X = joint.sample(n, seed=seed, design="sobol")  # the design pce() builds
    Y = oscillator_overshoot(X)
    step = batch_size or n

    def own_cost():
        for s in range(0, n, step):
            oscillator_overshoot(X[s:s + step])

    def whole():
        return gsashape.pce(oscillator_overshoot, inputs, design="sobol", samples=n, seed=seed,
                            method="ols", degree=degree, batch_size=batch_size)

    def library_part():  # what pce() does besides calling the model
        joint.sample(n, seed=seed, design="sobol")
        gsashape.fit(X, Y, inputs, method="ols", degree=degree)

    def replay(points):  # a model of no cost: the values already computed, batch by batch
        replay.at += len(points)
        return Y[replay.at - len(points):replay.at]

    def binding_only():  # pce() with that model: the library plus the binding's own work
        replay.at = 0
        gsashape.pce(replay, inputs, design="sobol", samples=n, seed=seed, method="ols",
                     degree=degree, batch_size=batch_size)

    p = whole()
    q = gsashape.fit(X, Y, inputs, method="ols", degree=degree)
    assert p.mean == q.mean and p.variance == q.variance, "pce() evaluated another design"
    rounds = []
    for _ in range(repeats):  # interleaved, so a load change hits all four alike
        # CPU time of the calling thread: the model, the library and the binding all
        # run there (one core), and preemption by other jobs does not count.
        rounds.append(tuple(median_time(f, 1)["cpu_median_s"]
                            for f in (own_cost, whole, library_part, binding_only)))
    t_model = statistics.median(r[0] for r in rounds)
    t_whole = statistics.median(r[1] for r in rounds)
    t_lib = statistics.median(r[2] for r in rounds)
    per_round = [(w - l) / m - 1 for m, w, l, _ in rounds]
    # Minima too: on a shared machine the minimum of repeated timings is the
    # least disturbed one (load only ever adds time).
    m_min, w_min, l_min = (min(r[i] for r in rounds) for i in range(3))
    t_bind = statistics.median(r[3] for r in rounds)
    # The binding's cost measured directly: pce() with a model of no cost, minus
    # the library's part; as a fraction of the real model's cost.
    direct = [(b - l) / m for m, _, l, b in rounds]
    return {"points": n, "batch_size": batch_size, "model_s": t_model, "pce_s": t_whole,
            "fit_and_design_s": t_lib, "overhead_median": (t_whole - t_lib) / t_model - 1,
            "overhead_min": (w_min - l_min) / m_min - 1,
            "model_min_s": m_min, "pce_min_s": w_min, "fit_and_design_min_s": l_min,
            "overhead_rounds": sorted(per_round), "no_cost_model_pce_s": t_bind,
            "binding_over_model_median": statistics.median(direct),
            "binding_over_model_rounds": sorted(direct)}


def bench_openturns(repeats, dim, n, degree):
    import openturns as ot

    inputs, X, y = fit_runs(dim, n, seed=7)
    g = median_time(lambda: gsashape.fit(X, y, inputs, method="ols", degree=degree), repeats)
    p = gsashape.fit(X, y, inputs, method="ols", degree=degree)

    xs, ys = ot.Sample(X.tolist()), ot.Sample([[v] for v in y])
    dist = ot.ComposedDistribution([ot.Uniform(-1.0, 1.0)] * dim)
    enum = ot.LinearEnumerateFunction(dim)
    basis = ot.OrthogonalProductPolynomialFactory([ot.LegendreFactory()] * dim, enum)
    terms = enum.getStrataCumulatedCardinal(degree)

    def run_ot():
        algo = ot.FunctionalChaosAlgorithm(xs, ys, dist, ot.FixedStrategy(basis, terms),
                                           ot.LeastSquaresStrategy(xs, ys))
        algo.run()
        return algo.getResult()

    o = median_time(run_ot, repeats)
    res = run_ot()
    ot_coef = {tuple(enum(i)): res.getCoefficients()[k, 0] for k, i in enumerate(res.getIndices())}
    ours = {tuple(int(a) for a in idx): c for idx, c in zip(p.indices, p.coefficients)}
    assert set(ours) == set(ot_coef) and len(ours) == terms
    scale = max(abs(c) for c in ours.values())
    diff = max(abs(ours[k] - ot_coef[k]) for k in ours)
    return {"runs": n, "inputs": dim, "degree": degree, "terms": terms,
            "gsashape": g, "openturns": o,
            "speedup_median": o["median_s"] / g["median_s"],
            "speedup_process_cpu_median": o["process_cpu_median_s"] / g["process_cpu_median_s"],
            "max_coefficient_difference": diff, "max_coefficient": scale,
            "openturns_version": ot.__version__}


# glibc serves blocks above its mmap threshold (128 KiB at start, raised as such
# blocks are freed) by fresh mappings and trims the heap's top above the trim
# threshold: either way a large temporary matrix is page-faulted in anew. How
# often depends on the process's history (NumPy's frees move the thresholds), and
# that was worth -40 % to +60 % of a fit between the C++ program and Python
# (measured, Dec 15 2026). Both sides therefore run with the same fixed
# thresholds, set before the interpreter starts and inherited by the C++ program.
MALLOC_ENV = {"MALLOC_MMAP_THRESHOLD_": str(32 << 20), "MALLOC_TRIM_THRESHOLD_": str(64 << 20)}


def main():
    if any(os.environ.get(k) != v for k, v in MALLOC_ENV.items()):
        os.execve(sys.executable, [sys.executable, *sys.argv], {**os.environ, **MALLOC_ENV})
    ap = argparse.ArgumentParser()
    ap.add_argument("--build", default="build")
    ap.add_argument("--repeats", type=int, default=15)
    a = ap.parse_args()
    out = {"date_utc": time.strftime("%Y-%m-%d %H:%M", time.gmtime()), "malloc": MALLOC_ENV,
           "load_average_start": os.getloadavg(), "cpus": os.cpu_count(),
           "python": sys.version.split()[0], "numpy": np.__version__,
           "fit": [bench_fit(a.build, a.repeats, 4, 2000, "ols", 6),
                   bench_fit(a.build, 4 * a.repeats, 4, 400, "lars", 5)],
           "model": [bench_model(max(5, a.repeats // 2), 4096, 0),
                     bench_model(max(5, a.repeats // 2), 4096, 512)],
           "openturns": [bench_openturns(a.repeats, 4, 2000, 6),
                         bench_openturns(a.repeats, 3, 500, 8)]}
    out["load_average_end"] = os.getloadavg()
    print(json.dumps(out, indent=2))


if __name__ == "__main__":
    main()
