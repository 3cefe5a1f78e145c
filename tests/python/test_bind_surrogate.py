"""gsashape.fit, gsashape.pce, PCE objects and model files (apps/python/bind_surrogate.cpp)."""
import math
import sys

import numpy as np
import pytest

import gsashape
from conftest import write_csv

EPS = sys.float_info.epsilon
INPUTS = {"x1": "uniform:0:1", "x2": "normal:1:0.5", "x3": "beta:2:3:0:1"}


def smooth(X):
    return np.exp(0.5 * X[:, 0]) + X[:, 1] ** 2 * X[:, 2] + np.sin(3.0 * X[:, 2])


@pytest.fixture(scope="module")
def runs(tmp_path_factory):
    """Runs of a smooth model with mixed families, on a seeded LHS, as a CSV."""
    joint = gsashape.JointDistribution(INPUTS)
    X = joint.sample(80, seed=11, design="lhs")
    Y = np.column_stack([smooth(X), X[:, 0] * X[:, 1]])
    path = tmp_path_factory.mktemp("fit") / "runs.csv"
    write_csv(path, ["x1", "x2", "x3", "y", "z"], np.column_stack([X, Y]))
    data = np.loadtxt(path, delimiter=",", skiprows=1)
    return path, data[:, :3], data[:, 3:]


def cli_inputs():
    return [a for name, spec in INPUTS.items() for a in ("--input", f"{name}={spec}")]


@pytest.mark.parametrize("method,degree", [("lars", None), ("ols", 3), ("omp", 4)])
def test_fit_equals_the_program_bit_for_bit(cli, runs, tmp_path, method, degree):
    path, X, Y = runs
    flags = ["fit", "--data", str(path), *cli_inputs(), "--output", "y", "--output", "z",
             "--method", method, "--save", str(tmp_path / "cli.json")]
    if degree is not None:
        flags += ["--degree", str(degree)]
    ref = cli(*flags)
    pces = gsashape.fit(X, Y, INPUTS, method=method, degree=degree, outputs=["y", "z"])
    for name, p in pces.items():
        r = ref["outputs"][name]
        assert p.mean == r["mean"] and p.variance == r["variance"]
        assert p.sobol_first == r["sobol_first"]
        assert p.sobol_total == r["sobol_total"]
        assert p.shapley == r["shapley"]
        assert p.loo_error == r["loo_error"] and p.empirical_error == r["empirical_error"]
        assert p.degree == r["degree"] and p.terms == r["terms"]
    # The same model file, byte for byte.
    gsashape.save(tmp_path / "py.json", pces)
    assert (tmp_path / "py.json").read_bytes() == (tmp_path / "cli.json").read_bytes()


def test_one_output_gives_one_pce_and_saves_the_programs_file(cli, runs, tmp_path):
    path, X, Y = runs
    cli("fit", "--data", str(path), *cli_inputs(), "--output", "y", "--save",
        str(tmp_path / "cli.json"))
    p = gsashape.fit(X, Y[:, 0], INPUTS)
    assert isinstance(p, gsashape.PCE) and p.name == "y" and p.runs == len(X)
    p.save(tmp_path / "py.json")
    assert (tmp_path / "py.json").read_bytes() == (tmp_path / "cli.json").read_bytes()
    assert "PCE('y', method='lars'" in repr(p)


def test_a_saved_model_loads_and_evaluates_as_gsashape_eval(cli, runs, tmp_path):
    path, X, Y = runs
    cli("fit", "--data", str(path), *cli_inputs(), "--output", "y", "--output", "z",
        "--save", str(tmp_path / "m.json"))
    ref = cli("eval", "--model", str(tmp_path / "m.json"), "--data", str(path))
    loaded = gsashape.load_all(tmp_path / "m.json")
    assert list(loaded) == ["y", "z"]
    for name, p in loaded.items():
        assert p(X).tolist() == ref["outputs"][name]
    y = gsashape.load(tmp_path / "m.json", output="y")
    fitted = gsashape.fit(X, Y[:, 0], INPUTS)
    assert np.array_equal(y.coefficients, fitted.coefficients)
    assert np.array_equal(y.indices, fitted.indices)
    assert y.shapley == fitted.shapley and math.isnan(y.empirical_error) and y.runs == -1
    with pytest.raises(ValueError, match="output"):
        gsashape.load(tmp_path / "m.json")  # two outputs: which one?


# Ishigami, f = sin x1 + a sin^2 x2 + b x3^4 sin x1 on [-pi, pi]^3, and its exact
# partial variances (e.g. Sobol' & Levitan 1999; OpenTURNS IshigamiUseCase).
A, B = 7.0, 0.1
V1 = 0.5 * (1.0 + B * math.pi ** 4 / 5.0) ** 2
V2 = A * A / 8.0
V13 = B * B * math.pi ** 8 * (1.0 / 18.0 - 1.0 / 50.0)
V = V1 + V2 + V13


def ishigami(X):
    return np.sin(X[:, 0]) + A * np.sin(X[:, 1]) ** 2 + B * X[:, 2] ** 4 * np.sin(X[:, 0])


def legendre_tail_sup(omega, k0):
    """A bound on sup |sum_{k > k0} c_k P_k| over [-1, 1] for e^{i omega z} in the
    orthonormal Legendre basis: c_k = i^k sqrt(2k+1) j_k(omega) with the spherical
    Bessel bound |j_k(w)| <= w^k / (2k+1)!!, and |P_k| <= sqrt(2k+1)."""
    total, k = 0.0, k0 + 1
    term = 1.0
    while True:
        dfact = math.prod(range(1, 2 * k + 2, 2))
        term = (2 * k + 1) * omega ** k / dfact
        total += term
        if term < 1e-30:
            return total
        k += 1


def test_ishigami_as_a_python_model_gives_the_exact_indices():
    nodes = 18
    p = nodes - 1  # projection's degree: exact quadrature of every product of basis terms
    # The part of Ishigami outside the total-degree-p basis (in z = x / pi), in sup norm:
    # sin(pi z1); 7 sin^2(pi z2) = 3.5 - 3.5 cos(2 pi z2); b pi^4 z3^4 sin(pi z1), whose
    # z1 factor has only degree p - 4 left. Projection on the grid moves the computed
    # coefficients by at most that much (Psi^T W Psi = I), and the truncated ones are
    # off by at most as much again, in l2.
    delta = 2 * (legendre_tail_sup(math.pi, p) + 3.5 * legendre_tail_sup(2 * math.pi, p)
                 + B * math.pi ** 4 * legendre_tail_sup(math.pi, p - 4))
    dv = 2 * math.sqrt(V) * delta + delta ** 2  # bound on every partial variance's error
    # Rounding: sums over nodes^3 weighted values, each index a ratio of two sums.
    rounding = 16 * nodes ** 3 * EPS
    tol = 2 * dv / (V - dv) + rounding
    assert tol < 1e-4, tol  # the bound is informative at this grid size

    inputs = {f"x{i}": gsashape.Uniform(-math.pi, math.pi) for i in (1, 2, 3)}
    calls = []

    def model(X):
        calls.append(len(X))
        return ishigami(X)

    pce = gsashape.pce(model, inputs, nodes=nodes, batch_size=1000)
    assert sum(calls) == nodes ** 3 and max(calls) == 1000
    assert pce.method == "projection" and pce.degree == p
    assert abs(pce.mean - A / 2) <= tol * math.sqrt(V)
    assert abs(pce.variance - V) <= dv + rounding * V
    exact_first = {"x1": V1 / V, "x2": V2 / V, "x3": 0.0}
    exact_total = {"x1": (V1 + V13) / V, "x2": V2 / V, "x3": V13 / V}
    exact_shapley = {"x1": (V1 + V13 / 2) / V, "x2": V2 / V, "x3": V13 / 2 / V}
    for name in inputs:
        assert abs(pce.sobol_first[name] - exact_first[name]) <= tol
        assert abs(pce.sobol_total[name] - exact_total[name]) <= tol
        assert abs(pce.shapley[name] - exact_shapley[name]) <= tol
    assert abs(pce.sobol_interaction(["x1", "x3"]) - V13 / V) <= tol
    # Invariants: Shapley effects sum to 1, S_i <= Sh_i <= ST_i (rounding only).
    assert abs(sum(pce.shapley.values()) - 1.0) <= 64 * EPS
    for name in inputs:
        assert pce.sobol_first[name] <= pce.shapley[name] + 64 * EPS
        assert pce.shapley[name] <= pce.sobol_total[name] + 64 * EPS


def test_pce_on_a_design_with_regression():
    inputs = {f"x{i}": gsashape.Uniform(-math.pi, math.pi) for i in (1, 2, 3)}
    pce = gsashape.pce(ishigami, inputs, design="sobol", samples=512, method="lars", seed=3)
    assert pce.runs == 512 and pce.method == "lars"
    # A degree-adaptive sparse fit from 512 runs: the largest index is right to ~1e-2.
    assert abs(pce.shapley["x2"] - V2 / V) < 0.05


def test_pce_of_the_flight_equals_the_program(cli):
    ref = cli("pce", "--nodes", "3", "--horizon", "6")
    model = gsashape.FlightModel(duration=6)
    inputs = {"mass": gsashape.Uniform(0.2, 1), "length": gsashape.Uniform(0.2, 1.8)}
    pces = gsashape.pce(model, inputs, nodes=3)
    assert list(pces) == list(ref["outputs"])
    for name, p in pces.items():
        r = ref["outputs"][name]
        assert p.mean == r["mean"] and p.std == r["std"]
        assert p.sobol_first == r["sobol_first"] and p.shapley == r["shapley"]
        assert p.loo_error == r["loo_error"] and p.degree == r["degree"]


def test_bad_arguments_raise_value_error_naming_them(runs):
    _, X, Y = runs
    y = Y[:, 0]
    cases = [
        (dict(method="spline"), "method"),
        (dict(degree=-1), "degree"),
        (dict(solver="cholesky"), "solver"),
        (dict(qnorm=1.5), "qnorm"),
    ]
    for kwargs, name in cases:
        with pytest.raises(ValueError, match=name):
            gsashape.fit(X, y, INPUTS, **kwargs)
    with pytest.raises(ValueError, match="^X: expected 3 columns"):
        gsashape.fit(X[:, :2], y, INPUTS)
    with pytest.raises(ValueError, match="^Y: expected 80 rows"):
        gsashape.fit(X, y[:10], INPUTS)
    with pytest.raises(ValueError, match="^inputs"):
        gsashape.fit(X, y, ["x1", "x2", "x3"])
    with pytest.raises(ValueError, match=r"inputs\[x1\]"):
        gsashape.fit(X, y, {**INPUTS, "x1": "uniform:1:0"})
    bad = X.copy()
    bad[5, 0] = 2.0  # outside uniform(0, 1)
    with pytest.raises(ValueError, match="^X: row 5, input x1 = 2: expected a value in the support"):
        gsashape.fit(bad, y, INPUTS)
    with pytest.raises(ValueError, match="^X: method = projection"):
        gsashape.fit(X, y, INPUTS, method="projection")
    with pytest.raises(ValueError, match="^model: returned 2 rows for 8 points"):
        gsashape.pce(lambda X: np.zeros(2), {"x": gsashape.Uniform(0, 1)}, nodes=8)
    with pytest.raises(ValueError, match="^nodes"):
        gsashape.pce(np.sum, {"x": gsashape.Uniform(0, 1)}, nodes=1)
    with pytest.raises(ValueError, match="^samples"):
        gsashape.pce(np.sum, {"x": gsashape.Uniform(0, 1)}, samples=10)


def test_a_model_exception_reaches_the_caller():
    def broken(X):
        raise ZeroDivisionError("in the user's model")

    with pytest.raises(ZeroDivisionError, match="user's model"):
        gsashape.pce(broken, {"x": gsashape.Uniform(0, 1)}, nodes=4)


def test_projection_on_a_grid_equals_the_program(cli, tmp_path):
    inputs = {"a": gsashape.Uniform(0, 2), "b": gsashape.Normal(1, 0.5)}
    grid = []

    def record(X):  # the tensor Gauss grid pce() flies, kept for the CSV
        grid.append(X.copy())
        return np.exp(0.3 * X[:, 0]) * X[:, 1]

    gsashape.pce(record, inputs, nodes=5)
    X = grid[0]
    write_csv(tmp_path / "grid.csv", ["a", "b", "y"], np.column_stack([X, record(X)]))
    data = np.loadtxt(tmp_path / "grid.csv", delimiter=",", skiprows=1)
    ref = cli("fit", "--data", str(tmp_path / "grid.csv"), "--input", "a=uniform:0:2",
              "--input", "b=normal:1:0.5", "--output", "y", "--method", "projection")
    p = gsashape.fit(data[:, :2], data[:, 2], inputs, method="projection")
    r = ref["outputs"]["y"]
    assert p.degree == r["degree"] == 4 and p.terms == r["terms"]
    assert (p.mean, p.variance, p.shapley, p.sobol_total) == (
        r["mean"], r["variance"], r["shapley"], r["sobol_total"])
    with pytest.raises(ValueError, match="^degree = 5: expected <= 4"):
        gsashape.fit(data[:, :2], data[:, 2], inputs, method="projection", degree=5)
