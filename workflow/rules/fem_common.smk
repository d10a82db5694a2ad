# Helpers of the FEM rules (mesh.smk, flow.smk, export.smk, fem_figures.smk): which scenes have a
# FEM solver, the config keys a FEM solve depends on (only those, so editing D, S or the ADS
# settings never reruns a solve), the ADS cell size of an export and the FEM final targets.
# Wrappers of granseg.plan.fem only (the rules are in the files named above).
from granseg.plan import fem as pfem

# Keys of flow.fem that configure the mesh study only, not the run exported to the ADS.
FEM_STUDY_KEYS = pfem.FEM_STUDY_KEYS


def fem_scenes(kind=None):
    return pfem.fem_scenes(config, kind)


def hopper_config(scene):
    return pfem.hopper_config(config, scene)


def fem_scene_inputs(scene):
    return pfem.scene_inputs(config, scene)


def fem_overrides(scene):
    return pfem.overrides(config, scene)


def drum_eta_calibrated():
    return pfem.eta_calibrated(config)


def drum_eta_input(scene):
    return pfem.eta_input(config, RESULTS, scene)


def ads_cell_size(scene, grid_factor=1.0):
    return pfem.ads_cell_size(config, scene, grid_factor)


def fem_targets():
    return pfem.targets(config, RESULTS)


def beverloo_scenes():
    return pfem.beverloo_scenes(config)


def table1_scenes():
    return pfem.table1_scenes(config)


def elastic_targets():
    return pfem.elastic_targets(config, RESULTS)
