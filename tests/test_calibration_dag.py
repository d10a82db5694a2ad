"""The S sweep reuses the hopper flow: editing only the sweep list plans ADS, calibration and
figure jobs, never a mesh or flow job. Runs a microscopic hopper DAG (coarse FEM mesh, a few
stages, a 4 mm ADS grid) in a temporary copy of the workflow."""

import pytest
import yaml
from test_workflow import planned, snakemake, workdir, write_config  # noqa: F401 (fixture)

MICRO = {
    "scenes": {"hopper55": {
        "flow": {"fem": {"mesh_size": 0.012, "stop_mass_fraction": 0.9, "grid_dx": 0.004}},
        "calibration": {"percolation_length": [1.0e-3, 2.0e-3]},
    }},
    "hopper_segregation": {"sample_fraction": 0.02, "output_every": 0.05,
                           "twin": {"percolation_length": 2.0e-3, "noise": 0.0, "refine": 2}},
    "figures": {"dpi": 50},
}
FLOW_JOBS = {"generate_hopper_mesh", "solve_hopper_flow", "export_hopper_fields",
             "generate_mesh", "solve_flow", "export_fields"}
TARGET = "results/figures/fig09.png"


def test_editing_the_S_sweep_plans_no_mesh_or_flow_job(workdir):  # noqa: F811
    pytest.importorskip("granseg.fem.hopper")
    micro = write_config(workdir, "micro.yaml", MICRO)
    snakemake(workdir, "-c1", TARGET, "--configfile", micro)
    assert planned(workdir, TARGET, "--configfile", micro) == {}
    cal = yaml.safe_load((workdir / "results/hopper55/calibration/calibration.json").read_text())
    assert cal["synthetic_twin"] and cal["twin_recovered"]

    edited = yaml.safe_load(yaml.safe_dump(MICRO))
    edited["scenes"]["hopper55"]["calibration"]["percolation_length"] = [1.0e-3, 2.0e-3, 4.0e-3]
    path = write_config(workdir, "s_edit.yaml", edited)
    jobs = planned(workdir, TARGET, "--configfile", path)
    assert jobs == {"solve_hopper_segregation": 1, "calibrate_percolation_length": 1,
                    "plot_figure_09": 1}
    assert not FLOW_JOBS & set(jobs)
    # a flow parameter, by contrast, reruns the flow
    edited["scenes"]["hopper55"]["flow"]["fem"]["mesh_size"] = 0.014
    path = write_config(workdir, "m_edit.yaml", edited)
    assert FLOW_JOBS & set(planned(workdir, TARGET, "--configfile", path))
