# Bulk flow fields on the ADS grid, as contract NetCDF files results/<scene>/flow/fields.nc.
# A scene's `flow.source` selects the rule that makes its file: `lens` (analytic thin-layer drum
# field, here); `fem` (the FEM solve and its export, in mesh.smk / export.smk with the FEM solver).
# A FEM rule writing the same path constrains `scene=_alternatives(scenes_with_flow_source("fem"))`
# and exports on the ADS grid: [-R0, R0]^2 with ads.nx x ads.ny cells for the drum (axis at the
# origin), so the segregation and figure rules read either source unchanged.
# The flow rules take no segregation parameters, so editing D or S never reruns them.


rule generate_flow_field:
    message:
        "Analytic thin-layer flow field of {wildcards.scene}"
    input:
        code=package_code("flows", "io.py"),
    output:
        flow="results/{scene}/flow/fields.nc",
        record="results/{scene}/flow/fields.yaml",
    params:
        radius=lambda w: config["scenes"][w.scene]["geometry"]["radius"],
        delta0=lambda w: config["scenes"][w.scene]["flow"]["lens"]["delta0"],
        omega=lambda w: config["scenes"][w.scene]["rotation_rate"],
        nx=lambda w: config["scenes"][w.scene]["ads"]["nx"],
        ny=lambda w: config["scenes"][w.scene]["ads"]["ny"],
    wildcard_constraints:
        scene=_alternatives(scenes_with_flow_source("lens")),
    log:
        "results/{scene}/logs/generate_flow_field.log",
    benchmark:
        "results/{scene}/benchmarks/generate_flow_field.tsv"
    threads: 1
    resources:
        mem_mb=1000,
        runtime=5,
    script:
        "../scripts/generate_flow_field.py"
