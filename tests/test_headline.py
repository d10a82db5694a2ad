"""The headline table: numbers read from each kind of summary file, with scene, unit and
source, and the comparison of two runs."""

import json
import math

import pytest

from granseg import cli, headline, io
from granseg.errors import ParameterError


@pytest.fixture
def run(tmp_path):
    r = tmp_path / "results"
    io.write_text(json.dumps({"delta0_m": 0.0144, "repose_angle_deg": 24.3,
                              "kinematic_residual": 0.0099, "area_error": -0.0012,
                              "elements": 1389, "wall_time_s": 48.0, "flow_mode": "x"}),
                  r / "drum" / "flow" / "summary.json")
    io.write_text(json.dumps({"discharge_rate_kg_s": 0.358, "flow_mode_index": 0.0029,
                              "mass_balance_error": 0.0085, "end_reason": "residue"}),
                  r / "hopper55" / "flow" / "summary.json")
    io.write_text(json.dumps({"outlet_diameters_m": [0.02, 0.025],
                              "discharge_rates_kg_s": [0.196, 0.358],
                              "orifice_froude": [0.94, 0.98], "fitted_exponent": 2.31,
                              "C_at_exponent_2.5": 1.12}),
                  r / "hopper55" / "flow" / "beverloo.json")
    io.write_text(json.dumps({"S_opt": 0.002, "error_opt": 0.015, "errors": [0.2, 0.015]}),
                  r / "hopper55" / "calibration" / "calibration.json")
    io.write_text(json.dumps({"coarse_excess_mean_m": 0.76, "fines_excess_mean_m": None,
                              "grid_check": {"coarse_excess_mean_m": 0.74},
                              "order_sensitivity": {"fines_first": 15},
                              "coarse_drop": 0.02, "samples": [1, 2]}),
                  r / "figures" / "fig10_measures.json")
    io.write_csv([{"scene": "drum", "elements": 357, "difference_to_finer": 0.028},
                  {"scene": "drum", "elements": 632, "difference_to_finer": ""}],
                 r / "tables" / "table1.csv")
    io.write_csv([{"scheme": "muscl", "case": "logistic", "grid": 16, "error": 1e-3,
                   "observed_order": 2.1, "mass_error": -1e-15},
                  {"scheme": "muscl", "case": "logistic", "grid": 32, "error": 2.5e-4,
                   "observed_order": 2.1, "mass_error": 3e-15}],
                 r / "verification" / "ads.csv")
    return r


def test_collect_reads_each_kind_with_scene_unit_and_source(run):
    rows = headline.collect(sorted(run.rglob("*.json")) + sorted(run.rglob("*.csv")), root=run)
    got = {(r["quantity"], r["scene"]): r for r in rows}
    d0 = got[("flowing-layer depth delta0 at the drum centre", "drum")]
    assert d0["value"] == 0.0144 and d0["unit"] == "m"
    assert d0["source"].endswith("drum/flow/summary.json") and d0["kind"] == "result"
    assert got[("FEM wall time", "drum")]["kind"] == "timing"
    assert got[("steady discharge rate W", "hopper55")]["value"] == 0.358
    assert got[("Beverloo study: W at D0 = 25 mm", "hopper55")]["value"] == 0.358
    assert got[("calibrated percolation length S", "hopper55")]["value"] == 0.002
    when = "when: excess-weighted mean M/M_total of the coarse excess"
    assert got[(f"Fig. 10 {when}", "-")]["value"] == 0.76
    assert got[(f"Fig. 10 (2x finer ADS grid) {when}", "-")]["value"] == 0.74
    assert got[("Fig. 10 order over the S x D grid: fines first", "-")]["value"] == 15
    assert got[("Table 1: difference to the next finer level, 357 elements", "drum")][
        "value"] == 0.028
    assert got[("ADS verification logistic: error on the finest grid", "muscl")]["value"] == 2.5e-4
    assert got[("ADS verification logistic: largest mass error", "muscl")]["value"] == 3e-15
    # settings, None, strings and the drum keys a hopper summary does not hold give no rows
    assert not any("coarse_drop" in q or "fines excess" in q for q, _ in got)
    assert ("flowing-layer depth delta0 at the drum centre", "hopper55") not in got
    assert len(got) == len(rows)


def test_unknown_file_kind_is_refused(tmp_path):
    io.write_text("{}", tmp_path / "other.json")
    with pytest.raises(ParameterError, match="other.json"):
        headline.collect([tmp_path / "other.json"])


def test_compare_lists_what_moved_and_what_is_missing(run, tmp_path):
    rows = headline.collect(sorted(run.rglob("*.json")), root=run)
    a = tmp_path / "a.csv"
    io.write_csv(rows, a, columns=headline.COLUMNS)
    moved = [dict(r) for r in rows[1:]]
    moved[0]["value"] *= 1 + 1e-6  # beyond round-off
    moved[1]["value"] *= 1 + 1e-13  # round-off
    b = tmp_path / "b.csv"
    io.write_csv(moved, b, columns=headline.COLUMNS)
    diff = headline.compare(headline.read(a), headline.read(b))
    assert {d["quantity"] for d in diff} == {rows[0]["quantity"], rows[1]["quantity"]}
    gone = next(d for d in diff if d["quantity"] == rows[0]["quantity"])
    assert math.isnan(gone["new"])
    assert cli.main(["headline", str(a), str(b)]) == 1
    assert cli.main(["headline", str(a), str(a)]) == 0
    # run times differ between any two runs: compared only when asked
    timed = [dict(r) for r in rows]
    t = next(r for r in timed if r["kind"] == "timing")
    t["value"] *= 2
    assert headline.compare(rows, timed) == []
    assert [d["quantity"] for d in headline.compare(rows, timed, timings=True)] == [
        t["quantity"]]
