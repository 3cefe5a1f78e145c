"""What every binding shares (apps/python/common.cpp, module.cpp): errors,
input conversion, config files."""
import numpy as np
import pytest

import gsashape


def test_apps_messages_name_keywords_not_flags():
    # apps' code says "--max-evaluations = 0"; Python callers see the keyword.
    with pytest.raises(ValueError, match=r"^max_evaluations = 0"):
        gsashape.design(max_evaluations=0)
    with pytest.raises(ValueError, match=r"^solver"):
        gsashape.fit(np.zeros((4, 1)), np.zeros(4), {"x": gsashape.Uniform(-1, 1)},
                     solver="qr")


def test_inputs_accept_spec_text_and_reject_other_types():
    X = np.linspace(-0.9, 0.9, 12).reshape(-1, 1)
    p = gsashape.fit(X, 2 * X[:, 0] + 1, {"x": "uniform:-1:1"}, method="ols", degree=1)
    assert abs(p.mean - 1) < 1e-14 and abs(p.sobol_first["x"] - 1) < 1e-14
    with pytest.raises(ValueError, match=r"^inputs\[x\]: expected a Distribution"):
        gsashape.fit(X, X[:, 0], {"x": 3.0})
    with pytest.raises(ValueError, match=r"^X: row 2, column 0 = nan"):
        Xn = X.copy()
        Xn[2, 0] = np.nan
        gsashape.fit(Xn, X[:, 0], {"x": "uniform:-1:1"})


def test_a_config_file_is_read_strictly_as_by_the_program(tmp_path):
    cfg = tmp_path / "heavy.toml"
    cfg.write_text("[plant]\npayload_mass = 0.9\n[flight]\nduration = 3\n")
    f = gsashape.simulate(config=cfg, trace_interval=0)
    assert f.payload_mass_kg == 0.9 and f.t_reached_s == 3 and len(f.trace) == 0
    with pytest.raises(ValueError, match="config"):
        gsashape.simulate(config=tmp_path / "absent.toml")


def test_computation_errors_are_runtime_errors():
    assert issubclass(gsashape.ComputationError, RuntimeError)
    # Every run of a projection fit failed: the program's exit code 1.
    with pytest.raises(gsashape.ComputationError, match="runs failed"):
        gsashape.pce(lambda X: np.full(len(X), np.nan), {"x": gsashape.Uniform(0, 1)}, nodes=3)
