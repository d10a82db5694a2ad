"""FEM report helpers: the Fig. 4 CSV reader, Table 1 and summary rows, table figures."""

import json

import matplotlib

matplotlib.use("Agg")

import numpy as np  # noqa: E402
import pytest  # noqa: E402

from granseg.fem import drum  # noqa: E402
from granseg.plotting import fem  # noqa: E402


def test_surface_velocity_csv_round_trip_and_figure(tmp_path):
    path = tmp_path / "surface_velocity.csv"
    x = np.linspace(-0.07, 0.07, 5)
    u_lens = drum.lens_surface_velocity(x, 0.0144, 0.075, 0.75)
    path.write_text(
        "# delta0_fem_m=0.0144, delta0_reference_m=0.0148, half_length_m=0.075\n"
        "x_m,u_s_fem_m_s,u_s_lens_fem_delta0_m_s,u_s_lens_reference_m_s\n"
        + "".join(f"{a},{0.9 * b},{b},{1.01 * b}\n" for a, b in zip(x, u_lens, strict=True)))
    d = fem.read_surface_velocity(path)
    assert d["delta0_fem_m"] == 0.0144 and d["delta0_reference_m"] == 0.0148
    np.testing.assert_allclose(d["u_s_lens_fem_delta0_m_s"], u_lens)
    fig = fem.figure_04(d, eta_min=0.1)
    texts = [t.get_text() for t in fig.axes[0].texts]
    assert any("not available" in t for t in texts)
    labels = fig.axes[0].get_legend_handles_labels()[1]
    assert any("14.4 mm (FEM)" in s for s in labels) and any("14.8 mm (DEM)" in s for s in labels)


def test_table1_rows_in_display_units_and_blank_finest():
    rows = [{"scene": "drum", "element_size_m": "0.006", "elements": "357",
             "wall_time_s": "24.0", "difference_to_finer": "0.0276", "compared": "",
             "delta0_m": "0.0150", "discharge_rate_kg_s": ""},
            {"scene": "drum", "element_size_m": "0.003", "elements": "1389",
             "wall_time_s": "140.2", "difference_to_finer": "", "compared": "",
             "delta0_m": "0.0143", "discharge_rate_kg_s": ""}]
    out = fem.table_01_rows(rows)
    assert out[0]["size"] == "6.00" and out[0]["diff"] == "2.76" and out[0]["delta0"] == "15.00"
    assert out[1]["diff"] == "" and out[1]["W"] == ""
    fig = fem.table_figure(out, fem.TABLE_01_COLUMNS, "Table 1")
    assert fig.axes[0].tables


def test_summary_rows_show_eta_min_and_scaled_values(tmp_path):
    path = tmp_path / "summary.json"
    path.write_text(json.dumps({"delta0_m": 0.01436, "kinematic_residual": 0.0099,
                                "elements": 1389, "delta_centre_m": "nan",
                                "parameters": {"viscosity_min": 0.1, "regularisation": 0.03,
                                               "size_surface": 0.003}}))
    rows = {r["quantity"]: (r["value"], r["unit"]) for r in fem.summary_rows(path)}
    assert rows["max. flowing-layer thickness delta0"] == ("14.36", "mm")
    assert rows["kinematic residual max|u.n| / max|u|"] == ("0.99", "%")
    assert rows["viscosity floor eta_min (sets delta0)"] == ("0.1", "Pa s")
    # a non-finite value written as a string is left out, not shown as a number
    assert "layer thickness at the surface midpoint" not in rows
    with pytest.raises(FileNotFoundError):
        fem.summary_rows(tmp_path / "missing.json")
