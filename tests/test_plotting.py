"""Figure functions on a tiny synthetic concentration dataset.

The synthetic drum field is c_s = -y/R0 inside the lower half-disk (0 at the free surface y = 0,
1 at the bottom wall) and NaN outside, so the centre-line profile is known exactly:
c_s(delta/R0) = -delta/R0 at every material cell centre.
"""

import numpy as np
import pytest
import xarray as xr

from granseg.errors import ContractError
from granseg.plotting import drum, profiles, save_figure, verification

R = 0.075


def synthetic(n=24, times=(0.0, 1.0, 2.0), shift=0.0):
    x = -R + (np.arange(n) + 0.5) * 2 * R / n
    y = -R + (np.arange(n) + 0.5) * 2 * R / n
    X, Y = np.meshgrid(x, y)
    inside = (X**2 + Y**2 < R**2) & (Y < 0)
    c = np.where(inside, np.clip(-Y / R + shift, 0, 1), np.nan)
    data = np.stack([np.where(inside, 0.5, np.nan)] + [c] * (len(times) - 1))
    return xr.Dataset(
        {"concentration_small": (("time", "y", "x"), data)},
        coords={"time": np.asarray(times, float), "x": x, "y": y},
    )


def is_png(path):
    return path.read_bytes()[:8] == b"\x89PNG\r\n\x1a\n"


def test_centre_line_recovers_exact_profile():
    z, c, t = profiles.centre_line(synthetic(), R)
    assert t == 2.0
    assert z[0] == pytest.approx(-1 / 24, rel=1e-12)  # first cell centre, dy/2 = R/24 deep
    assert np.all(np.diff(z) < 0)  # from the surface downwards
    np.testing.assert_allclose(c, -z, atol=1e-12)
    z0, c0, t0 = profiles.centre_line(synthetic(), R, time=0.0)
    assert t0 == 0.0 and np.allclose(c0, 0.5)


def test_centre_line_normal_to_a_tilted_surface():
    """Surface y = x tan(25 deg) through the axis, c_s = depth below it over R0: the line normal
    to the surface recovers c_s = -delta/R0 (bilinear interpolation of a linear field is exact)."""
    n, theta = 120, np.deg2rad(25.0)
    x = -R + (np.arange(n) + 0.5) * 2 * R / n
    X, Y = np.meshgrid(x, x)
    depth = X * np.sin(theta) - Y * np.cos(theta)
    inside = (X**2 + Y**2 < R**2) & (depth > 0)
    c = np.where(inside, depth / R, np.nan)
    ds = xr.Dataset({"concentration_small": (("y", "x"), c)}, coords={"x": x, "y": x})
    assert np.rad2deg(profiles.surface_angle(ds, R)) == pytest.approx(25.0, abs=1.0)
    z, cs, _ = profiles.centre_line(ds, R, angle=theta)
    assert z[0] > -0.05 and z[-1] < -0.95
    np.testing.assert_allclose(cs, -z, atol=1e-9)
    z, cs, _ = profiles.centre_line(ds, R)  # estimated angle: close, not exact
    np.testing.assert_allclose(cs, -z, atol=0.02)
    start, end = profiles.centre_line_path(ds, R, angle=theta)
    np.testing.assert_allclose(start, 0.0, atol=1e-9)  # the surface passes through the axis
    np.testing.assert_allclose(end, R * np.array([np.sin(theta), -np.cos(theta)]))
    fig = drum.figure_05(ds.expand_dims(time=[1.0]), [1.0], R)
    assert fig.axes[0].lines[-1].get_xdata()[-1] == pytest.approx(R * 1e3 * np.sin(theta), abs=1)


def test_figures_written_as_png_and_pdf(tmp_path):
    ds = synthetic()
    targets = {
        "fig05": drum.figure_05(ds, [0.0, 1.0, 2.0], R),
        "fig06": drum.figure_06(ds, R),
        "fig07": drum.figure_07([(8e-6, ds), (16e-6, synthetic(shift=0.1))],
                                [(0.29e-3, ds)], R),
    }
    for name, fig in targets.items():
        png, pdf = tmp_path / f"{name}.png", tmp_path / f"{name}.pdf"
        assert save_figure(fig, png, pdf, dpi=40) == [png, pdf]
        assert is_png(png) and pdf.read_bytes()[:5] == b"%PDF-"
    assert not list(tmp_path.glob(".*.tmp"))


def test_figure_06_says_reference_missing_or_overlays_it(tmp_path):
    fig = drum.figure_06(synthetic(), R)
    texts = [t.get_text() for t in fig.axes[0].texts]
    assert drum.NO_REFERENCE in texts
    ref = tmp_path / "ref.csv"
    ref.write_text("# source: synthetic test values\ndelta_over_R0,c_small\n-0.1,0.2\n-0.5,0.6\n")
    fig = drum.figure_06(synthetic(), R, profiles.read_reference(ref))
    assert drum.NO_REFERENCE not in [t.get_text() for t in fig.axes[0].texts]
    assert len(fig.axes[0].lines) == 2


def test_reference_without_provenance_is_rejected(tmp_path):
    ref = tmp_path / "ref.csv"
    ref.write_text("delta_over_R0,c_small\n-0.1,0.2\n")
    with pytest.raises(ContractError, match="provenance"):
        profiles.read_reference(ref)


def test_save_figure_leaves_nothing_on_failure(tmp_path):
    fig = drum.figure_06(synthetic(), R)
    with pytest.raises(ValueError):
        save_figure(fig, tmp_path / "bad.notaformat")
    assert list(tmp_path.iterdir()) == []


def test_grid_dependence_zero_for_same_field_and_positive_otherwise():
    coarse, fine = synthetic(n=12), synthetic(n=24)
    rows = profiles.grid_dependence([coarse, fine], [0.5, 1.0], R)
    assert [r["nx"] for r in rows] == [12, 24]
    # a linear profile is interpolated exactly
    assert rows[0]["mean_abs_diff"] == pytest.approx(0.0, abs=1e-12)
    assert rows[1]["mean_abs_diff"] == 0.0
    rows = profiles.grid_dependence([synthetic(n=12, shift=0.05), fine], [0.5, 1.0], R)
    assert rows[0]["mean_abs_diff"] > 0.01 and rows[0]["mean_rel_diff_percent"] > 1


def test_verification_figure_from_table(tmp_path):
    csv = tmp_path / "ads.csv"
    lines = ["scheme,case,grid,error,observed_order,mass_error,wall_time_s"]
    for n in (16, 32, 64):
        lines.append(f"lw,logistic,{n},{1.0 / n**2},2.0,1e-15,{n * 1e-3}")
        lines.append(f"upwind,logistic,{n}x2,{1.0 / n},,1e-15,{n * 5e-4}")
    lines.append("lw,closed-vessel,32x32,1e-15,,1e-16,0.01")
    csv.write_text("\n".join(lines) + "\n")
    rows = verification.read_table(csv)
    assert verification.grid_size("64x2") == 64.0 and verification.grid_size(32) == 32.0
    fig = verification.figure_verification(rows)
    top, bottom = fig.axes  # one column: the one refined case
    assert len(top.lines) == 2 and len(bottom.lines) == 2  # one refined case, two schemes
    assert any("closed-vessel" in t.get_text() for t in fig.texts)
    png = tmp_path / "v.png"
    save_figure(fig, png)
    assert is_png(png)


def test_run_summary_of_synthetic_profile():
    ds = synthetic()
    ds.attrs["fines_relative_change"] = 1e-16
    s = profiles.run_summary(ds, R)
    assert s["t_s"] == 2.0
    assert s["c_surface"] == pytest.approx(1 / 24) and s["c_wall"] == pytest.approx(23 / 24)
    assert s["c_max"] == s["c_wall"] and s["delta_over_R0_at_max"] == pytest.approx(-23 / 24)
    assert s["fines_relative_change"] == 1e-16 and np.isnan(s["wall_time_s"])
