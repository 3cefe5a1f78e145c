"""simulate, FlightModel, identify and the shapers (apps/python/bind_flight.cpp)."""
import threading
import time

import numpy as np
import pytest

import gsashape

PAPER_MODES = "0.56294:0.033,0.49667:0.0711"  # the paper's Table II


def test_simulate_equals_the_program_bit_for_bit(cli, tmp_path):
    shaper = gsashape.zvd([(0.56294, 0.033), (0.49667, 0.0711)])
    shaper.save(tmp_path / "zvd.json")
    trace_csv = tmp_path / "trace.csv"
    ref = cli("simulate", "--mass", "0.3", "--length", "1.5", "--horizon", "8",
              "--shaper-file", str(tmp_path / "zvd.json"), "--trace", str(trace_csv))
    f = gsashape.simulate(mass=0.3, length=1.5, shaper=shaper, duration=8)
    assert f.ok and f.status == ref["status"] == "success"
    for key in ("range_alpha_deg", "range_beta_deg", "max_tilt_deg", "residual_alpha_deg",
                "residual_beta_deg", "steps", "rejected_steps", "rhs_evaluations",
                "t_reached_s", "payload_mass_kg", "cable_length_m"):
        assert getattr(f, key) == ref[key], key
    assert list(f.alpha_extremes_deg) == ref["alpha_extremes_deg"]
    assert f.final_position.tolist() == ref["final_position"]
    assert f.shaper.to_dict() == ref["shaper"]
    # The trace, every 10 ms, as the program's CSV (printed at full precision).
    t = np.loadtxt(trace_csv, delimiter=",", skiprows=1)
    tr = f.trace
    assert len(tr) == len(t) == 801
    assert np.array_equal(tr.t, t[:, 0]) and np.array_equal(tr.x, t[:, 1])
    assert np.array_equal(tr.alpha_deg, t[:, 7]) and np.array_equal(tr.beta_deg, t[:, 8])
    assert "Flight(status='success'" in repr(f)


def test_flights_release_the_gil():
    ticks = []
    stop = threading.Event()

    def count():
        while not stop.is_set():
            ticks.append(time.perf_counter())

    model = gsashape.FlightModel(duration=8, threads=1)
    n = 40  # ~7 ms a flight: long enough for a busy machine to schedule the counter
    X = np.column_stack([np.linspace(0.2, 1, n), np.linspace(0.2, 1.8, n)])
    thread = threading.Thread(target=count)
    thread.start()
    try:
        start = time.perf_counter()
        Y = model(X)
        end = time.perf_counter()
    finally:
        stop.set()
        thread.join()
    assert Y.shape == (n, 2) and np.isfinite(Y).all()
    # Held GIL: no Python code can run during the call, so no tick can fall inside
    # it. Released: the counter runs on while C++ flies.
    during = [t for t in ticks if start < t < end]
    assert len(during) > 0, f"no Python ran during {end - start:.3f} s of flights"


def test_flight_model_progress_comes_from_worker_threads():
    calls = []
    X = np.array([[0.5, 1.0], [0.6, 1.2], [0.7, 0.9]])
    gsashape.FlightModel(duration=2, threads=2)(X, progress=lambda d, t: calls.append((d, t)))
    assert calls == [(1, 3), (2, 3), (3, 3)]


def test_identify_equals_the_program(cli):
    ref = cli("identify", "--mass", "0.5", "--length", "1.2")
    r = gsashape.identify(mass=0.5, length=1.2)
    for axis in ("alpha", "beta"):
        e, m = ref[axis], getattr(r, axis)
        assert (m.frequency_hz, m.damping_ratio, m.log_decrement, m.swings_used) == (
            e["frequency_hz"], e["damping_ratio"], e["log_decrement"], e["swings_used"])
    assert list(r.window_s) == ref["window_s"]
    assert len(r.modes) == 2 and r.modes[0].frequency_hz == ref["alpha"]["frequency_hz"]


def test_classic_shapers_equal_the_programs(cli):
    ref = cli("shapers", "--modes", PAPER_MODES)
    modes = [gsashape.Mode(0.56294, 0.033), gsashape.Mode(0.49667, 0.0711)]
    shapers = gsashape.classic_set(modes)
    assert list(shapers) == ["nonrobust", "robust", "minimax"]
    shapers["zvdd"] = gsashape.zvdd(modes)
    shapers["ei"] = gsashape.ei(modes, v_tol=0.05)
    for name, s in shapers.items():
        assert s.times.tolist() == ref[name]["times"], name
        assert s.amplitudes.tolist() == ref[name]["amplitudes"], name
        for m, e in zip(modes, ref[name]["modes"]):
            assert s.residual_vibration(m.frequency_hz, m.damping_ratio) == (
                e["residual_vibration_percent"])
    assert gsashape.zvd(modes) == shapers["robust"]
    # ZV cancels its design mode, and V is vectorised over frequency.
    zv = gsashape.zv((0.5, 0.05))
    v = zv.residual_vibration(np.array([0.5, 0.25]), 0.05)
    assert v[0] < 1e-12 and v[1] > 10
    assert gsashape.cascade([zv, gsashape.Shaper()]) == zv


def test_bad_flight_arguments_raise_value_error_naming_them(tmp_path):
    for kwargs, name in [
        (dict(mass=-1), "^mass"),
        (dict(length=0), "^length"),
        (dict(duration=-2), "duration"),
        (dict(rtol=0), "rtol"),
        (dict(trace_interval=-1), "^trace_interval"),
        (dict(shaper={"times": [0, 1]}), "^shaper"),
        (dict(shaper=tmp_path / "missing.json"), "missing.json"),
    ]:
        with pytest.raises(ValueError, match=name):
            gsashape.simulate(**kwargs)
    with pytest.raises(ValueError, match="amplitudes"):
        gsashape.Shaper([0, 1], [0.5, 0.6])
    with pytest.raises(ValueError, match="damping_ratio"):
        gsashape.Mode(0.5, 1.5)
    with pytest.raises(ValueError, match="^interpolation"):
        gsashape.identify(interpolation="fft")
    with pytest.raises(ValueError, match="input"):
        gsashape.FlightModel(inputs=["mass", "wind"])
    bad_config = tmp_path / "bad.toml"
    bad_config.write_text("[plant]\nmasss = 1\n")
    with pytest.raises(ValueError, match="masss"):
        gsashape.simulate(config=bad_config)
