"""Order measures of a hopper discharge (granseg.hopper_variants) on a synthetic result whose
outflow turns from coarse-rich to fines-rich; the heap-filled run; a variant's row (the rule's
script on a small emptying vessel); the table's added columns; the companion figure of Fig. 10."""

import csv
import json
import runpy
from pathlib import Path
from types import SimpleNamespace

import numpy as np
import pytest
from test_hopper_ads import _discharge
from test_hopper_ads_solver import funnel_vessel

from granseg import config as gconfig
from granseg import filling, hopper_ads, hopper_variants
from granseg import io as gio
from granseg.errors import ParameterError

ROOT = Path(__file__).resolve().parents[1]


def test_order_measures_of_a_coarse_first_discharge(tmp_path):
    ds = _discharge(0.9974)  # outflow fines 0.05 -> 0.15 around x_f = 0.1
    ds.attrs.update(fines_relative_change=1e-15, large_relative_change=-2e-15)
    r = hopper_variants.order_measures(ds, 0.05)
    assert r["first"] == "coarse"
    assert r["coarse_excess_mean_m"] < 0.5 < r["fines_excess_mean_m"]
    # the first sample (0..0.05) is the least fines-rich; each output interval (0.0249 wide)
    # carries the fines fraction at its end, 0.05 + 0.1 m: x_i = 0.05375 = 0.5375 x_f
    assert r["max_abs_deviation_before_half"] == pytest.approx(0.4625, abs=1e-3)
    assert r["samples_cover"] == pytest.approx(0.9974)
    assert r["clipped_steps"] == 0 and r["coarse_relative_change"] == -2e-15
    # the sample curve travels with the row (the figure needs no concentration file)
    assert r["samples"]["m_end"][-1] == pytest.approx(0.9974)
    assert len(r["samples"]["fines_ratio"]) == len(r["samples"]["m_start"]) == 20
    path = hopper_variants.write_table([{**r, "scene": "h", "scheme": "s"}], tmp_path / "t.csv")
    row = next(csv.DictReader(open(path)))
    assert list(row) == list(hopper_variants.COLUMNS) and row["first"] == "coarse"


def test_no_segregation_has_no_order():
    ds = _discharge(0.99)
    ds["discharged_fines_fraction"] = ds["discharged_fines_fraction"] * 0 + 0.1
    ds.attrs.update(fines_relative_change=0.0, large_relative_change=0.0)
    r = hopper_variants.order_measures(ds, 0.05)
    assert r["first"] == "none" and np.isclose(r["max_abs_deviation_before_half"], 0.0)


@pytest.fixture(scope="module")
def vessel():
    return funnel_vessel(t_last=6.0)


def test_heap_filled_run_conserves_and_starts_from_the_stratified_load(vessel):
    fill = {"model": "heap", "amplitude": 0.5}
    ds = hopper_variants.run_discharge(vessel, diffusivity=1e-8, percolation_length=1e-3,
                                       initial_fines=0.2, fill=fill, output_every=0.1)
    assert abs(ds.attrs["fines_relative_change"]) < 1e-12
    assert abs(ds.attrs["large_relative_change"]) < 1e-12
    assert ds.attrs["initial_fill"] == "heap (a = 0.5)" and ds.attrs["initial_fines"] == 0.2
    mf = vessel.material_fraction.values[0]
    want = filling.heap_fill(mf, vessel.x.values, mean=0.2, amplitude=0.5)
    c0 = ds.concentration_small.isel(time=0).values
    on = mf >= 0.5
    np.testing.assert_allclose(c0[on], want[on], rtol=0, atol=1e-14)
    assert c0[on].max() > 0.28 and c0[on].min() < 0.13  # stratified, not the mean 0.2
    # the load holds x_f exactly (r-weighted), so the excesses are measured against it
    w = mf * vessel.x.values[None, :]
    assert np.sum(w * np.nan_to_num(c0)) / np.sum(w) == pytest.approx(0.2, rel=1e-12)


def test_a_fill_with_a_given_fines_field_is_refused(vessel):
    with pytest.raises(ParameterError, match="fill"):
        hopper_variants.run_discharge(vessel, diffusivity=1e-8, percolation_length=0.0,
                                      initial_fines=np.full((2, 2), 0.1), output_every=0.1,
                                      fill={"model": "heap", "amplitude": 0.5})


def test_well_mixed_variant_run_is_the_pipelines_run_and_the_shear_option_reaches_the_solver(
        vessel):
    kw = {"diffusivity": 1e-8, "percolation_length": 1e-3, "initial_fines": 0.2,
          "output_every": 0.1}
    base = hopper_ads.run_discharge(vessel, **kw)
    same = hopper_variants.run_discharge(vessel, fill={"model": "well_mixed"}, **kw)
    np.testing.assert_array_equal(same.discharged_fines_fraction, base.discharged_fines_fraction)
    assert same.attrs["initial_fill"] == "well-mixed" and same.attrs["shear"] == "dvx_dy"
    inv = hopper_variants.run_discharge(vessel, shear="magnitude", **kw)
    assert inv.attrs["shear"] == "magnitude"
    assert not np.allclose(inv.discharged_fines_fraction, base.discharged_fines_fraction)


def test_a_heap_fill_alone_sends_the_fines_out_first_from_a_centre_draining_vessel(vessel):
    """No percolation (S = 0): the well-mixed load has no order, the heap-filled one (fines on
    the axis, where the outlet draws first) sends its fines excess out first."""
    rows = {}
    for name, fill in (("mixed", None), ("heap", {"model": "heap", "amplitude": 0.5})):
        ds = hopper_variants.run_discharge(vessel, diffusivity=1e-8, percolation_length=0.0,
                                           initial_fines=0.2, fill=fill, output_every=0.1)
        rows[name] = hopper_variants.order_measures(ds, 0.05)
    assert rows["mixed"]["first"] == "none"
    assert rows["heap"]["first"] == "fines"


def _run_variant_script(tmp_path, flow_path, variant, diffusivity):
    """The variant's job, on the projection its workflow rule reads (rule
    project_hopper_flow's script, for the variant's balance)."""
    out = tmp_path / variant["name"]
    cal = tmp_path / "calibration.json"
    cal.write_text(json.dumps({"S_opt": 1e-3}))
    proj = out / "projection.npz"
    runpy.run_path(str(ROOT / "workflow" / "scripts" / "project_hopper_flow.py"),
                   init_globals={"snakemake": SimpleNamespace(
                       log=[str(out / "projection.log")], config={},
                       input=SimpleNamespace(flow=str(flow_path)),
                       output=SimpleNamespace(projection=str(proj)),
                       wildcards=SimpleNamespace(geometry=variant["geometry"], coarsen="1"))})
    sm = SimpleNamespace(
        log=[str(out / "log.txt")], config={},
        input=SimpleNamespace(flow=str(flow_path), calibration=str(cal), projection=str(proj)),
        output=SimpleNamespace(order=str(out / "order.json"), record=str(out / "order.yaml")),
        wildcards=SimpleNamespace(scene="vessel", variant=variant["name"]),
        params={"variant": {k: v for k, v in variant.items() if k != "name"},
                "default_scheme": None, "diffusivity": diffusivity, "initial_fines": 0.2,
                "sample_fraction": 0.05, "output_every": 0.1, "code": "test"})
    runpy.run_path(str(ROOT / "workflow" / "scripts" / "run_hopper_order_variant.py"),
                   init_globals={"snakemake": sm})
    return json.loads((out / "order.json").read_text())


def test_a_variant_row_records_its_ingredients(tmp_path, vessel):
    flow = gio.write_netcdf(vessel, tmp_path / "fields.nc") or tmp_path / "fields.nc"
    heap = _run_variant_script(tmp_path, flow, {
        "name": "heap-invariant", "scheme": "upwind", "geometry": "planar", "fill": "heap",
        "heap_amplitude": 0.4, "shear": "magnitude", "diffusivity": "config"},
        {"model": "config", "value": 1e-8})
    assert heap["fill"] == "heap (a = 0.4)" and heap["heap_amplitude"] == 0.4
    assert heap["shear"] == "magnitude" and "sqrt(2 D:D)" in heap["flux"]
    assert "D constant" in heap["flux"] and heap["diffusivity_model"] == "config"
    assert heap["scheme"] == "upwind" and heap["balance"] == "planar"
    assert heap["diffusivity_m2_per_s"] == 1e-8 and heap["percolation_length_m"] == 1e-3
    field = _run_variant_script(tmp_path, flow, {
        "name": "dfield", "scheme": None, "geometry": "axisymmetric", "fill": "well_mixed",
        "heap_amplitude": None, "shear": "dvx_dy", "diffusivity": "shear_field"},
        {"model": "shear_field", "coefficient": 0.1, "diameter": 1e-3, "gamma_min": 0.1})
    assert field["fill"] == "well-mixed" and field["heap_amplitude"] == 0.0
    assert "|dv_x/dy|" in field["flux"] and "A gamma(x, t) d^2" in field["flux"]
    assert field["diffusivity_model"] == "shear_field" and "field" in field["diffusivity_source"]
    for r in (heap, field):
        assert hopper_variants.conserved(r)
        assert set(hopper_variants.COLUMNS) - {"order_gap", "best_match", "species_conserved",
                                               "m_slope_reaches_repose", "max_surface_slope_deg",
                                               "repose_angle_deg"} <= set(r)


def _row(scene, variant, mf, mc, first=None, **kw):
    return {"scene": scene, "variant": variant, "fines_excess_mean_m": mf,
            "coarse_excess_mean_m": mc, "first": first or ("fines" if mf < mc else "coarse"),
            "fines_relative_change": 1e-15, "coarse_relative_change": -1e-15,
            "samples": {"m_start": [0.0, 0.5], "m_end": [0.5, 0.98],
                        "fines_ratio": [1.0 + (mc - mf), 1.0 - (mc - mf)]}, **kw}


DIAGNOSIS = {"h15": {"m_slope_reaches_repose": None, "max_surface_slope_deg": 16.4,
                     "repose_angle_deg": 17.5},
             "h55": {"m_slope_reaches_repose": 0.47, "max_surface_slope_deg": 26.5,
                     "repose_angle_deg": 17.5}}


def test_table_adds_repose_conservation_and_the_best_match(tmp_path):
    rows = [_row("h15", "paper", 0.64, 0.76), _row("h15", "heap", 0.40, 0.80),
            _row("h15", "flux", 0.70, 0.72), _row("h55", "paper", 0.90, 0.60),
            _row("h55", "heap", 0.80, 0.55, coarse_relative_change=3e-11),
            _row("h55", "flat", 0.5, 0.5, first="none")]
    out = hopper_variants.table_rows(rows, DIAGNOSIS, "paper")
    path = hopper_variants.write_table(out, tmp_path / "t.csv")
    table = list(csv.DictReader(open(path)))
    assert list(table[0]) == list(hopper_variants.COLUMNS)
    by = {(r["scene"], r["variant"]): r for r in table}
    # 15 deg: no coarse-first variant; the best is the least fines-first (gap -0.02)
    assert by["h15", "flux"]["best_match"] == "True" and by["h15", "heap"]["best_match"] == "False"
    assert by["h15", "paper"]["best_match"] == "False"  # the reference is never its own match
    assert by["h55", "heap"]["best_match"] == "True"  # the flat run has no order
    assert float(by["h55", "heap"]["order_gap"]) == pytest.approx(0.25)
    assert by["h15", "paper"]["m_slope_reaches_repose"] == "never"
    assert float(by["h55", "paper"]["m_slope_reaches_repose"]) == 0.47
    assert by["h55", "paper"]["repose_angle_deg"] == "17.5"
    assert by["h55", "heap"]["species_conserved"] == "False"  # coarse drifts by 3e-11
    assert by["h55", "paper"]["species_conserved"] == "True"
    with pytest.raises(ParameterError, match="no scene 'h15'"):
        hopper_variants.table_rows(rows, {"h55": DIAGNOSIS["h55"]}, "paper")


def test_companion_figure_builds_from_small_rows(tmp_path):
    from granseg.plotting import hopper_variants as plot
    from granseg.plotting import save_figure

    rows = [_row("h15", "paper", 0.64, 0.76), _row("h15", "heap", 0.40, 0.80),
            _row("h15", "flux", 0.70, 0.72), _row("h55", "paper", 0.90, 0.60),
            _row("h55", "heap", 0.80, 0.55)]
    best = hopper_variants.best_match(rows, "paper")
    assert best == {"h15": "flux", "h55": "heap"}
    fig = plot.figure_order_variants(rows, ["h15", "h55"], "paper", best)
    labels = [t.get_text() for ax in fig.axes for t in ax.get_legend().get_texts()]
    assert sum("[paper's model]" in t for t in labels) == 2
    assert any(t.startswith("flux: fines first") and "[closest to coarse first]" in t
               for t in labels)
    assert any(t.startswith("heap: coarse first") and "[best match]" in t for t in labels)
    written = save_figure(fig, tmp_path / "f.png", tmp_path / "f.pdf", dpi=40)
    assert all(p.stat().st_size > 1000 for p in written)


@pytest.mark.parametrize(("key", "value", "words"), [
    ("order_variants.dfield-axi.scenes", ["drum"], ["dfield-axi.scenes", "'drum'", "paper hopper"]),
    ("order_reference", "paper", ["order_reference", "'paper'"]),
    ("order_reference", "invariant-axi", ["order_reference", "'invariant-axi'", "hopper55"]),
    ("heap_fill", None, ["heap-axi.fill", "heap_fill.amplitude"]),
])
def test_order_variant_cross_key_rules_name_the_bad_value(key, value, words):
    cfg = gconfig.load()
    hopper_variants.check_config(cfg)  # the shipped configuration passes
    node = cfg["hopper_segregation"]
    *head, last = key.split(".")
    for k in head:
        node = node[k]
    node[last] = value
    with pytest.raises(ParameterError) as info:
        hopper_variants.check_config(cfg)
    assert "\n" not in str(info.value) and all(w in str(info.value) for w in words)
