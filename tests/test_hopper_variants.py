"""Order measures of a hopper discharge (granseg.hopper_variants) on a synthetic result whose
outflow turns from coarse-rich to fines-rich."""

import csv

import numpy as np
import pytest
from test_hopper_ads import _discharge

from granseg import hopper_variants


def test_order_measures_of_a_coarse_first_discharge(tmp_path):
    ds = _discharge(0.9974)  # outflow fines 0.05 -> 0.15 around x_f = 0.1
    ds.attrs["fines_relative_change"] = 1e-15
    r = hopper_variants.order_measures(ds, 0.05)
    assert r["first"] == "coarse"
    assert r["coarse_excess_mean_m"] < 0.5 < r["fines_excess_mean_m"]
    # the first sample (0..0.05) is the least fines-rich; each output interval (0.0249 wide)
    # carries the fines fraction at its end, 0.05 + 0.1 m: x_i = 0.05375 = 0.5375 x_f
    assert r["max_abs_deviation_before_half"] == pytest.approx(0.4625, abs=1e-3)
    assert r["samples_cover"] == pytest.approx(0.9974)
    assert r["clipped_steps"] == 0
    path = hopper_variants.write_table([{**r, "scene": "h", "scheme": "s"}], tmp_path / "t.csv")
    row = next(csv.DictReader(open(path)))
    assert list(row) == list(hopper_variants.COLUMNS) and row["first"] == "coarse"


def test_no_segregation_has_no_order():
    ds = _discharge(0.99)
    ds["discharged_fines_fraction"] = ds["discharged_fines_fraction"] * 0 + 0.1
    ds.attrs["fines_relative_change"] = 0.0
    r = hopper_variants.order_measures(ds, 0.05)
    assert r["first"] == "none" and np.isclose(r["max_abs_deviation_before_half"], 0.0)
