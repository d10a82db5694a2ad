# Hopper discharge segregation (granseg.hopper_ads): ADS runs on the transient FEM hopper fields
# results/<hopper>/flow/fields.nc (one flow per hopper, reused by every run), discharged samples
# x_i/x_f vs M/M_total, the synthetic-twin reference, predictions at the calibrated S and
# Figs. 8, 10-12 plus the axisymmetric-vs-planar comparison. The S sweep and Fig. 9 are in
# calibration.smk. Which runs each hopper has, their labels, inputs and targets are planned by
# granseg.plan.hopper (from the configuration alone); this file holds the rules.
from granseg.plan import hopper as phopper

HSEG = phopper.settings(config)
HOPPERS = phopper.paper_hoppers(config)  # the hoppers of the paper's studies
CAL_SCENE = phopper.calibration_scene(config)  # S sweep, twin, Figs. 8, 9, 12
PRED_SCENE = phopper.prediction_scene(config)  # prediction at the calibrated S, Figs. 10-11
ALL_HOPPERS = phopper.fem_hoppers(config)  # every FEM hopper, with or without a role
HOPPER_RUNS = phopper.runs(config)  # {scene: {label: {S, c0, geometry}}}
# fines fractions of the predictions at the calibrated S per paper hopper (Figs. 10-12)
PREDICTIONS = phopper.predictions(config)
# hoppers outside the paper's studies whose report runs at the calibrated S
CALIBRATED = phopper.calibrated(config)
# the order variants (granseg.hopper_variants), checked, and their (scene, variant) runs
ORDER_VARIANTS = phopper.order_variants(config)
ORDER_REFERENCE = HSEG.get("order_reference")
ORDER_RUNS = phopper.order_runs(config)
# prediction ensembles: their settings, (scene, c0) cases and member labels
ENS = HSEG["ensemble"]
ENSEMBLE_CASES = phopper.ensemble_cases(config)
ENSEMBLE_MEMBERS = phopper.ensemble_members(config)


def hopper_run_label(S, c0, geometry):
    return phopper.run_label(S, c0, geometry)


def hopper_report_samples(scene):
    return phopper.report_samples(config, RESULTS, scene)


def hopper_diffusivity(scene, model=None):
    return phopper.diffusivity(config, scene, model)


def hopper_reference(scene):
    return phopper.reference(config, RESULTS, scene)


def hopper_twin_clean(scene):
    return phopper.twin_clean(config, RESULTS, scene)


def hopper_samples(scene, labels):
    return phopper.samples(RESULTS, scene, labels)


def hopper_targets():
    return phopper.targets(config, RESULTS)


def _prediction(scene, c0):
    return phopper.prediction(RESULTS, scene, c0)


def _refined_prediction():
    return phopper.refined_prediction(config, RESULTS)


def _geometry_runs():
    return phopper.geometry_runs(config)


def _order_sensitivity(scene):
    return phopper.order_sensitivity(config, scene)


def _order_pairs(scene):
    return phopper.order_pairs(config, scene)


def _curve_inputs(fig):
    return phopper.curve_inputs(config, RESULTS, fig)


def _sweep_labels():
    return phopper.sweep_labels(config)


def order_variant_files():
    return phopper.order_variant_files(config, RESULTS)


def ensemble_member_samples(scene, c0):
    return phopper.ensemble_member_samples(config, RESULTS, scene, c0)




def hopper_projection(scene, geometry, coarsen=1):
    """The projected face fluxes the ADS runs on a hopper's flow under ``geometry``'s balance
    (on its grid coarsened ``coarsen`` times) read (rule project_hopper_flow)."""
    return f"{RESULTS}/{scene}/flow/projection/{geometry}_c{coarsen}.npz"


rule project_hopper_flow:
    message:
        "Projected face fluxes of {wildcards.scene} ({wildcards.geometry} balance, grid "
        "coarsened {wildcards.coarsen}x), once for every ADS run on them"
    input:
        flow=RESULTS + "/{scene}/flow/fields.nc",
    output:  # 20-80 MB per file for the paper hoppers; kept, so that rerunning one ADS job
        # (an edited S, say) neither projects again nor makes its siblings look stale
        projection=RESULTS + "/{scene}/flow/projection/{geometry}_c{coarsen}.npz",
    wildcard_constraints:
        scene=_alternatives(ALL_HOPPERS),
        geometry="axisymmetric|planar",
        coarsen=r"[0-9]+",
    params:
        code=script_code("project_hopper_flow.py"),
    log:
        RESULTS + "/{scene}/logs/project_hopper_flow/{geometry}_c{coarsen}.log",
    benchmark:
        RESULTS + "/{scene}/benchmarks/project_hopper_flow/{geometry}_c{coarsen}.tsv"
    priority: 20  # every hopper ADS run waits for it
    threads: 1
    resources:
        mem_mb=3000,
        runtime=10,
    script:
        "../scripts/project_hopper_flow.py"


rule solve_hopper_segregation:
    message:
        "ADS discharge run {wildcards.hrun} of {wildcards.scene}"
    input:
        flow=RESULTS + "/{scene}/flow/fields.nc",
        projection=lambda w: hopper_projection(
            w.scene, HOPPER_RUNS[w.scene][w.hrun]["geometry"]),
    output:
        concentration=RESULTS + "/{scene}/segregation/{hrun}/concentration.nc",
        samples=RESULTS + "/{scene}/segregation/{hrun}/samples.csv",
        record=RESULTS + "/{scene}/segregation/{hrun}/samples.yaml",
    wildcard_constraints:
        scene=_alternatives(ALL_HOPPERS),
        hrun=_alternatives(sorted({r for s in HOPPER_RUNS.values() for r in s})),
    params:
        run=lambda w: HOPPER_RUNS[w.scene][w.hrun],
        diffusivity=lambda w: hopper_diffusivity(w.scene),
        sample_fraction=HSEG["sample_fraction"],
        output_every=HSEG["output_every"],
        scheme=HSEG["scheme"],
        refine=1,
        code=script_code("run_hopper_ads.py"),
    log:
        RESULTS + "/{scene}/logs/solve_hopper_segregation/{hrun}.log",
    benchmark:
        RESULTS + "/{scene}/benchmarks/solve_hopper_segregation/{hrun}.tsv"
    priority: 10  # the hopper chain to the calibration is the critical path
    threads: 1
    resources:
        mem_mb=3000,
        runtime=30,
    script:
        "../scripts/run_hopper_ads.py"


rule generate_synthetic_twin:
    message:
        "Synthetic-twin reference of {wildcards.scene}: finer ADS grid, known S, seeded noise"
    input:
        flow=RESULTS + "/{scene}/flow/fields.nc",
    output:
        concentration=RESULTS + "/{scene}/reference/twin_concentration.nc",
        samples=RESULTS + "/{scene}/reference/twin_samples.csv",
        reference=RESULTS + "/{scene}/reference/synthetic_twin.csv",
        record=RESULTS + "/{scene}/reference/synthetic_twin.yaml",
    wildcard_constraints:
        scene=_alternatives(HOPPERS),
    params:
        run=lambda w: {"S": HSEG["twin"]["percolation_length"], "c0": HSEG["calibration_fines"],
                       "geometry": HSEG["geometry"]},
        diffusivity=lambda w: hopper_diffusivity(w.scene),
        sample_fraction=HSEG["sample_fraction"],
        output_every=HSEG["output_every"],
        scheme=HSEG["scheme"],
        refine=HSEG["twin"]["refine"],
        noise=HSEG["twin"]["noise"],
        seed=HSEG["twin"]["seed"],
        code=script_code("run_hopper_ads.py"),
    log:
        RESULTS + "/{scene}/logs/generate_synthetic_twin.log",
    benchmark:
        RESULTS + "/{scene}/benchmarks/generate_synthetic_twin.tsv"
    priority: 20  # the longest job of the chain to the calibration: first of its peers
    threads: 1
    resources:
        mem_mb=6000,
        runtime=60,
    script:
        "../scripts/run_hopper_ads.py"


rule predict_hopper_segregation:
    message:
        "ADS prediction of {wildcards.scene}, fines {wildcards.c0}, at the calibrated S"
    input:
        flow=RESULTS + "/{scene}/flow/fields.nc",
        calibration=f"{RESULTS}/{CAL_SCENE}/calibration/calibration.json",
        projection=lambda w: hopper_projection(w.scene, HSEG["geometry"]),
    output:
        concentration=RESULTS + "/{scene}/prediction/c{c0}/concentration.nc",
        samples=RESULTS + "/{scene}/prediction/c{c0}/samples.csv",
        record=RESULTS + "/{scene}/prediction/c{c0}/samples.yaml",
    wildcard_constraints:
        scene=_alternatives(HOPPERS + CALIBRATED),
        c0=r"[0-9.]+",
    params:
        run=lambda w: {"S": "calibrated", "c0": float(w.c0), "geometry": HSEG["geometry"]},
        diffusivity=lambda w: hopper_diffusivity(w.scene),
        sample_fraction=HSEG["sample_fraction"],
        output_every=HSEG["output_every"],
        scheme=HSEG["scheme"],
        refine=1,
        code=script_code("run_hopper_ads.py"),
    log:
        RESULTS + "/{scene}/logs/predict_hopper_segregation/c{c0}.log",
    benchmark:
        RESULTS + "/{scene}/benchmarks/predict_hopper_segregation/c{c0}.tsv"
    priority: 10  # the hopper chain to the calibration is the critical path
    threads: 1
    resources:
        mem_mb=3000,
        runtime=30,
    script:
        "../scripts/run_hopper_ads.py"


use rule predict_hopper_segregation as predict_hopper_segregation_refined with:
    message:
        "ADS prediction of {wildcards.scene}, fines {wildcards.c0}, at the calibrated S on the "
        "flow grid refined {wildcards.refine}x (Fig. 10 grid check)"
    input:  # projected on the refined grid in the job itself
        flow=RESULTS + "/{scene}/flow/fields.nc",
        calibration=f"{RESULTS}/{CAL_SCENE}/calibration/calibration.json",
    output:
        concentration=RESULTS + "/{scene}/prediction/c{c0}_refine{refine}/concentration.nc",
        samples=RESULTS + "/{scene}/prediction/c{c0}_refine{refine}/samples.csv",
        record=RESULTS + "/{scene}/prediction/c{c0}_refine{refine}/samples.yaml",
    params:
        run=lambda w: {"S": "calibrated", "c0": float(w.c0), "geometry": HSEG["geometry"]},
        diffusivity=lambda w: hopper_diffusivity(w.scene),
        sample_fraction=HSEG["sample_fraction"],
        output_every=HSEG["output_every"],
        scheme=HSEG["scheme"],
        refine=lambda w: int(w.refine),
        code=script_code("run_hopper_ads.py"),
    log:
        RESULTS + "/{scene}/logs/predict_hopper_segregation/c{c0}_refine{refine}.log",
    benchmark:
        RESULTS + "/{scene}/benchmarks/predict_hopper_segregation/c{c0}_refine{refine}.tsv"
    resources:
        mem_mb=6000,
        runtime=60,



rule compare_hopper_geometry:
    message:
        "Axisymmetric vs planar balance of the hopper runs"
    input:
        samples=[f for s, rs in _geometry_runs().items() for f in hopper_samples(s, rs)],
    output:
        table=report(RESULTS + "/tables/hopper_geometry.csv",
                     caption="../report/hopper_geometry_table.rst", category="Hopper"),
        png=report(RESULTS + "/figures/hopper_geometry.png",
                   caption="../report/hopper_geometry.rst", category="Hopper"),
        pdf=RESULTS + "/figures/hopper_geometry.pdf",
        record=RESULTS + "/figures/hopper_geometry.yaml",
    params:
        runs=_geometry_runs(),
        dpi=config["figures"]["dpi"],
        code=script_code("plot_hopper_geometry.py"),
    log:
        RESULTS + "/logs/compare_hopper_geometry.log",
    threads: 1
    resources:
        mem_mb=1000,
        runtime=5,
    script:
        "../scripts/plot_hopper_geometry.py"


rule trace_hopper_surface:
    message:
        "Passive surface tracer (S = 0) in {wildcards.scene}: when surface material reaches the "
        "outlet"
    input:
        flow=RESULTS + "/{scene}/flow/fields.nc",
        projection=lambda w: hopper_projection(w.scene, HSEG["geometry"]),
    output:
        concentration=RESULTS + "/{scene}/segregation/surface_tracer/concentration.nc",
        samples=RESULTS + "/{scene}/segregation/surface_tracer/samples.csv",
        record=RESULTS + "/{scene}/segregation/surface_tracer/samples.yaml",
    wildcard_constraints:
        scene=_alternatives(HOPPERS),
    params:
        depth=HSEG["surface_tracer"]["depth"],
        geometry=HSEG["geometry"],
        diffusivity=lambda w: hopper_diffusivity(w.scene),
        sample_fraction=HSEG["sample_fraction"],
        output_every=HSEG["output_every"],
        scheme=HSEG["scheme"],
        code=script_code("run_hopper_tracer.py"),
    log:
        RESULTS + "/{scene}/logs/trace_hopper_surface.log",
    benchmark:
        RESULTS + "/{scene}/benchmarks/trace_hopper_surface.tsv"
    threads: 1
    resources:
        mem_mb=3000,
        runtime=30,
    script:
        "../scripts/run_hopper_tracer.py"



rule run_hopper_order_pair:
    message:
        "Order-sensitivity run {wildcards.k} of {wildcards.scene}: which excess leaves first"
    input:
        flow=RESULTS + "/{scene}/flow/fields.nc",
        projection=lambda w: hopper_projection(w.scene, HSEG["geometry"]),
    output:
        row=RESULTS + "/{scene}/segregation/order_sensitivity/run{k}.json",
    wildcard_constraints:
        scene=_alternatives(HOPPERS),
        k=r"[0-9]+",
    params:
        pair=lambda w: list(_order_pairs(w.scene)[int(w.k)]),
        initial_fines=lambda w: _order_sensitivity(w.scene)["initial_fines"],
        geometry=HSEG["geometry"],
        output_every=HSEG["output_every"],
        scheme=HSEG["scheme"],
        code=script_code("run_hopper_order_run.py"),
    log:
        RESULTS + "/{scene}/logs/run_hopper_order_pair/run{k}.log",
    benchmark:
        RESULTS + "/{scene}/benchmarks/run_hopper_order_pair/run{k}.tsv"
    threads: 1
    resources:
        mem_mb=3000,
        runtime=30,
    script:
        "../scripts/run_hopper_order_run.py"


rule tabulate_hopper_order_sensitivity:
    message:
        "Which excess leaves {wildcards.scene} first, over a grid of S and D (gathered runs)"
    input:
        flow=RESULTS + "/{scene}/flow/fields.nc",
        rows=lambda w: [f"{RESULTS}/{w.scene}/segregation/order_sensitivity/run{k}.json"
                        for k in range(len(_order_pairs(w.scene)))],
    output:
        table=RESULTS + "/{scene}/segregation/order_sensitivity.csv",
        record=RESULTS + "/{scene}/segregation/order_sensitivity.yaml",
    wildcard_constraints:
        scene=_alternatives(HOPPERS),
    params:
        grid=lambda w: _order_sensitivity(w.scene),
        geometry=HSEG["geometry"],
        output_every=HSEG["output_every"],
        scheme=HSEG["scheme"],
        code=script_code("gather_hopper_order_sensitivity.py"),
    log:
        RESULTS + "/{scene}/logs/tabulate_hopper_order_sensitivity.log",
    benchmark:
        RESULTS + "/{scene}/benchmarks/tabulate_hopper_order_sensitivity.tsv"
    threads: 1
    resources:
        mem_mb=1000,
        runtime=5,
    script:
        "../scripts/gather_hopper_order_sensitivity.py"


rule plot_figure_10:
    message:
        "Fig. 10: snapshots of the prediction hopper; where it segregates, where the coarse "
        "goes, when it leaves"
    input:
        flow=f"{RESULTS}/{PRED_SCENE}/flow/fields.nc",
        concentration=lambda w: _prediction(PRED_SCENE, PREDICTIONS[PRED_SCENE][0]).replace(
            "samples.csv", "concentration.nc"),
        tracer=f"{RESULTS}/{PRED_SCENE}/segregation/surface_tracer/concentration.nc",
        refined=lambda w: _refined_prediction(),
        order=f"{RESULTS}/{PRED_SCENE}/segregation/order_sensitivity.csv",
    output:
        png=report(RESULTS + "/figures/fig10.png", caption="../report/fig10.rst", category="Hopper"),
        pdf=RESULTS + "/figures/fig10.pdf",
        measures=RESULTS + "/figures/fig10_measures.json",
        record=RESULTS + "/figures/fig10.yaml",
    params:
        fractions=HSEG["snapshot_fractions"],
        sample_fraction=HSEG["sample_fraction"],
        coarse_drop=HSEG["surface_tracer"]["coarse_drop"],
        tracer_share=HSEG["surface_tracer"]["tracer_share"],
        depth=HSEG["surface_tracer"]["depth"],
        grid_refine=HSEG["surface_tracer"]["grid_refine"],
        dpi=config["figures"]["dpi"],
        code=script_code("plot_figure_10.py"),
    log:
        RESULTS + "/logs/plot_figure_10.log",
    threads: 1
    resources:
        mem_mb=2000,
        runtime=5,
    script:
        "../scripts/plot_figure_10.py"


rule plot_hopper_curves:
    message:
        "Fig. {wildcards.fig}: x_i/x_f vs M/M_total"
    input:
        samples=lambda w: _curve_inputs(w.fig)["samples"],
        reference=lambda w: _curve_inputs(w.fig)["reference"],
        calibration=f"{RESULTS}/{CAL_SCENE}/calibration/calibration.json",
        bands=lambda w: [] if w.fig == "08" else [RESULTS + "/tables/ensemble_bands.json"],
    output:
        png=report(RESULTS + "/figures/fig{fig}.png", caption="../report/hopper_curves.rst",
                   category="Hopper"),
        pdf=RESULTS + "/figures/fig{fig}.pdf",
        record=RESULTS + "/figures/fig{fig}.yaml",
    wildcard_constraints:
        fig="08|11|12",
    params:
        spec=lambda w: _curve_inputs(w.fig)["spec"],
        dpi=config["figures"]["dpi"],
        code=script_code("plot_hopper_curves.py"),
    log:
        RESULTS + "/logs/plot_figure_{fig}.log",
    threads: 1
    resources:
        mem_mb=1000,
        runtime=5,
    script:
        "../scripts/plot_hopper_curves.py"


# Which excess leaves first per variant (granseg.hopper_variants; issue 13 items 2-5): one ADS
# discharge per paper hopper and configured variant (scheme, balance, shear measure,
# percolation direction, D model, fill) at the calibrated S and the scene's first fines
# fraction; the table collects the rows with the flow diagnosis's surface-slope measure per
# scene, the figure the sample curves.
# A variant set to null in an override configuration is left out; `scenes` (default: every
# paper hopper) says which hoppers run it.
rule run_hopper_order_variant:
    message:
        "Order variant {wildcards.variant} of {wildcards.scene}: which excess leaves first"
    input:
        flow=RESULTS + "/{scene}/flow/fields.nc",
        projection=lambda w: hopper_projection(w.scene, ORDER_VARIANTS[w.variant]["geometry"]),
        calibration=f"{RESULTS}/{CAL_SCENE}/calibration/calibration.json",
    output:
        order=RESULTS + "/{scene}/variants/{variant}/order.json",
        record=RESULTS + "/{scene}/variants/{variant}/order.yaml",
    wildcard_constraints:
        scene=_alternatives(HOPPERS),
        variant=_alternatives(list(ORDER_VARIANTS)),
    params:
        variant=lambda w: {k: v for k, v in ORDER_VARIANTS[w.variant].items() if k != "scenes"},
        default_scheme=HSEG["scheme"],
        diffusivity=lambda w: hopper_diffusivity(w.scene, ORDER_VARIANTS[w.variant]["diffusivity"]),
        initial_fines=lambda w: config["scenes"][w.scene]["segregation"]["fines_fractions"][0],
        sample_fraction=HSEG["sample_fraction"],
        output_every=HSEG["output_every"],
        code=script_code("run_hopper_order_variant.py"),
    log:
        RESULTS + "/{scene}/logs/run_hopper_order_variant/{variant}.log",
    benchmark:
        RESULTS + "/{scene}/benchmarks/run_hopper_order_variant/{variant}.tsv"
    threads: 1
    resources:
        mem_mb=3000,
        runtime=30,
    script:
        "../scripts/run_hopper_order_variant.py"


rule tabulate_hopper_order_variants:
    message:
        "Table of the hopper order variants"
    input:
        rows=order_variant_files(),
        diagnosis=RESULTS + "/tables/hopper_flow_diagnosis.json",
    output:
        table=report(RESULTS + "/tables/hopper_order_variants.csv",
                     caption="../report/hopper_order_variants.rst", category="Hopper"),
        record=RESULTS + "/tables/hopper_order_variants.yaml",
    params:
        reference=ORDER_REFERENCE,
        code=script_code("tabulate_hopper_order_variants.py"),
    log:
        RESULTS + "/logs/tabulate_hopper_order_variants.log",
    threads: 1
    resources:
        mem_mb=500,
        runtime=5,
    script:
        "../scripts/tabulate_hopper_order_variants.py"


rule plot_hopper_order_variants:
    message:
        "Companion of Fig. 10: x_i/x_f per order variant, the paper's model and the best match"
    input:
        rows=order_variant_files(),
    output:
        png=report(RESULTS + "/figures/hopper_order_variants.png",
                   caption="../report/hopper_order_variants_figure.rst", category="Hopper"),
        pdf=RESULTS + "/figures/hopper_order_variants.pdf",
        record=RESULTS + "/figures/hopper_order_variants.yaml",
    params:
        reference=ORDER_REFERENCE,
        # the prediction hopper (Fig. 10) first
        scenes=sorted(HOPPERS, key=lambda s: s != PRED_SCENE),
        dpi=config["figures"]["dpi"],
        code=script_code("plot_hopper_order_variants.py"),
    log:
        RESULTS + "/logs/plot_hopper_order_variants.log",
    threads: 1
    resources:
        mem_mb=1000,
        runtime=5,
    script:
        "../scripts/plot_hopper_order_variants.py"


# Flow diagnosis of the paper hoppers (granseg.hopper_flow_diagnosis; issue 13 item 1): does the
# free surface reach the angle of repose, is there an avalanche layer, which shear component
# dominates where.
rule diagnose_hopper_flow:
    message:
        "Hopper flow diagnosis: surface slope, avalanche measure, shear components"
    input:
        flows=[f"{RESULTS}/{s}/flow/fields.nc" for s in HOPPERS],
    output:
        table=report(RESULTS + "/tables/hopper_flow_diagnosis.csv",
                     caption="../report/hopper_flow_diagnosis.rst", category="Hopper"),
        summary=RESULTS + "/tables/hopper_flow_diagnosis.json",
        png=report(RESULTS + "/figures/hopper_flow_diagnosis.png",
                   caption="../report/hopper_flow_diagnosis.rst", category="Hopper"),
        pdf=RESULTS + "/figures/hopper_flow_diagnosis.pdf",
        record=RESULTS + "/figures/hopper_flow_diagnosis.yaml",
    params:
        scenes=HOPPERS,
        hoppers={s: {"friction_angle": config["scenes"][s]["material"]["friction_angle"],
                     "outlet_diameter": config["scenes"][s]["geometry"]["outlet_diameter"]}
                 for s in HOPPERS},
        band_cells=HSEG["flow_diagnosis"]["band_cells"],
        fit=HSEG["flow_diagnosis"]["fit"],
        dpi=config["figures"]["dpi"],
        code=script_code("diagnose_hopper_flow.py"),
    log:
        RESULTS + "/logs/diagnose_hopper_flow.log",
    benchmark:
        RESULTS + "/benchmarks/diagnose_hopper_flow.tsv"
    threads: 1
    resources:
        mem_mb=2000,
        runtime=5,
    script:
        "../scripts/diagnose_hopper_flow.py"


# Prediction ensembles: members draw S from the calibration's posterior and D from its prior
# (hopper_segregation.ensemble), one job each, on the flow grid coarsened ensemble.coarsen
# times; the "central" member is the prediction at the calibrated S and configured D on that
# grid (the grid's effect on the central curve).
use rule predict_hopper_segregation as run_hopper_ensemble_member with:
    message:
        "Ensemble member {wildcards.member} of {wildcards.scene}, fines {wildcards.c0}"
    input:
        flow=RESULTS + "/{scene}/flow/fields.nc",
        calibration=f"{RESULTS}/{CAL_SCENE}/calibration/calibration.json",
        projection=lambda w: hopper_projection(w.scene, HSEG["geometry"], ENS["coarsen"]),
    output:
        concentration=temp(RESULTS + "/{scene}/ensemble/c{c0}/m{member}/concentration.nc"),
        samples=RESULTS + "/{scene}/ensemble/c{c0}/m{member}/samples.csv",
        record=RESULTS + "/{scene}/ensemble/c{c0}/m{member}/samples.yaml",
    wildcard_constraints:
        scene=_alternatives(HOPPERS),
        c0=r"[0-9.]+",
        member=r"[0-9]+|central",
    params:
        run=lambda w: ({"S": "calibrated", "c0": float(w.c0), "geometry": HSEG["geometry"]}
                       if w.member == "central" else
                       {"S": "member", "member": int(w.member), "c0": float(w.c0),
                        "geometry": HSEG["geometry"]}),
        diffusivity=lambda w: hopper_diffusivity(w.scene),
        sample_fraction=HSEG["sample_fraction"],
        output_every=HSEG["output_every"],
        scheme=HSEG["scheme"],
        refine=1,
        coarsen=ENS["coarsen"],
        # not the member count: a larger ensemble keeps the members it has
        ensemble={k: ENS[k] for k in ("seed", "diffusivity_factor")},
        code=script_code("run_hopper_ads.py"),
    log:
        RESULTS + "/{scene}/logs/run_hopper_ensemble_member/c{c0}_m{member}.log",
    benchmark:
        RESULTS + "/{scene}/benchmarks/run_hopper_ensemble_member/c{c0}_m{member}.tsv"
    priority: 0
    resources:
        mem_mb=2000,
        runtime=15,


rule tabulate_ensemble_bands:
    message:
        "Median and band of every prediction ensemble, band widths and the grid's effect"
    input:
        members=[f for s, c in ENSEMBLE_CASES for f in ensemble_member_samples(s, c)],
        central=[f"{RESULTS}/{s}/ensemble/c{c:g}/mcentral/samples.csv" for s, c in ENSEMBLE_CASES],
        full=[_prediction(s, c) for s, c in ENSEMBLE_CASES],
        calibration=f"{RESULTS}/{CAL_SCENE}/calibration/calibration.json",
    output:
        table=report(RESULTS + "/tables/ensemble_bands.csv",
                     caption="../report/ensemble_bands.rst", category="Hopper"),
        bands=RESULTS + "/tables/ensemble_bands.json",
        record=RESULTS + "/tables/ensemble_bands.yaml",
    params:
        cases=[{"scene": s, "c0": c} for s, c in ENSEMBLE_CASES],
        ensemble=ENS,
        code=script_code("tabulate_ensemble_bands.py"),
    log:
        RESULTS + "/logs/tabulate_ensemble_bands.log",
    threads: 1
    resources:
        mem_mb=1000,
        runtime=5,
    script:
        "../scripts/tabulate_ensemble_bands.py"
