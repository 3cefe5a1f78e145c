#!/usr/bin/python3
"""OpenTURNS peer for benchmarks/bench_pce: fits the same Legendre total-degree
basis to the same runs (germ coordinates in [-1, 1]^d) and prints, as JSON, the
fit time and the coefficients keyed by multi-index.

usage: openturns_peer.py RUNS.csv DIM DEGREE {ols|lars}
RUNS.csv: header row, then DIM input columns and one output column.
Needs Debian's python3-openturns (1.20); no numpy."""
import json
import sys
import time

import openturns as ot


def main():
    path, dim, degree, method = sys.argv[1], int(sys.argv[2]), int(sys.argv[3]), sys.argv[4]
    with open(path) as f:
        next(f)
        rows = [[float(v) for v in line.split(",")] for line in f if line.strip()]
    x = ot.Sample([r[:dim] for r in rows])
    y = ot.Sample([[r[dim]] for r in rows])
    dist = ot.ComposedDistribution([ot.Uniform(-1.0, 1.0)] * dim)
    enum = ot.LinearEnumerateFunction(dim)
    basis = ot.OrthogonalProductPolynomialFactory([ot.LegendreFactory()] * dim, enum)
    terms = enum.getStrataCumulatedCardinal(degree)
    if method == "ols":
        proj = ot.LeastSquaresStrategy(x, y)
    else:
        proj = ot.LeastSquaresStrategy(
            x, y, ot.LeastSquaresMetaModelSelectionFactory(ot.LARS(), ot.CorrectedLeaveOneOut()))
    algo = ot.FunctionalChaosAlgorithm(x, y, dist, ot.FixedStrategy(basis, terms), proj)
    start = time.perf_counter()
    algo.run()
    seconds = time.perf_counter() - start
    res = algo.getResult()
    coefs = res.getCoefficients()
    out = {"seconds": seconds, "terms": terms, "coefficients": []}
    for k, idx in enumerate(res.getIndices()):
        out["coefficients"].append({"index": list(enum(idx)), "value": coefs[k, 0]})
    print(json.dumps(out))


if __name__ == "__main__":
    main()
