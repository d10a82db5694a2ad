"""The drum's eta_min calibration (granseg.fem.drum_calibration) on stand-in delta0(eta_min)
curves: the root find reaches the target, uses the coarse stage to save fine solves, survives a
failed solve and reports what it could not reach."""

import json

import numpy as np
import pytest

from granseg.errors import ConvergenceError, ParameterError
from granseg.fem import drum
from granseg.fem import drum_calibration as dc

TARGET = 14.8e-3


def curve(offset=-0.6e-3, fail_below=None):
    """delta0(eta_min) rising like the FEM's (about 11 mm as eta_min -> 0, 14-15 mm at 0.1 Pa s),
    the fine mesh ``offset`` (m) below the coarse one; solves below ``fail_below`` fail."""
    calls = []

    def solve(p, progress=None):
        calls.append((p.size_surface, p.viscosity_min, p.warm_start_size))
        if fail_below is not None and p.viscosity_min < fail_below:
            raise ConvergenceError("no convergence")
        d = 11e-3 + 12e-3 * np.sqrt(p.viscosity_min)
        return d + (offset if p.size_surface < 0.005 else 0.0)

    return solve, calls


def test_two_stage_root_find_meets_the_target_with_few_fine_solves():
    solve, calls = curve()
    s = dc.CalibrationSettings(target=TARGET, initial=(0.08, 0.1), coarse_size=0.006)
    r = dc.calibrate_viscosity_floor(drum.DrumParameters(), s, solve=solve)
    assert r["converged"] and abs(r["delta0_m"] / TARGET - 1) <= s.rtol
    assert r["fine_solves"] <= 3 and r["coarse_solves"] >= 2
    # the coarse stage runs without a warm start on the coarse mesh; the fine keeps the run's
    assert all(c[2] is None for c in calls if c[0] == 0.006)
    assert all(c[0] == 0.003 and c[2] == 0.006 for c in calls if c[0] != 0.006)
    exact = ((TARGET + 0.6e-3 - 11e-3) / 12e-3) ** 2
    assert r["viscosity_min_Pa_s"] == pytest.approx(exact, rel=0.05)
    assert len(r["evaluations"]) == r["coarse_solves"] + r["fine_solves"]
    json.dumps(r)  # the rule writes it as JSON


def test_single_stage_when_there_is_no_coarser_mesh():
    solve, calls = curve()
    p = drum.DrumParameters(size_surface=0.008, warm_start_size=None)
    s = dc.CalibrationSettings(target=TARGET, coarse_size=None, rtol=0.005, max_fine=6)
    r = dc.calibrate_viscosity_floor(p, s, solve=solve)
    assert r["coarse_solves"] == 0 and r["converged"]
    assert {c[0] for c in calls} == {0.008}


def test_a_failed_solve_is_recorded_and_stepped_back_from():
    solve, _ = curve(offset=0.0, fail_below=0.05)
    s = dc.CalibrationSettings(target=13.8e-3, initial=(0.1, 0.2), bounds=(0.03, 1.0),
                               coarse_size=None, rtol=0.01, max_fine=8)
    r = dc.calibrate_viscosity_floor(drum.DrumParameters(), s, solve=solve)
    assert any(e["status"] != "ok" for e in r["evaluations"])
    assert r["converged"] and r["viscosity_min_Pa_s"] >= 0.05


def test_an_unreachable_target_is_reported_not_converged():
    solve, _ = curve(offset=0.0)
    s = dc.CalibrationSettings(target=30e-3, bounds=(0.03, 0.5), coarse_size=None, max_fine=4)
    r = dc.calibrate_viscosity_floor(drum.DrumParameters(), s, solve=solve)
    assert not r["converged"] and r["viscosity_min_Pa_s"] == pytest.approx(0.5)


def test_every_solve_failing_raises():
    solve, _ = curve(fail_below=10.0)
    s = dc.CalibrationSettings(target=TARGET, coarse_size=None)
    with pytest.raises(ConvergenceError):
        dc.calibrate_viscosity_floor(drum.DrumParameters(), s, solve=solve)


@pytest.mark.parametrize("bad", [{"target": 0.0}, {"initial": (0.1, 0.1)},
                                 {"initial": (0.01, 0.1)}, {"rtol": 1.5}, {"max_fine": 0}])
def test_bad_settings_one_line_error(bad):
    with pytest.raises(ParameterError):
        dc.CalibrationSettings(**{"target": TARGET, **bad})


def test_settings_from_config_and_calibrated_overrides(tmp_path):
    s = dc.settings_from_config({"enabled": True, "target": None, "initial": [0.08, 0.1]},
                                TARGET, 0.006)
    assert s.target == TARGET and s.coarse_size == 0.006 and s.initial == (0.08, 0.1)
    path = tmp_path / "cal.json"
    path.write_text(json.dumps({"viscosity_min_Pa_s": 0.123}))
    o = dc.calibrated_overrides({"viscosity_min": 0.1, "size_surface": 0.003}, [str(path)])
    assert o == {"viscosity_min": 0.123, "size_surface": 0.003}
    assert dc.calibrated_overrides({"viscosity_min": 0.1}, []) == {"viscosity_min": 0.1}


def test_a_first_guess_inside_the_tolerance_costs_one_solve():
    solve, calls = curve(offset=0.0)
    eta = ((TARGET - 11e-3) / 12e-3) ** 2
    s = dc.CalibrationSettings(target=TARGET, initial=(eta * 1.01, 0.2), coarse_size=None)
    r = dc.calibrate_viscosity_floor(drum.DrumParameters(), s, solve=solve)
    assert r["converged"] and len(calls) == 1


def test_calibration_figure_marks_every_solve_and_the_root():
    import matplotlib

    matplotlib.use("Agg")
    from granseg.plotting import drum_calibration as plot

    solve, _ = curve()
    r = dc.calibrate_viscosity_floor(drum.DrumParameters(), dc.CalibrationSettings(
        target=TARGET, coarse_size=0.006), solve=solve)
    fig = plot.figure_calibration(json.loads(json.dumps(r)))
    ax = fig.axes[0]
    assert len(ax.texts) == len(r["evaluations"])  # each solve numbered
    assert "calibrated eta_min" in " ".join(t.get_text() for t in ax.get_legend().get_texts())


def test_progress_follows_the_plan_of_solves_and_only_rises():
    """The usual 3 coarse + 2 fine solves are weighted by element count (fine 4x a 6 mm coarse
    solve on the 3 mm mesh): each reported step stays small, the fraction rises to 100 %."""
    from granseg.progress import LINE, Progress

    solve, calls = curve()
    lines = []
    s = dc.CalibrationSettings(target=TARGET, initial=(0.08, 0.1), coarse_size=0.006)
    dc.calibrate_viscosity_floor(drum.DrumParameters(), s, solve=solve,
                                 progress=Progress(lines.append, every=0.0))
    fr = [float(m.group("pct")) / 100 for m in map(LINE.search, lines) if m]
    assert len(fr) == len(calls) and fr == sorted(fr)
    steps = np.diff([0.0] + fr)
    levels = [c[0] for c in calls]
    if levels == [0.006] * 3 + [0.003] * 2:  # the planned sequence: weights 1/4 and 1
        np.testing.assert_allclose(steps, [0.25 / 2.75] * 3 + [1 / 2.75] * 2, atol=1e-3)
    assert fr[-1] == pytest.approx(1.0, abs=1e-3)  # its last fine solve is the planned last
    assert max(steps) < 0.5
