# granseg pipeline configuration.
#
# SI units throughout (m, s, kg, Pa, m2 s-1); angles in degrees. Each value cites where it comes
# from: [paper] = Liu, Gonzalez & Wassgren; [derived] = computed from stated relations;
# [literature] = a published relation; [assumed] = not available in any source we could read, a
# default to be replaced when better information exists (flagged `assumed: true` in the block).
# The schema in workflow/schemas/config.schema.yaml documents and bounds every key; it is checked
# when the workflow starts. `snakemake --configfile other.yaml` merges other.yaml over this file
# key by key (lists are replaced whole), so an override needs only the keys it changes.

results_dir: results             # every output goes under this directory
verbose: false                   # true: libraries' INFO messages in the job logs too

# Which scene plays which part in the paper's studies. The workflow names no scene: its rules
# read these roles. A scene with no role runs only what its report needs (mesh, flow, export,
# ADS at its D and S, results/<scene>/report.png); see config/examples/ and the README.
paper:
  drum_scene: drum               # Figs. 4-7, the drum run table (sweeps, grid study), Table 1
                                 #   drum rows, elastic check, work-precision studies
  hopper_scenes: [hopper55, hopper15]  # hoppers of the axisymmetric-vs-planar comparison
  calibration_scene: hopper55    # hopper of the S sweep, synthetic twin, Figs. 8, 9 and 12
  prediction_scene: hopper15     # hopper of the predictions at the calibrated S, Figs. 10-11

# Scenes whose one-page report (results/<scene>/report.png) `snakemake scene_reports` builds, with
# only the jobs they need; null = every scene. `all` builds every scene's report.
report_scenes: null

# A scene takes every key it leaves out from the scene named here for its kind (not the keys of
# the paper's studies: sweeps, convergence, elastic_check, calibration, reference,
# flow.fem.mesh_levels / table1_points / beverloo). granseg.scenes.resolve.
scene_defaults:
  drum: drum
  hopper: hopper55

scenes:
  # ------------------------------------------------------------------------------------------
  # Half-filled quasi-2-D rotating drum (paper Sec. 2.1 and 4.1; DEM of Schlick et al. 2015).
  # ------------------------------------------------------------------------------------------
  drum:
    kind: drum                   # drum | hopper
    geometry:
      radius: 0.075              # m, drum radius R0 (diameter 150 mm) [paper]
      fill_fraction: 0.5         # 1, half filled [paper]
    rotation_rate: 0.75          # rad s-1 (7.2 rpm) [paper]
    gravity: 9.8                 # m s-2, along -y [paper]
    material:                    # Table 2 [paper]: Mohr-Coulomb parameters for the FEM flow
      density: 1500.0            # kg m-3
      youngs_modulus: 3.65e+6     # Pa
      poisson_ratio: 0.065       # 1
      friction_angle: 23.6       # deg, internal friction angle
      cohesion: 0.0              # Pa
      dilation_angle: 0.1        # deg
      wall_friction: 0.324       # 1, wall friction coefficient
    particles:                   # Schlick et al. DEM: 50/50 mixture [paper]
      d_small: 1.0e-3            # m
      d_large: 3.0e-3            # m
    segregation:                 # ADS model parameters, eq. (5) [paper]
      diffusivity: 16.1e-6       # m2 s-1, D = 16.1 mm2/s [paper, from Schlick et al.]
      percolation_length: 0.29e-3  # m, S = 0.29 mm [paper, from Schlick et al.]
      initial_fines: 0.5         # 1, well-mixed c_s = 0.5 at t = 0 [paper]
    flow:
      # Where the drum's bulk velocity comes from. `fem` (default, the paper's method): the FEM
      # solution (granseg.fem.drum; rules generate_mesh, solve_flow, export_fields in
      # workflow/rules/mesh.smk, flow.smk, export.smk) exported on the ADS grid; `lens`: the
      # analytic thin-layer field (granseg.flows.analytic.lens_drum) [derived], kept as a
      # cross-check. Fig. 4 compares the two.
      source: fem
      lens:
        delta0: 14.8e-3          # m, maximum flowing-layer thickness, DEM value [paper]
                                 #   (the paper's FEM gives 13.6 mm)
      fem:
        rheology: drucker_prager  # drucker_prager (Mohr-Coulomb matched, mu = sin phi) or mu_i
        size_surface: 0.003      # m, element size in the flowing layer of the run that feeds the
                                 #   ADS (1389 triangles, about 2 min on 2 cores [measured])
        warm_start_size: 0.006   # m, first solve on this coarser mesh, start from its surface;
                                 #   null = no warm start
        regularisation: 0.03     # s-1, lambda in eta = mu p / sqrt(|D|^2 + lambda^2)
                                 #   (converged answers need lambda <= 0.03 s-1 [measured])
        viscosity_min: 0.1       # Pa s, viscosity floor eta_min. A model choice, not only
                                 #   numerics: it sets the layer thickness delta0 (3 mm mesh:
                                 #   13.0 mm at 0.05 Pa s, 14.4 mm at 0.1 Pa s; about 11 mm as
                                 #   eta_min -> 0 [measured]). Recorded in every FEM output.
                                 #   The drum run uses it only with the calibration below off.
        viscosity_min_calibration:  # rule calibrate_viscosity_floor (granseg.fem.drum_calibration):
                                 #   eta_min such that the FEM delta0 matches the DEM delta0
          enabled: true          # true: the drum run and Table 1 take eta_min from the rule's
                                 #   JSON; false: they use viscosity_min above (fixed)
          target: null           # m, delta0 to match; null = flow.lens.delta0 (DEM) [paper]
          initial: [0.08, 0.1]   # Pa s, first two eta_min of the coarse secant [assumed]
          bounds: [0.03, 0.5]    # Pa s, eta_min kept inside (no convergence at 0.03 [measured])
          rtol: 0.01             # 1, accept the run-mesh solve within 1 % of the target
          coarse_rtol: 0.005     # 1, stop the coarse-mesh secant at 0.5 %
          coarse_size: null      # m, coarse-stage element size; null = warm_start_size
          max_coarse: 5          # coarse solves at most
          max_fine: 3            # run-mesh solves at most
        mesh_levels: [0.006, 0.0045, 0.003, 0.0025]  # m, size_surface of the Table 1 mesh
                                 #   study (about 6.5 min in total on 2 cores [measured])
        table1_points: 10        # stations along the free surface of the Table 1 metric [paper]
    elastic_check:               # issue 3: do E, nu and psi above change the FEM velocity field?
      # granseg.fem.elastic / evp_layer, rule check_elastic_constants (workflow/rules/elastic.smk):
      # the drum re-solved on its converged mesh with div u = sin(psi) gamma_dot - u.grad(p)/K,
      # and a 1-D elasto-viscoplastic flowing layer (G) against the rigid viscoplastic one.
      exaggerated_modulus_factor: 0.01  # 1, control case E x this (psi = 0), to show the
                                 #   measurement detects an elastic effect [assumed]
      exaggerated_dilation_angle: 1.0   # deg, control case psi (10 x the paper's) [assumed]
      picard_tol: 1.0e-3         # 1, stop the source updates when max|s_new - s| / max|s| is
                                 #   below this (2-5 updates [measured]) [assumed]
      picard_max_iter: 10        # source updates before the check fails [assumed]
      newton_tol: 1.0e-10        # 1, Newton tolerance of the re-solves (tighter than the flow
                                 #   run's 1e-8, so solver error stays below the effects) [assumed]
      layer:                     # 1-D layer: H = delta0, theta = repose angle of the FEM run
        cells: 100               # cells across the layer (steady error 1.7e-5 vs exact [measured])
        dt_initial: 1.0e-6       # s, first step (resolves the shear-wave time H / c ~ 4e-4 s)
        dt_growth: 1.05          # 1, step growth factor per step
        dt_max: 0.01             # s, largest step
        t_end: 20.0              # s, start-up time simulated (end within 1.3e-7 of steady
                                 #   [measured]); all four [assumed] numerical choices
    ads:                         # ADS grid and time integration
      nx: 500                    # cells across the drum diameter, x in [-R0, R0]; 500 x 500 is
      ny: 500                    #   the paper's ~250,000 nodes [paper]; y in [-R0, R0]
      scheme: muscl-minmod       # null = granseg.ads.DEFAULT_SCHEME (muscl-vanleer). With the FEM
                                 #   field the implicit steady solve of muscl-vanleer stalls at
                                 #   D = 4e-6 m2/s (max|dc/dt| = 0.15 1/s at 500 x 500, 0.20 at
                                 #   250 x 250, 300 iterations); muscl-minmod converged in 54
                                 #   [measured], so the drum runs use it
      dt: null                   # s; null = the solver's stable step
      t_end: 60.0                # s, simulated time (about 7 drum revolutions)
      steady_tol: 1.0e-3         # 1 s-1; steady once max |dc/dt| < steady_tol; null = run to t_end
      steady_solver: implicit    # steady runs (Fig. 6, Fig. 7 sweeps, grid study): `implicit` =
                                 #   pseudo-transient solve of the scheme's steady state
                                 #   (granseg.ads.steady; ~17 s at 500 x 500, within 7.8e-4 of
                                 #   time stepping [measured]); `explicit` = march in time.
                                 #   The Fig. 5 run is always time-stepped (figures below).
    figures:
      snapshot_times: [0.0, 2.0, 4.0, 8.0, 12.0]  # s, Fig. 5 panels. The paper shows several
                                 #   times ending at 12 s; the other instants are [assumed]
      snapshot_grid_factor: 0.5  # 1, Fig. 5's time-stepped run on ads.nx, ads.ny scaled by this
                                 #   (250 x 250), simulated to the last snapshot time
    sweeps:                      # Fig. 7 parameter study: each list is run with the other
                                 #   parameter at its value above. The paper's values are not in
                                 #   its text: factors of 1/4 .. 2 around Table values [assumed]
      diffusivity: [4.0e-6, 8.0e-6, 16.1e-6, 32.2e-6]      # m2 s-1
      percolation_length: [0.145e-3, 0.29e-3, 0.58e-3]    # m
    convergence:
      # ADS grid study on the baseline case (paper Sec. 4.1: 250,000 vs 1,000,000 nodes gave a
      # 3.56 % mean difference of the centre-line profile). Each entry scales nx and ny above.
      grid_factors: [0.25, 0.5, 1.0]  # 1
    ensemble:
      # Band of the Fig. 6 profile (granseg.drum_ensemble): steady ADS runs, one job each, with
      # D and S drawn from priors. The drum has no calibration of its own (D and S are Schlick
      # et al.'s DEM values, no uncertainty stated), so both are log-uniform within a factor.
      members: 8                 # 1, member runs
      seed: 2718                 # seed of the members' (D, S) draws
      grid_factor: 0.5           # 1, member ADS grid = ads.nx, ads.ny times this (cost); the
                                 #   baseline on that grid measures the grid's effect
      diffusivity_factor: 2.0    # 1, D log-uniform in [D/f, D f]: the shear-rate correlation's
                                 #   coefficient spans 0.04-0.11 [literature, factor assumed]
      percolation_factor: 2.0    # 1, S log-uniform in [S/f, S f]: the span of the Fig. 7 sweep
                                 #   [assumed]
      level: 0.9                 # 1, band level (pointwise equal-tailed quantiles)
    reference:
      # Steady centre-line c_s from DEM (Schlick et al. 2015, paper Fig. 6). Not available to the
      # project: leave null. A CSV with a provenance header (# source: ...) and columns
      # delta_over_R0,c_small is overlaid on Fig. 6 when given.
      dem_centreline: null

  # ------------------------------------------------------------------------------------------
  # Conical hoppers of Ketterhagen et al. (paper Sec. 2.2 and 4.2), axisymmetric. FEM flow by
  # granseg.fem.hopper (rules in workflow/rules/mesh.smk, flow.smk, export.smk).
  # ------------------------------------------------------------------------------------------
  hopper55:
    kind: hopper
    geometry:
      half_angle: 55.0           # deg, cone half-angle from the vertical (funnel flow) [paper]
      fill_height: 0.105         # m [paper]
      outlet_diameter: 0.025     # m [assumed]
      cylinder_height: 0.0       # m, height above the outlet at which the cone meets a vertical
                                 #   cylinder; 0 = no cylindrical section [assumed]
      assumed: true
      note: >-
        The hopper dimensions of paper Fig. 2 are not available: outlet diameter 25 mm, no
        cylindrical section and a conical fill to the stated fill height are assumptions.
    gravity: 9.8                 # m s-2 [paper]
    material:                    # Table 4 [paper]
      density: 1500.0            # kg m-3
      youngs_modulus: 3.65e+6     # Pa
      poisson_ratio: 0.065       # 1
      friction_angle: 18.4       # deg
      cohesion: 0.0              # Pa
      dilation_angle: 0.1        # deg
      wall_friction: 0.31        # 1
    particles:                   # glass beads [paper]
      d_small: 1.16e-3           # m
      d_large: 2.24e-3           # m
    segregation:
      diffusivity: 2.5e-6        # m2 s-1 [paper]
      percolation_length: 2.0e-3  # m, calibrated optimum (paper Fig. 9) [paper]
      fines_fractions: [0.10, 0.20, 0.50]  # 1, well-mixed initial fines mass fractions [paper]
    flow:
      source: fem
      fem:                       # granseg.fem.hopper: quasi-static discharge stages
        rheology: drucker_prager
        mesh_size: 0.005         # m, element size (1221 triangles; discharge to 0.3 % left in
                                 #   467 stages, 8.1 min wall / 4.7 min CPU on shared cores
                                 #   [measured])
        regularisation: 0.01     # s-1, lambda (continuation from 1 s-1)
        viscosity_min: 0.2       # Pa s, viscosity floor eta_min, a model choice (W 0.400 /
                                 #   0.389 / 0.357 kg/s at 0.01 / 0.05 / 0.2 Pa s [measured])
        stop_mass_fraction: 0.003  # 1, stop the discharge with this share of the mass left
                                 #   [assumed]; the crater reaches the orifice plane with 0.49 %
                                 #   left, the region is then cut there [measured]
        stop_rate_fraction: 0.02  # 1, or when W falls below this share of its steady value
                                 #   (the flow has stopped) [assumed]
        grid_dx: 1.0e-3          # m, cell size of the exported ADS grid (r, z)
        beverloo:                # Beverloo study (rule run_beverloo_study, figure beverloo): the
                                 #   steady-phase W of this FEM model for three outlets, fitted
                                 #   to W = C rho sqrt(g) (D0 - k d)^n with d = d_large
          diameters: [0.020, 0.025, 0.030]  # m [assumed], around the assumed 25 mm outlet
          k: 1.5                 # 1, Beverloo's k for spheres [literature, facts.md]
          discharged_fraction: 0.05  # 1, each run discharges 5 % of its load; W is the median
                                 #   over its stages (spread recorded in beverloo.json)
    ads:
      nx: 100                    # cells in r
      ny: 200                    # cells in z
      scheme: null
      dt: null
      t_end: 30.0                # s, placeholder until the FEM discharge time is known
      steady_tol: null
    calibration:
      # Candidate S values for the 55 deg / 10 % calibration (paper Fig. 9) [assumed grid]
      percolation_length: [0.5e-3, 1.0e-3, 2.0e-3, 3.0e-3, 4.0e-3]  # m
    reference:
      # Experimental x_i/x_f vs M/M_total (Ketterhagen et al.): not available; a CSV with a
      # provenance header may be given here.
      discharge: null

  hopper15:
    kind: hopper
    geometry:
      half_angle: 15.0           # deg (mass flow) [paper]
      fill_height: 0.210         # m [paper]
      outlet_diameter: 0.025     # m [assumed]
      cylinder_height: 0.0       # m [assumed]
      assumed: true
      note: >-
        The hopper dimensions of paper Fig. 2 are not available: outlet diameter 25 mm, no
        cylindrical section and a conical fill to the stated fill height are assumptions.
    gravity: 9.8
    material:                    # Table 4 [paper]
      density: 1500.0
      youngs_modulus: 3.65e+6
      poisson_ratio: 0.065
      friction_angle: 18.4
      cohesion: 0.0
      dilation_angle: 0.1
      wall_friction: 0.31
    particles:
      d_small: 1.16e-3
      d_large: 2.24e-3
    segregation:
      diffusivity: 0.6e-6        # m2 s-1 [paper]
      percolation_length: 2.0e-3  # m, from the 55 deg calibration [paper]
      fines_fractions: [0.10]    # 1 [paper]
    flow:
      source: fem
      fem:
        rheology: drucker_prager
        mesh_size: 0.005         # m (1022 triangles; 158 stages, 4.3 min wall / 1.8 min CPU
                                 #   on shared cores [measured])
        regularisation: 0.01     # s-1
        viscosity_min: 0.2       # Pa s (see hopper55)
        stop_mass_fraction: 0.003  # 1 (see hopper55) [assumed]; the nearly flat surface
                                 #   meets the outlet plane only with < 0.1 % left [measured]
        stop_rate_fraction: 0.02  # 1 [assumed]
        grid_dx: 1.0e-3          # m
        beverloo:                # see hopper55
          diameters: [0.020, 0.025, 0.030]  # m [assumed]
          k: 1.5                 # 1 [literature]
          discharged_fraction: 0.05  # 1
        mesh_levels: [0.01, 0.007, 0.005, 0.0035]  # m, Table 1 rows of this hopper (outlet
                                 #   speed at 10 points; ~3 min in total [measured])
    ads:
      nx: 60
      ny: 300
      scheme: null
      dt: null
      t_end: 30.0
      steady_tol: null
    reference:
      discharge: null

# Verification of the ADS schemes against exact solutions (granseg.ads.verification).
verification:
  quick: false                   # true = fewer and coarser cases (CI)

# Figure output.
figures:
  dpi: 150                       # dots per inch of the PNG files

# Work-precision studies and the stability map (workflow/rules/studies.smk; granseg.studies).
studies:
  work_precision:
    ads_exact_grids: [16, 32, 64, 128]      # cells across the layer (steady logistic, Gray-Thornton)
    ads_drum_grids: [24, 32, 48, 64, 96, 128, 192]  # cells across the lens drum diameter
    ads_drum_reference_grid: 384            # reference grid, a multiple of every drum grid
    ads_drum_t_end: 4.0                     # s, simulated time of the drum comparison
    ads_drum_timing_processes: 5            # each drum run timed in 5 processes (median)
    include_numpy_backend: false            # also time liu-lax-wendroff-numpy (same numbers)
    fem_sizes: [0.012, 0.009, 0.006, 0.0045, 0.003]  # m, FEM element sizes; the finest is the reference
    fem_kinematic_tol: 0.01                 # 1, free-surface steady threshold of each level
    fem_grid_spacing: 2.5e-3                # m, common contract grid of the exports
    ads_steady_tol: 1.0e-3                  # s-1, ADS steady tolerance on each export
  stability:
    ads:                                    # keyword arguments of granseg.studies.stability.ads_rows
      layer_ny: 32                          # cells across the sheared layer
      drum_n: 48                            # cells across the lens drum
      t_drum: 2.0                           # s, simulated time of the drum cases
    fem:                                    # keyword arguments of granseg.studies.stability.fem_rows
      size: 0.012                           # m, coarse element size of the FEM cases
      max_surface_steps: 30                 # surface updates before a case counts as not converged

# Hopper discharge segregation (workflow/rules/hopper.smk, calibration.smk; granseg.hopper_ads).
# D, S, the fines fractions, the S sweep and an optional measured reference are per hopper under
# scenes.<hopper> (segregation, calibration, reference); the calibration hopper is
# paper.calibration_scene.
hopper_segregation:
  sample_fraction: 0.05          # 1, size of a discharged sample as a share of the initial load [assumed]
  output_every: 0.05             # s, ADS output interval (sets the resolution of M(t), Q(t))
  scheme: null                   # ADS scheme; null = the solver's default (MUSCL, SSPRK)
  geometry: axisymmetric         # axisymmetric (r-weighted balance) | planar (paper's 2-D section)
  order_variants:                # which excess leaves first per variant, at the calibrated S
                                 #   (rule run_hopper_order_variant; table
                                 #   results/tables/hopper_order_variants.csv, figure
                                 #   results/figures/hopper_order_variants.png). Per variant:
                                 #   scheme (null = scheme above), geometry (balance), and
                                 #   optionally fill (well_mixed, the paper | heap), shear
                                 #   (dvx_dy, the paper's |dv_x/dy| | magnitude, sqrt(2 D:D)),
                                 #   direction (gravity, the paper's eq. 5 | shear_normal,
                                 #   along (g.n) n with n normal to the streamlines: Gray &
                                 #   Thornton 2005; Fan et al. 2014; finite-volume schemes),
                                 #   diffusivity (config, the scene's D | shear_field,
                                 #   A gamma(x, t) d^2 with diffusivity.coefficient below),
                                 #   scenes (default: every paper hopper). The paper's own
                                 #   scheme (liu-lax-wendroff) has no outlet and a fixed domain,
                                 #   so it cannot run a discharge; the schemes here bracket the
                                 #   numerical diffusion instead
    default-axi: {scheme: null, geometry: axisymmetric}      # the pipeline's runs
    default-planar: {scheme: null, geometry: planar}         # the paper's 2-D section balance
    upwind-axi: {scheme: upwind, geometry: axisymmetric}     # first order, most diffusive
    heap-axi: {scheme: null, geometry: axisymmetric, fill: heap}  # heap-filled load, both
                                 #   hoppers (the figure shows both fills at 15 and 55 deg)
    invariant-axi: {scheme: null, geometry: axisymmetric, shear: magnitude, scenes: [hopper15]}
    dfield-axi: {scheme: null, geometry: axisymmetric, diffusivity: shear_field,
                 scenes: [hopper15]}
    heap-dfield-axi: {scheme: null, geometry: axisymmetric, fill: heap,
                      diffusivity: shear_field, scenes: [hopper15]}  # the heap fill with
                                 #   the flux variant of the largest order gap (coarse mean
                                 #   closest to before the fines mean) at 15 deg [measured on
                                 #   the 15 deg flow of a full run]
    gt-axi: {scheme: null, geometry: axisymmetric, direction: shear_normal,
             scenes: [hopper15, hopper55]}  # Gray-Thornton percolation direction (issue 13)
  order_reference: default-axi   # the variant that is the paper's model in the order figure
                                 #   (paper flux, well-mixed fill); must run on every paper hopper
  heap_fill:                     # heap-filled load of the order variants (granseg.filling):
                                 #   c0 = x_f (1 + a phi(r / R(z))), phi = +1 on the axis, zero
                                 #   mean per layer
    amplitude: 0.5               # 1, a: fines excess on the axis as a share of x_f (x_f = 0.1:
                                 #   0.15 on the axis, 0.05 at the wall) [assumed: no filling data]
  flow_diagnosis:                # rule diagnose_hopper_flow (granseg.hopper_flow_diagnosis)
    band_cells: 3                # cells, depth of the surface band below the free surface [assumed]
    fit: [0.15, 0.85]            # 1, radial range of the surface-slope fit, shares of the
                                 #   outermost material column's radius [assumed]
  calibration_fines: 0.10        # 1, initial fines fraction of the calibration case [paper]
  diffusivity:
    model: config                # config: scenes.<hopper>.segregation.diffusivity (paper values)
                                 # shear: D = A <gamma> d^2, <gamma> the flow-averaged strain rate
                                 # shear_field: the field D(x, t) = A gamma(x, t) d^2, gamma the
                                 #   strain-rate magnitude of each cell at each flow sample
                                 # (d: mean of the particles' d_small and d_large) [literature]
    coefficient: 0.1             # 1, A of D = A gamma d^2; Bridgwater (1980) Powder Technol. 25,
                                 #   165; Utter & Behringer (2004) Phys. Rev. E 69, 031308: 0.04-0.11
                                 #   [literature]
    gamma_min: 0.1               # s-1, cells sheared at least this fast count as flowing (shear
                                 #   only) [assumed]
    floor: null                  # m2 s-1, lower bound of the shear_field D; null = none: D = 0 in
                                 #   stagnant cells is stable, none is needed [assumed]
    cap: null                    # m2 s-1, upper bound of the shear_field D; null = none: the step
                                 #   follows the local D; on the FEM hoppers (D up to 5e-5 m2/s
                                 #   at the outlet) it is 3-8 % shorter than with the paper's D,
                                 #   advection still dominates [measured]
  twin:                          # synthetic reference made by the model (no measured data exist)
    percolation_length: 2.0e-3   # m, the S the twin is made with (recovered by the sweep)
    refine: 2                    # 1, twin ADS grid = flow grid refined this many times per direction
    noise: 0.01                  # 1, standard deviation of Gaussian noise added to x_i/x_f
    seed: 20240                  # seed of that noise
  posterior:                     # posterior over S (granseg.uncertainty.calibrate): Gaussian
                                 #   likelihood on the x_i/x_f samples, sigma^2 = noise^2 +
                                 #   discrepancy^2 + interpolation^2, independent samples, then
                                 #   convolved in log S with N(0, discrepancy_log_S^2)
    prior: log-uniform           # p(S) ~ 1/S over the sweep's range (log-uniform | uniform) [assumed]
    grid_points: 401             # 1, log-spaced S points of the posterior grid (the sweep's
                                 #   curves interpolated linearly in log S per sample)
    level: 0.9                   # 1, credible level of the interval (equal-tailed)
    noise: null                  # 1, noise sigma of a measured reference's x_i/x_f when its CSV
                                 #   has no '# noise_sigma:' line (the twin's is twin.noise) [assumed]
    discrepancy: 0.0             # 1, model discrepancy sigma (independent per sample) for a
                                 #   measured reference [assumed]; with the twin it is measured:
                                 #   the RMS residual of the sweep's least-squares fit to the
                                 #   twin's noise-free curve (its 2x finer grid)
    discrepancy_log_S: 0.0       # 1, the discrepancy's S-like part for a measured reference: sd of
                                 #   log S convolved into the posterior [assumed]; with the twin,
                                 #   |log(S_fit / S_twin)| of that fit
    interpolation: true          # add a quarter of the held-out interpolation RMS error
  coverage:                      # does the interval mean what it says? (granseg.coverage)
    coarsen: 4                   # 1, the study's sweep grid = flow grid coarsened this many times
    twin_coarsen: 2              # 1, its twins' grid (finer than the sweep's, like the real twin)
    percolation_length: [0.7e-3, 1.4e-3, 2.5e-3, 3.5e-3]  # m, true S of the twins, off the sweep
                                 #   grid (the sweep is the calibration's) [assumed]
    seeds: [101, 202, 303]       # noise seeds per true S (twin.noise); twins = S values x seeds
  ensemble:                      # prediction ensembles (granseg.uncertainty.sample_members)
    members: 8                   # 1, members per prediction case
    seed: 4711                   # seed of the members' (S, D) draws
    coarsen: 2                   # 1, member ADS grid = flow grid coarsened this many times (cost)
    diffusivity_factor: 2.0      # 1, D prior: log-uniform in [D/f, D f]; the shear-rate
                                 #   correlation's coefficient spans 0.04-0.11 (diffusivity.coefficient)
                                 #   [literature, factor assumed]
    level: 0.9                   # 1, band level (pointwise equal-tailed quantiles)
  snapshot_fractions: [0.0, 0.25, 0.5, 0.65, 0.8, 0.95]  # 1, M/M_total of the Fig. 10
                                 #   snapshots (15 deg), chosen around the arrival of the
                                 #   surface material and of the coarse column at the outlet
  surface_tracer:                # Fig. 10 measures (hopper_ads.surface_segregation, excess_order,
                                 #   arrival_comparison); a passive tracer run (S = 0, same D
                                 #   and flow) marks the surface material
    depth: 0.01                  # m, the surface layer: the tracer layer below the initial free
                                 #   surface, and the band in which Fig. 10 measures where
                                 #   percolation segregates [assumed]
    tracer_share: 0.05           # 1, surface arrival: first sample with this tracer share [assumed]
    coarse_drop: 0.02            # 1, coarse arrival: first sample with x_i/x_f <= 0.98 [assumed]
    grid_refine: 2               # 1, Fig. 10 grid check: the same prediction on the flow grid
                                 #   refined this many times per direction; 1 = no check
    order_sensitivity:           # Fig. 10 "when" over a grid of (S, D): one run per pair with the
                                 #   prediction's initial fines and balance and a scalar D
                                 #   (hopper_ads.order_sensitivity)
      percolation_length: null   # m; null = the calibration sweep list
      diffusivity_factors: [0.5, 1.0, 4.0]  # 1, multiples of the hopper's configured D
