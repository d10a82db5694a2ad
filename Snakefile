# granseg: FEM flow + advection-diffusion-segregation (ADS) of binary granular blends.
# This file only wires the workflow; rules live in workflow/rules, logic in src/granseg.
import os

from snakemake.utils import min_version, validate

from granseg import scenes as gscenes

min_version("9.0")

# One thread per job in every threaded library, as `make` sets them: the jobs share the cores
# (-cN). numba's row tiles would only oversubscribe them, and MKL's threads (the FEM jobs'
# PARDISO solves) spin-wait, starving the job on the other core (a drum FEM solve beside a busy
# core: 45.7 s with MKL's default two threads, 29.2 s with one; PARDISO's parallel
# factorisation also sums in a thread-dependent order). Set a variable to override.
for _var in ("NUMBA_NUM_THREADS", "MKL_NUM_THREADS", "OMP_NUM_THREADS", "OPENBLAS_NUM_THREADS"):
    os.environ.setdefault(_var, "1")


configfile: "config/config.yaml"


# Each scene takes the keys it leaves out from the default scene of its kind.
config.update(gscenes.resolve(config))
validate(config, "workflow/schemas/config.schema.yaml")


include: "workflow/rules/common.smk"


# Wildcards match only the names the configuration defines.
wildcard_constraints:
    scene=_alternatives(config["scenes"]),
    run=_alternatives(DRUM_RUN_LABELS),
    grid=_alternatives(SCALED_GRIDS),


include: "workflow/rules/fem_common.smk"
include: "workflow/rules/mesh.smk"
include: "workflow/rules/flow.smk"
include: "workflow/rules/export.smk"
include: "workflow/rules/fem_figures.smk"
include: "workflow/rules/segregation.smk"
include: "workflow/rules/convergence.smk"
include: "workflow/rules/figures.smk"
include: "workflow/rules/studies.smk"
include: "workflow/rules/hopper.smk"
include: "workflow/rules/calibration.smk"
include: "workflow/rules/elastic.smk"
include: "workflow/rules/report.smk"
include: "workflow/rules/headline.smk"


report: "workflow/report/workflow.rst"


rule all:
    input:
        all_targets(),
        elastic_targets(),
        RESULTS + "/tables/headline.csv",
    default_target: True


# One page per scene of `report_scenes` (default every scene), and only the jobs they need.
rule scene_reports:
    input:
        scene_report_targets(selected=True),
