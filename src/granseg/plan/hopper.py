"""The plan of the hopper discharge segregation (workflow/rules/hopper.smk, calibration.smk):
which ADS runs each hopper has, the predictions at the calibrated S, the order-sensitivity grid,
the order variants, the prediction ensembles, the inputs of Figs. 8, 11 and 12 and the final
targets.

A run label is S in mm, the initial fines fraction and the balance (axi | planar), e.g.
``S2_c0.1_axi``. The paper's hoppers and their parts are the roles of config ``paper:``; any
other FEM hopper runs only its report's run (:func:`granseg.scenes.hopper_run`). Every function
takes the resolved configuration (and ``results``, the results directory, where it builds paths)
and returns plain data.
"""

from granseg import hopper_variants
from granseg import scenes as gscenes
from granseg.plan.files import figure, lookup, reference_file

GEOM_TAG = {"axisymmetric": "axi", "planar": "planar"}


def run_label(S: float, c0: float, geometry: str) -> str:
    """The label of the ADS run at percolation length ``S`` (m), fines ``c0`` and balance."""
    return f"S{S * 1e3:g}_c{c0:g}_{GEOM_TAG[geometry]}"


def settings(config: dict) -> dict:
    """``hopper_segregation`` of the configuration."""
    return lookup(config, "hopper_segregation")


def paper_hoppers(config: dict) -> list[str]:
    """The hoppers of the paper's studies (``paper.hopper_scenes``)."""
    return list(lookup(config, "paper.hopper_scenes") or [])


def calibration_scene(config: dict) -> str:
    """The hopper of the S sweep, the synthetic twin and Figs. 8, 9 and 12."""
    return lookup(config, "paper.calibration_scene")


def prediction_scene(config: dict) -> str:
    """The hopper of the prediction at the calibrated S (Figs. 10-11)."""
    return lookup(config, "paper.prediction_scene")


def fem_hoppers(config: dict) -> list[str]:
    """Every hopper whose flow is the FEM solution, with or without a role (config order)."""
    return [s for s, v in lookup(config, "scenes").items()
            if v["flow"]["source"] == "fem" and v["kind"] == "hopper"]


def _segregation(config: dict, scene: str) -> dict:
    return lookup(config, f"scenes.{scene}.segregation")


def sweep_S(config: dict) -> list:
    """The percolation lengths of the calibration hopper's S sweep (none without a sweep)."""
    cal = calibration_scene(config)
    return lookup(config, f"scenes.{cal}").get("calibration", {}).get("percolation_length", [])


def runs(config: dict) -> dict[str, dict[str, dict]]:
    """Run table ``{scene: {label: {S, c0, geometry}}}`` of every FEM hopper: the S sweep of the
    calibration hopper, both balances of every paper hopper at its configured S (the geometry
    comparison), and the report's run of every other hopper at its configured S (at the
    calibrated S the report reads a prediction instead)."""
    hseg = settings(config)
    cal = calibration_scene(config)
    out = {s: {} for s in fem_hoppers(config)}
    if cal in out:
        for S in sweep_S(config):
            c0 = hseg["calibration_fines"]
            out[cal][run_label(S, c0, hseg["geometry"])] = {
                "S": S, "c0": c0, "geometry": hseg["geometry"]}
    for s in paper_hoppers(config):
        seg = _segregation(config, s)
        S, c0 = seg["percolation_length"], seg["fines_fractions"][0]
        for g in GEOM_TAG:
            out[s][run_label(S, c0, g)] = {"S": S, "c0": c0, "geometry": g}
    for s in fem_hoppers(config):
        run = gscenes.hopper_run(config, s)
        if run["S"] != "calibrated":
            out[s].setdefault(run_label(run["S"], run["c0"], run["geometry"]), run)
    return out


def run_labels(config: dict) -> list[str]:
    """Every run label of :func:`runs`, sorted (the wildcard ``hrun``)."""
    return sorted({r for s in runs(config).values() for r in s})


def predictions(config: dict) -> dict[str, list[float]]:
    """Fines fractions of the predictions at the calibrated S per paper hopper: all of the
    prediction hopper's (Figs. 10-11), those of the calibration hopper but the calibration
    case's (Fig. 12)."""
    cal, c_cal = calibration_scene(config), settings(config)["calibration_fines"]
    return {s: [c for c in _segregation(config, s)["fines_fractions"]
                if not (s == cal and c == c_cal)] for s in paper_hoppers(config)}


def calibrated(config: dict) -> list[str]:
    """The hoppers outside the paper's studies whose report runs at the calibrated S."""
    paper = paper_hoppers(config)
    return [s for s in fem_hoppers(config) if s not in paper
            and gscenes.hopper_run(config, s)["S"] == "calibrated"]


def samples(results: str, scene: str, labels) -> list[str]:
    """The discharged samples of the runs ``labels`` of ``scene``."""
    return [f"{results}/{scene}/segregation/{r}/samples.csv" for r in labels]


def prediction(results: str, scene: str, c0: float) -> str:
    """The discharged samples of the prediction of ``scene`` at fines ``c0``."""
    return f"{results}/{scene}/prediction/c{c0:g}/samples.csv"


def report_samples(config: dict, results: str, scene: str) -> str:
    """The discharged samples of ``scene``'s report run (:func:`granseg.scenes.hopper_run`)."""
    run = gscenes.hopper_run(config, scene)
    if run["S"] == "calibrated":
        return prediction(results, scene, run["c0"])
    return samples(results, scene, [run_label(run["S"], run["c0"], run["geometry"])])[0]


def diffusivity(config: dict, scene: str, model: str | None = None) -> dict:
    """Rule params describing D: the configured value, or the shear-rate model's settings
    (``model`` overrides hopper_segregation.diffusivity.model)."""
    d = {**settings(config)["diffusivity"], **({"model": model} if model else {})}
    seg = _segregation(config, scene)
    if d["model"] == "config":
        return {"model": "config", "value": seg["diffusivity"]}
    p = lookup(config, f"scenes.{scene}.particles")
    return {"model": d["model"], "coefficient": d["coefficient"], "gamma_min": d["gamma_min"],
            "diameter": 0.5 * (p["d_small"] + p["d_large"]),
            **{k: d[k] for k in ("floor", "cap") if d.get(k) is not None}}


def _measured(config: dict, scene: str):
    return lookup(config, f"scenes.{scene}").get("reference", {}).get("discharge")


def reference(config: dict, results: str, scene: str) -> list[str]:
    """The configured measured reference of ``scene`` or, if none, the synthetic twin."""
    path = _measured(config, scene)
    if path:
        return reference_file(path)
    return [f"{results}/{scene}/reference/synthetic_twin.csv"]


def twin_clean(config: dict, results: str, scene: str) -> list[str]:
    """The synthetic twin's noise-free curve (its model samples), or nothing with a measured
    reference."""
    if _measured(config, scene):
        return []
    return [f"{results}/{scene}/reference/twin_samples.csv"]


def refined_prediction(config: dict, results: str) -> list[str]:
    """The Fig. 10 grid check's run (empty when ``surface_tracer.grid_refine`` is 1)."""
    k = settings(config)["surface_tracer"]["grid_refine"]
    if k == 1:
        return []
    pred = prediction_scene(config)
    c0 = predictions(config)[pred][0]
    return [f"{results}/{pred}/prediction/c{c0:g}_refine{k}/concentration.nc"]


def geometry_runs(config: dict) -> dict[str, list[str]]:
    """``{paper hopper: [label per balance]}`` of the axisymmetric-vs-planar comparison."""
    out = {}
    for s in paper_hoppers(config):
        seg = _segregation(config, s)
        S, c0 = seg["percolation_length"], seg["fines_fractions"][0]
        out[s] = [run_label(S, c0, g) for g in GEOM_TAG]
    return out


def sweep_labels(config: dict) -> list[str]:
    """The run labels of the calibration hopper's S sweep, in the configured order."""
    hseg = settings(config)
    return [run_label(S, hseg["calibration_fines"], hseg["geometry"]) for S in sweep_S(config)]


def order_sensitivity(config: dict, scene: str) -> dict:
    """Rule params of the (S, D) grid of :func:`granseg.hopper_ads.order_sensitivity`."""
    o = settings(config)["surface_tracer"]["order_sensitivity"]
    seg = _segregation(config, scene)
    cal = calibration_scene(config)
    S = o["percolation_length"] or lookup(config, f"scenes.{cal}.calibration.percolation_length")
    return {"percolation_length": list(S),
            "diffusivity": [f * seg["diffusivity"] for f in o["diffusivity_factors"]],
            "initial_fines": seg["fines_fractions"][0]}


def order_pairs(config: dict, scene: str) -> list[tuple[float, float]]:
    """The (S, D) pairs of the grid, one run_hopper_order_pair job each (index k), in the order of
    granseg.hopper_ads.order_pairs (S outer; the gather checks it; not imported here, which
    would load the solver into every DAG build)."""
    g = order_sensitivity(config, scene)
    return [(float(S), float(D)) for S in g["percolation_length"] for D in g["diffusivity"]]


def curve_inputs(config: dict, results: str, fig: str) -> dict:
    """Samples, references and plot description of Figs. 8 (``"08"``), 11 and 12."""
    hseg = settings(config)
    cal, pred = calibration_scene(config), prediction_scene(config)
    if fig == "08":
        labels = sweep_labels(config)
        table = runs(config)[cal]
        ens = hseg["ensemble"]
        return {"samples": samples(results, cal, labels),
                "reference": reference(config, results, cal),
                "spec": {"title": f"{cal}, x_f = {hseg['calibration_fines']:g}: S sweep",
                         "labels": [f"S = {table[r]['S'] * 1e3:g} mm" for r in labels],
                         "panels": [len(labels)],
                         "percolation_lengths": [table[r]["S"] for r in labels],
                         "posterior_band": {"draws": 400, "seed": ens["seed"],
                                            "level": ens["level"]}}}
    if fig == "11":
        scene = lookup(config, f"scenes.{pred}")
        c0 = predictions(config)[pred][0]
        s_cal = _segregation(config, cal)["percolation_length"]
        other = run_label(s_cal, hseg["calibration_fines"], hseg["geometry"])
        return {"samples": [prediction(results, pred, c0)] + samples(results, cal, [other]),
                "reference": reference_file(_measured(config, pred)),
                "spec": {"title": f"{pred}, x_f = {c0:g}: prediction at the calibrated S",
                         "labels": [f"{scene['geometry']['half_angle']:g} deg (mass flow), "
                                    "calibrated S",
                                    f"{cal} (funnel flow), S = {s_cal * 1e3:g} mm"],
                         "panels": [2], "bands": [f"{pred}/c{c0:g}", None]}}
    if fig != "12":
        raise ValueError(f"no hopper curve figure {fig!r} (08, 11 or 12)")
    cs = predictions(config)[cal]
    return {"samples": [prediction(results, cal, c) for c in cs],
            "reference": reference_file(_measured(config, cal)),
            "spec": {"title": f"{cal}: predictions at the calibrated S",
                     "labels": [f"x_f = {c:g}" for c in cs], "panels": [1] * len(cs),
                     "bands": [f"{cal}/c{c:g}" for c in cs]}}


def order_variants(config: dict) -> dict[str, dict]:
    """The configured order variants (granseg.hopper_variants; checked first) by name, with
    their defaults filled in and ``scenes`` (default: every paper hopper); a variant set to null
    in an override configuration is left out."""
    hopper_variants.check_config(config)
    hseg = settings(config)
    out = {}
    for name, v in (hseg.get("order_variants") or {}).items():
        if v is None:
            continue
        fill = v.get("fill", "well_mixed")
        out[name] = {"scheme": v["scheme"], "geometry": v["geometry"], "fill": fill,
                     "heap_amplitude": (hseg["heap_fill"]["amplitude"] if fill == "heap"
                                        else None),
                     "shear": v.get("shear", "dvx_dy"),
                     "direction": v.get("direction", "gravity"),
                     "diffusivity": v.get("diffusivity", "config"),
                     "scenes": list(v.get("scenes") or paper_hoppers(config))}
    return out


def order_runs(config: dict) -> list[tuple[str, str]]:
    """``(scene, variant)`` of every order-variant run: the paper hoppers a variant names."""
    variants = order_variants(config)
    return [(s, v) for s in paper_hoppers(config) for v, spec in variants.items()
            if s in spec["scenes"]]


def order_variant_files(config: dict, results: str) -> list[str]:
    """The result of every order-variant run."""
    return [f"{results}/{s}/variants/{v}/order.json" for s, v in order_runs(config)]


def ensemble_cases(config: dict) -> list[tuple[str, float]]:
    """``(scene, c0)`` of every prediction ensemble: one per prediction."""
    preds = predictions(config)
    return [(s, c) for s in paper_hoppers(config) for c in preds.get(s, [])]


def ensemble_members(config: dict) -> list[str]:
    """The member labels ``"0"``, ``"1"``, ... of an ensemble."""
    return [str(k) for k in range(settings(config)["ensemble"]["members"])]


def ensemble_member_samples(config: dict, results: str, scene: str, c0: float) -> list[str]:
    """The discharged samples of every member of the ensemble of ``scene`` at fines ``c0``."""
    return [f"{results}/{scene}/ensemble/c{c0:g}/m{k}/samples.csv"
            for k in ensemble_members(config)]


def targets(config: dict, results: str) -> list[str]:
    """Final targets of the hopper segregation (Figs. 8-12, geometry comparison, calibration);
    none when the calibration hopper is not a paper hopper."""
    hoppers, cal = paper_hoppers(config), calibration_scene(config)
    if cal not in hoppers:
        return []
    out = (figure(results, "fig08") + figure(results, "fig09")
           + figure(results, "hopper_geometry")
           + [results + "/tables/calibration.csv", results + "/tables/hopper_geometry.csv",
              results + "/tables/calibration_coverage.csv"])
    if ensemble_cases(config):
        out.append(results + "/tables/ensemble_bands.csv")
    if prediction_scene(config) in hoppers:
        out += figure(results, "fig10") + figure(results, "fig11")
    if predictions(config).get(cal):
        out += figure(results, "fig12")
    if order_variants(config):
        out += ([results + "/tables/hopper_order_variants.csv"]
                + figure(results, "hopper_order_variants"))
    out += (figure(results, "hopper_flow_diagnosis")
            + [results + "/tables/hopper_flow_diagnosis.csv"])
    return out
