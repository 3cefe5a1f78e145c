"""Distributions, joint distributions and gsashape.mc (apps/python/bind_uq.cpp)."""
import math
import pickle

import numpy as np
import pytest

import gsashape

FLIGHT_INPUTS = {"mass": gsashape.Uniform(0.2, 1), "length": gsashape.Uniform(0.2, 1.8)}


def test_distributions_are_the_librarys():
    cases = [
        (gsashape.Uniform(0.2, 1), "uniform:0.2:1", 0.6),
        (gsashape.Normal(1, 0.5), "normal:1:0.5", 1.0),
        (gsashape.TruncatedNormal(0, 1, -1, 2), "truncnormal:0:1:-1:2", None),
        (gsashape.Lognormal(0, 0.25), "lognormal:0:0.25", math.exp(0.25 ** 2 / 2)),
        (gsashape.Beta(2, 3, 0, 1), "beta:2:3:0:1", 0.4),
        (gsashape.Gamma(2, 0.5), "gamma:2:0.5", 1.0),
    ]
    for d, text, mean in cases:
        assert d.describe() == text and str(d) == text
        assert gsashape.Distribution.parse(text) == d
        assert pickle.loads(pickle.dumps(d)) == d
        if mean is not None:
            assert math.isclose(d.mean, mean, rel_tol=1e-14)
        # quantile inverts cdf (vectorised over NumPy arrays)
        p = np.array([0.1, 0.5, 0.9])
        assert np.allclose(d.cdf(d.quantile(p)), p, rtol=1e-12)
    assert repr(gsashape.Uniform(0.2, 1)) == "Uniform(0.2, 1)"


def test_joint_distribution_from_a_dict_keeps_its_order():
    j = gsashape.JointDistribution({"b": gsashape.Uniform(0, 1), "a": "normal:0:1"})
    assert j.names == ["b", "a"] and len(j) == 2 and j["a"] == gsashape.Normal(0, 1)
    X = j.sample(16, seed=1, design="sobol")
    assert X.shape == (16, 2)
    # Scrambled Sobol' with n = 16: exactly one point per stratum of each column.
    assert sorted(np.floor(X[:, 0] * 16).astype(int)) == list(range(16))
    assert np.allclose(j.from_germ(j.to_germ(X)), X, rtol=1e-15, atol=1e-15)


def test_bad_distribution_arguments_raise_value_error_naming_them():
    for make, name in [
        (lambda: gsashape.Uniform(1, 0.2), "hi"),
        (lambda: gsashape.Normal(0, -1), "sigma"),
        (lambda: gsashape.Beta(0, 1), "a"),
        (lambda: gsashape.Gamma(-2), "shape"),
        (lambda: gsashape.Distribution.parse("uniform:1"), "uniform:LO:HI"),
        (lambda: gsashape.JointDistribution(["x", "x"], [gsashape.Uniform(0, 1)] * 2), "names"),
    ]:
        with pytest.raises(ValueError, match=name):
            make()


def test_mc_of_the_flight_equals_the_program_bit_for_bit(cli):
    ref = cli("mc", "--samples", "12", "--seed", "7", "--horizon", "6")
    r = gsashape.mc(gsashape.FlightModel(duration=6), FLIGHT_INPUTS, samples=12, seed=7)
    assert r.model_runs == ref["flights"] and r.seed == ref["seed"] == 7
    assert list(r.outputs) == list(ref["outputs"])
    for name, o in r.outputs.items():
        e = ref["outputs"][name]
        assert (o.mean, o.std) == (e["mean"], e["std"])
        assert list(o.mean_ci) == e["mean_ci"] and list(o.std_ci) == e["std_ci"]
        for key in ("sobol_first", "sobol_total", "shapley"):
            assert getattr(o, key) == e[key]
            assert {k: list(v) for k, v in getattr(o, key + "_ci").items()} == e[key + "_ci"]
        for level, (value, ci) in o.quantiles.items():
            q = e["quantiles"][repr(level)]
            assert value == q["value"] and list(ci) == q["ci"]


def test_a_python_model_gets_the_same_estimates_as_the_c_plus_plus_one():
    flight = gsashape.FlightModel(duration=6)
    native = gsashape.mc(flight, FLIGHT_INPUTS, samples=6, seed=3, design="lhs")
    seen = []

    def python_model(X):  # the same flights, called from Python in batches
        seen.append(X.shape)
        return flight(X)

    wrapped = gsashape.mc(python_model, FLIGHT_INPUTS, samples=6, seed=3, design="lhs",
                          batch_size=10, outputs=flight.outputs)
    assert seen[0] == (10, 2) and sum(s[0] for s in seen) == native.model_runs
    for name in flight.outputs:
        a, b = native[name], wrapped[name]
        assert (a.mean, a.std, a.sobol_first, a.shapley) == (b.mean, b.std, b.sobol_first,
                                                             b.shapley)


def test_ishigami_monte_carlo_brackets_the_exact_indices():
    a, b = 7.0, 0.1
    v1 = 0.5 * (1 + b * math.pi ** 4 / 5) ** 2
    v2 = a * a / 8
    v13 = b * b * math.pi ** 8 * (1 / 18 - 1 / 50)
    v = v1 + v2 + v13

    def ishigami(X):
        return np.sin(X[:, 0]) + a * np.sin(X[:, 1]) ** 2 + b * X[:, 2] ** 4 * np.sin(X[:, 0])

    inputs = {f"x{i}": gsashape.Uniform(-math.pi, math.pi) for i in (1, 2, 3)}
    r = gsashape.mc(ishigami, inputs, samples=4000, seed=5, design="sobol")
    o = r["y"]
    exact = {"x1": (v1 + v13 / 2) / v, "x2": v2 / v, "x3": v13 / 2 / v}
    # Seeded, so deterministic: each estimate within 5 of its own standard errors
    # (a normal tail of 6e-7 per index if the errors are right).
    for name, value in exact.items():
        assert abs(o.shapley[name] - value) <= 5 * o.shapley_std_error[name]
    assert abs(o.sobol_first["x1"] - v1 / v) <= 5 * o.sobol_first_std_error["x1"]
    assert r.model_runs == 4000 * 2 ** 3 and r.ok


def test_non_finite_outputs_are_failures_not_errors():
    def model(X):
        y = X[:, 0].copy()
        y[0] = np.nan
        return y

    r = gsashape.mc(model, {"x": gsashape.Uniform(0, 1)}, samples=50, seed=1)
    assert r.failures == [(0, "non-finite model output")] and not r.ok
    assert r.rows_used == 49


def test_progress_is_called_and_its_exception_raised():
    calls = []
    r = gsashape.mc(lambda X: X[:, 0], {"x": gsashape.Uniform(0, 1)}, samples=20, batch_size=30,
                    progress=lambda done, total: calls.append((done, total)))
    assert r.model_runs == 40  # one input: A and B only (its one subset is all inputs)
    assert calls == [(30, 40), (40, 40)]

    def stop(done, total):
        raise KeyboardInterrupt

    with pytest.raises(KeyboardInterrupt):
        gsashape.mc(gsashape.FlightModel(duration=2), FLIGHT_INPUTS, samples=2, progress=stop)


def test_bad_mc_arguments_raise_value_error_naming_them():
    x = {"x": gsashape.Uniform(0, 1)}
    for kwargs, name in [
        (dict(samples=1), "^samples"),
        (dict(samples=-3), "^samples"),
        (dict(seed=-1), "^seed"),
        (dict(design="grid"), "design"),
        (dict(confidence=1.5), "^confidence"),
        (dict(quantiles=[2.0]), "^quantile_levels"),
        (dict(outputs=["a", "b"]), "^outputs"),
    ]:
        with pytest.raises(ValueError, match=name):
            gsashape.mc(lambda X: X[:, 0], x, **kwargs)
    with pytest.raises(ValueError, match="^model"):
        gsashape.mc(42, x, samples=10)
    with pytest.raises(ValueError, match="input"):
        gsashape.mc(gsashape.FlightModel(), {"mass": gsashape.Uniform(0.2, 1),
                                             "wind": gsashape.Uniform(0, 1)}, samples=2)
