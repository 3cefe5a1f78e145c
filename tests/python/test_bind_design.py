"""gsashape.design (apps/python/bind_design.cpp): apps' design run, as objects."""
import pytest

import gsashape

# A small budget: 3 x 3 Gauss nodes per estimate, a few estimates, no check, no
# comparison table, short flights. Enough to exercise the whole pipeline.
SMALL = ["--impulses", "4", "--nodes", "3", "--max-evaluations", "8", "--random-starts", "0",
         "--start", "nonrobust", "--check", "none", "--no-comparison", "--horizon", "6",
         "--modes", "0.56294:0.033,0.49667:0.0711"]
SMALL_KW = dict(impulses=4, nodes=3, max_evaluations=8, random_starts=0, start="nonrobust",
                check="none", comparison=False, horizon=6,
                modes=[gsashape.Mode(0.56294, 0.033), gsashape.Mode(0.49667, 0.0711)])


def without_times(j):
    """The result without its wall-clock times, the only thing two runs may differ in."""
    if isinstance(j, dict):
        return {k: without_times(v) for k, v in j.items() if not k.startswith("wall_time")}
    if isinstance(j, list):
        return [without_times(v) for v in j]
    return j


def test_design_equals_the_program_bit_for_bit(cli):
    ref = cli("design", *SMALL)
    stages = []
    d = gsashape.design(**SMALL_KW, progress=lambda stage, done, total: stages.append(stage))
    assert without_times(d.json) == without_times(ref)
    assert d.shaper.times.tolist() == ref["shaper"]["times"]
    assert d.shaper.amplitudes.tolist() == ref["shaper"]["amplitudes"]
    assert d["objective"]["value"] == ref["objective"]["value"] == d.objective
    assert 2 < d.evaluations <= 8 and stages, stages
    assert "DesignResult(objective=" in repr(d)


def test_gradients_keyword_is_the_programs_flag(cli):
    ref = cli("design", *SMALL, "--gradients", "differences")
    d = gsashape.design(**SMALL_KW, gradients="differences")
    assert without_times(d.json) == without_times(ref)
    assert d["gradients"] == "differences"


def test_bad_design_arguments_name_the_keyword():
    for kwargs, name in [
        (dict(impulses=1), "^impulses = 1"),
        (dict(estimator="magic"), "^estimator"),
        (dict(check="eyeball"), "^check"),
        (dict(check_flights=3), "^check_flights"),
        (dict(duration="long"), "^duration"),
        (dict(shapley_limits=["length:alpha"]), "shapley_limits"),
        (dict(mass=(1, 0.2)), "mass"),
        (dict(gradients="adjoint"), "^gradients"),
    ]:
        with pytest.raises(ValueError, match=name):
            gsashape.design(**kwargs)


def test_a_shaper_start_is_the_programs_start_file(cli, tmp_path):
    start = gsashape.zv([(0.56294, 0.033), (0.49667, 0.0711)])
    start.save(tmp_path / "zv.json")
    flags = [f for f in SMALL]
    flags[flags.index("nonrobust")] = str(tmp_path / "zv.json")
    ref = cli("design", *flags)
    d = gsashape.design(**{**SMALL_KW, "start": start})
    a, b = without_times(d.json), without_times(ref)
    a.pop("start"), b.pop("start")  # the file's path: a temporary one from Python
    assert a == b
