$schema: "https://json-schema.org/draft/2020-12/schema"
title: granseg pipeline configuration
description: >-
  Scenes (any number of drums and hoppers) with their physical parameters, flow source, ADS
  settings and parameter sweeps; the roles of the paper's studies. SI units unless stated;
  angles in degrees.
type: object
additionalProperties: false
required: [scenes, paper, verification, figures]
properties:
  results_dir:
    type: string
    minLength: 1
    default: results
    description: >-
      Directory (relative to the workflow) under which every output is written, by scene, with
      figures/, tables/, verification/ and logs/ beside the scenes.
  verbose:
    type: boolean
    default: false
    description: >-
      Log the libraries' INFO messages too (scikit-fem's assembly notes, matplotlib) in each
      job's log; off, a log holds granseg's progress lines and every warning. Changes no result.
  scenes:
    type: object
    description: >-
      The simulated systems, by name (used in paths: letters, digits, _ and -). Each has a kind;
      keys it leaves out come from the scene of scene_defaults for its kind (granseg.scenes).
    minProperties: 1
    propertyNames: {pattern: "^[A-Za-z][A-Za-z0-9_-]*$"}
    additionalProperties: {$ref: "#/$defs/scene"}
  report_scenes:
    type: ["array", "null"]
    items: {type: string}
    default: null
    description: >-
      Scenes whose one-page report the target scene_reports builds; null = every configured
      scene (FEM flow).
  scene_defaults:
    type: object
    description: >-
      By kind, the scene whose keys fill those another scene of that kind leaves out (not the
      keys of the paper's studies).
    additionalProperties: false
    properties:
      drum: {type: string, description: "Default drum scene."}
      hopper: {type: string, description: "Default hopper scene."}
  paper:
    type: object
    description: >-
      Which scene plays which part in the paper's studies; the workflow's rules read these roles
      and name no scene. null (or an empty list) = that study is not run.
    additionalProperties: false
    required: [drum_scene, hopper_scenes, calibration_scene, prediction_scene]
    properties:
      drum_scene:
        type: string
        description: >-
          Drum of Figs. 4-7, the drum run table (Fig. 7 sweeps, ADS grid study), the Table 1 drum
          rows, the elastic check and the work-precision studies; needs sweeps, convergence and
          reference.
      hopper_scenes:
        type: array
        items: {type: string}
        description: Hoppers of the paper's studies (axisymmetric-vs-planar comparison).
      calibration_scene:
        type: ["string", "null"]
        description: Hopper of the S sweep, the synthetic twin and Figs. 8, 9 and 12.
      prediction_scene:
        type: ["string", "null"]
        description: Hopper of the prediction at the calibrated S (Figs. 10 and 11).
  verification:
    type: object
    description: ADS verification against exact solutions.
    additionalProperties: false
    required: [quick]
    properties:
      quick:
        type: boolean
        description: Run the reduced (fewer, coarser) set of verification cases.
  studies:
    type: object
    description: Work-precision studies and the stability map (workflow/rules/studies.smk).
    additionalProperties: false
    required: [work_precision, stability]
    properties:
      work_precision:
        type: object
        additionalProperties: false
        required: [ads_exact_grids, ads_drum_grids, ads_drum_reference_grid, ads_drum_t_end,
                   ads_drum_timing_processes, include_numpy_backend, fem_sizes, fem_kinematic_tol, fem_grid_spacing,
                   ads_steady_tol]
        properties:
          ads_exact_grids: {type: array, minItems: 4, items: {type: integer, minimum: 4},
                            description: "Cells across the layer of the exact-solution cases (>= 4 grids)."}
          ads_drum_grids: {type: array, minItems: 4, items: {type: integer, minimum: 8},
                           description: "Cells across the lens-drum diameter (>= 4 grids)."}
          ads_drum_reference_grid: {type: integer, minimum: 16,
                                    description: "Reference drum grid; a multiple of every drum grid."}
          ads_drum_t_end: {type: number, exclusiveMinimum: 0, description: "Simulated time of the drum comparison, s."}
          ads_drum_timing_processes: {type: integer, minimum: 1, description: "Processes in which each drum study run is timed (the median is reported)."}
          include_numpy_backend: {type: boolean, description: "Also time the NumPy backend of the paper's scheme."}
          fem_sizes: {type: array, minItems: 3, items: {type: number, exclusiveMinimum: 0},
                      description: "FEM element sizes, m (>= 3 levels); the finest is the reference."}
          fem_kinematic_tol: {type: number, exclusiveMinimum: 0, description: "Free-surface steady threshold, 1."}
          fem_grid_spacing: {type: number, exclusiveMinimum: 0, description: "Contract grid spacing of the exports, m."}
          ads_steady_tol: {type: number, exclusiveMinimum: 0, description: "ADS steady tolerance on each export, s-1."}
      stability:
        type: object
        additionalProperties: false
        required: [ads, fem]
        properties:
          ads: {type: object, description: "Keyword arguments of granseg.studies.stability.ads_rows."}
          fem: {type: object, description: "Keyword arguments of granseg.studies.stability.fem_rows."}
  hopper_segregation:
    type: object
    description: Hopper discharge segregation, S calibration and its synthetic twin (granseg.hopper_ads).
    additionalProperties: false
    required: [sample_fraction, output_every, scheme, geometry, calibration_fines, diffusivity,
               twin, posterior, coverage, ensemble, snapshot_fractions, flow_diagnosis]
    properties:
      sample_fraction: {type: number, exclusiveMinimum: 0, exclusiveMaximum: 1,
                        description: "Discharged sample size, share of the initial load, 1."}
      output_every: {type: number, exclusiveMinimum: 0, description: "ADS output interval, s."}
      scheme: {type: ["string", "null"], description: "ADS scheme name; null = default."}
      geometry: {enum: [axisymmetric, planar], description: "Balance of the hopper ADS runs."}
      flow_diagnosis:
        type: object
        additionalProperties: false
        required: [band_cells, fit]
        description: Hopper flow diagnosis (rule diagnose_hopper_flow).
        properties:
          band_cells: {type: integer, minimum: 1, description: "Surface band depth, cells."}
          fit:
            type: array
            minItems: 2
            maxItems: 2
            items: {type: number, minimum: 0, maximum: 1}
            description: Radial range of the slope fit, shares of the surface radius.
      order_variants:
        type: [object, "null"]
        description: >-
          Variants of the hopper order study (rule run_hopper_order_variant), by label: the ADS
          scheme (null = scheme above), the balance, the fill, the flux's shear measure,
          direction and D model, and the hoppers of each; rows of results/tables/hopper_order_variants.csv.
          Empty, null or absent = no table; a variant set to null is left out.
        additionalProperties:
          type: [object, "null"]
          additionalProperties: false
          required: [scheme, geometry]
          properties:
            scheme: {type: ["string", "null"], description: "ADS scheme; null = scheme above."}
            geometry: {enum: [axisymmetric, planar], description: "Balance of the run."}
            fill: {enum: [well_mixed, heap],
                   description: "Initial fill: well mixed (paper) or heap filled (heap_fill)."}
            shear: {enum: [dvx_dy, magnitude],
                    description: "Shear rate of the flux: |dv_x/dy| (paper) or sqrt(2 D:D)."}
            direction: {enum: [gravity, shear_normal],
                        description: "Percolation direction: along gravity (paper) or along
                          the gravity component normal to the local shear plane
                          (Gray-Thornton; finite-volume schemes only)."}
            diffusivity: {enum: [config, shear_field],
                          description: "D: the scene's configured value or A gamma(x, t) d^2."}
            scenes:
              type: ["array", "null"]
              minItems: 1
              items: {type: string}
              description: "Hoppers that run the variant (paper hoppers); null = all."
      order_reference:
        type: ["string", "null"]
        description: "Order variant drawn as the paper's model in the order figure."
      heap_fill:
        type: object
        additionalProperties: false
        required: [amplitude]
        properties:
          amplitude: {type: number, minimum: 0, maximum: 1,
                      description: "Heap-fill amplitude a (fines excess on the axis / x_f), 1."}
      calibration_fines: {type: number, exclusiveMinimum: 0, maximum: 1,
                          description: "Initial fines fraction of the calibration case, 1."}
      diffusivity:
        type: object
        additionalProperties: false
        required: [model, coefficient, gamma_min]
        properties:
          model: {enum: [config, shear, shear_field],
                  description: "Configured D, D = A <gamma> d^2, or the field D(x, t) = A gamma(x, t) d^2."}
          coefficient: {type: number, exclusiveMinimum: 0, description: "A of D = A gamma d^2, 1."}
          gamma_min: {type: number, minimum: 0, description: "Flowing-cell strain-rate threshold, s-1."}
          floor: {type: ["number", "null"], minimum: 0,
                  description: "Lower bound of the shear_field D, m2 s-1; null = none."}
          cap: {type: ["number", "null"], minimum: 0,
                description: "Upper bound of the shear_field D, m2 s-1; null = none."}
      twin:
        type: object
        additionalProperties: false
        required: [percolation_length, refine, noise, seed]
        properties:
          percolation_length: {type: number, exclusiveMinimum: 0, description: "S of the twin, m."}
          refine: {type: integer, minimum: 2, description: "Grid refinement of the twin run, 1."}
          noise: {type: number, minimum: 0, description: "Noise standard deviation on x_i/x_f, 1."}
          seed: {type: integer, minimum: 0, description: "Seed of the noise."}
      posterior:
        type: object
        description: Posterior over S of the calibration (granseg.uncertainty.calibrate).
        additionalProperties: false
        required: [prior, grid_points, level, noise, discrepancy, discrepancy_log_S,
                   interpolation]
        properties:
          prior: {enum: [log-uniform, uniform], description: "Prior over the sweep's S range."}
          grid_points: {type: integer, minimum: 11, description: "Posterior grid points, 1."}
          level: {type: number, exclusiveMinimum: 0, exclusiveMaximum: 1,
                  description: "Credible level of the interval, 1."}
          noise: {type: ["number", "null"], exclusiveMinimum: 0,
                  description: "Noise sigma of a measured reference's x_i/x_f, 1; null = from its CSV."}
          discrepancy: {type: number, minimum: 0,
                        description: "Model discrepancy sigma of a measured reference, 1."}
          discrepancy_log_S: {type: number, minimum: 0,
                              description: "S-like discrepancy of a measured reference, sd of log S."}
          interpolation: {type: boolean,
                          description: "Add the held-out interpolation error (a quarter) to sigma."}
      coverage:
        type: object
        description: Coverage of the credible interval over synthetic twins (granseg.coverage).
        additionalProperties: false
        required: [coarsen, twin_coarsen, percolation_length, seeds]
        properties:
          coarsen: {type: integer, minimum: 1, description: "Sweep grid coarsening, 1."}
          twin_coarsen: {type: integer, minimum: 1, description: "Twin grid coarsening, 1."}
          percolation_length:
            type: array
            minItems: 1
            items: {type: number, exclusiveMinimum: 0}
            description: "True S of the twins, m."
          seeds:
            type: array
            minItems: 1
            items: {type: integer, minimum: 0}
            description: "Noise seeds per true S."
      ensemble:
        type: object
        description: Prediction ensembles drawn from the S posterior and the D prior.
        additionalProperties: false
        required: [members, seed, coarsen, diffusivity_factor, level]
        properties:
          members: {type: integer, minimum: 1, description: "Members per case, 1."}
          seed: {type: integer, minimum: 0, description: "Seed of the draws."}
          coarsen: {type: integer, minimum: 1, description: "Member grid coarsening, 1."}
          diffusivity_factor: {type: number, minimum: 1,
                               description: "D prior: log-uniform in [D/f, D f], 1."}
          level: {type: number, exclusiveMinimum: 0, exclusiveMaximum: 1,
                  description: "Band level, 1."}
      snapshot_fractions:
        type: array
        minItems: 1
        items: {type: number, minimum: 0, maximum: 1}
        description: "M/M_total of the Fig. 10 snapshots, 1."
      surface_tracer:
        type: object
        description: >-
          Fig. 10 measures: the surface layer in which segregation is measured; a passive
          tracer run (S = 0, same D and flow) marking the material that starts in it; the
          thresholds of the arrivals at the outlet; a refined-grid repeat of the measures.
        additionalProperties: false
        required: [depth, tracer_share, coarse_drop, grid_refine, order_sensitivity]
        properties:
          depth: {type: number, exclusiveMinimum: 0,
                  description: "Tracer layer thickness below the initial free surface, m."}
          tracer_share: {type: number, exclusiveMinimum: 0, exclusiveMaximum: 1,
                         description: "Surface arrival: first sample with this tracer share, 1."}
          coarse_drop: {type: number, exclusiveMinimum: 0, exclusiveMaximum: 1,
                        description: "Coarse arrival: first sample with x_i/x_f <= 1 - this, 1."}
          grid_refine: {type: integer, minimum: 1,
                        description: "Fig. 10 measures repeated on the ADS grid refined this many times, 1; 1 = no check."}
          order_sensitivity:
            type: object
            description: >-
              Fig. 10 "when" over a grid: the excess order (which excess leaves first) of one
              run per pair of S and D (granseg.hopper_ads.order_sensitivity).
            additionalProperties: false
            required: [percolation_length, diffusivity_factors]
            properties:
              percolation_length:
                type: ["array", "null"]
                minItems: 1
                items: {type: number, minimum: 0}
                description: "S values, m; null = the calibration sweep list."
              diffusivity_factors:
                type: array
                minItems: 1
                items: {type: number, exclusiveMinimum: 0}
                description: "Multiples of the hopper's configured scalar D, 1."
  figures:
    type: object
    description: Figure output settings.
    additionalProperties: false
    required: [dpi]
    properties:
      dpi:
        type: integer
        minimum: 50
        maximum: 1200
        description: Resolution of PNG figures, dots per inch.

$defs:
  scene:
    type: object
    description: A drum or a hopper scene, by its kind.
    required: [kind]
    properties:
      kind: {enum: [drum, hopper], description: "drum (quasi-2-D rotating drum) or hopper (conical, axisymmetric)."}
    if: {properties: {kind: {const: drum}}}
    then: {$ref: "#/$defs/drum"}
    else: {$ref: "#/$defs/hopper"}
  positive:
    type: number
    exclusiveMinimum: 0
  nonnegative:
    type: number
    minimum: 0
  fraction:
    type: number
    minimum: 0
    maximum: 1
  nullable_positive:
    type: ["number", "null"]
    exclusiveMinimum: 0

  material:
    type: object
    description: Mohr-Coulomb elasto-plastic parameters of the bulk material (FEM flow).
    additionalProperties: false
    required: [density, youngs_modulus, poisson_ratio, friction_angle, cohesion, dilation_angle,
               wall_friction]
    properties:
      density: {$ref: "#/$defs/positive", description: "Bulk density, kg m-3."}
      youngs_modulus: {$ref: "#/$defs/positive", description: "Young's modulus, Pa."}
      poisson_ratio:
        type: number
        minimum: 0
        exclusiveMaximum: 0.5
        description: Poisson's ratio, 1.
      friction_angle:
        type: number
        exclusiveMinimum: 0
        exclusiveMaximum: 90
        description: Internal friction angle, deg.
      cohesion: {$ref: "#/$defs/nonnegative", description: "Cohesion, Pa."}
      dilation_angle:
        type: number
        minimum: 0
        exclusiveMaximum: 90
        description: Dilation angle, deg.
      wall_friction: {$ref: "#/$defs/nonnegative", description: "Wall friction coefficient, 1."}

  particles:
    type: object
    description: Particle diameters of the binary mixture.
    additionalProperties: false
    required: [d_small, d_large]
    properties:
      d_small: {$ref: "#/$defs/positive", description: "Diameter of the small particles, m."}
      d_large: {$ref: "#/$defs/positive", description: "Diameter of the large particles, m."}

  fem:
    type: object
    description: Settings of the FEM flow solve (used when flow.source is fem).
    additionalProperties: true
    properties:
      mesh_levels:
        type: array
        minItems: 1
        items: {$ref: "#/$defs/positive"}
        description: Target element sizes of the FEM mesh study, m.
      regularisation:
        $ref: "#/$defs/positive"
        description: Strain-rate regularisation lambda of the plastic viscosity, s-1.

  fem_drum:
    type: object
    description: FEM flow of the drum (granseg.fem.drum), used when flow.source is fem.
    additionalProperties: false
    required: [rheology, size_surface, regularisation, viscosity_min]
    properties:
      rheology:
        enum: [drucker_prager, mu_i]
        description: Plastic rheology (Drucker-Prager matched to Mohr-Coulomb, or mu(I)).
      size_surface:
        type: number
        exclusiveMinimum: 0
        maximum: 0.015
        description: Element size in the flowing layer of the run exported to the ADS, m.
      warm_start_size:
        $ref: "#/$defs/nullable_positive"
        default: null
        description: Element size of a coarser first solve whose surface starts the run, m.
      regularisation:
        $ref: "#/$defs/positive"
        description: Strain-rate regularisation lambda of the plastic viscosity, s-1.
      viscosity_min:
        $ref: "#/$defs/positive"
        description: >-
          Viscosity floor eta_min, Pa s. A model choice: it sets the flowing-layer thickness.
      viscosity_min_calibration:
        type: object
        additionalProperties: false
        required: [enabled]
        description: >-
          Rule calibrate_viscosity_floor: eta_min whose FEM delta0 matches the DEM delta0
          (granseg.fem.drum_calibration). When enabled, the drum run and its Table 1 rows take
          eta_min from its JSON instead of viscosity_min.
        properties:
          enabled: {type: boolean, description: Calibrate eta_min (true) or use viscosity_min.}
          target:
            $ref: "#/$defs/nullable_positive"
            description: delta0 to match, m; null = flow.lens.delta0.
          initial:
            type: array
            minItems: 2
            maxItems: 2
            items: {$ref: "#/$defs/positive"}
            description: First two eta_min of the secant, Pa s.
          bounds:
            type: array
            minItems: 2
            maxItems: 2
            items: {$ref: "#/$defs/positive"}
            description: Range eta_min is kept in, Pa s.
          rtol: {type: number, exclusiveMinimum: 0, exclusiveMaximum: 1,
                 description: Accept the run-mesh solve at this relative delta0 error.}
          coarse_rtol: {type: number, exclusiveMinimum: 0, exclusiveMaximum: 1,
                        description: Stop the coarse-mesh secant at this relative error.}
          coarse_size:
            $ref: "#/$defs/nullable_positive"
            description: Coarse-stage element size, m; null = warm_start_size.
          max_coarse: {type: integer, minimum: 2, description: Coarse solves at most.}
          max_fine: {type: integer, minimum: 1, description: Run-mesh solves at most.}
      mesh_levels:
        type: array
        minItems: 2
        items:
          type: number
          exclusiveMinimum: 0
          maximum: 0.015
        description: >-
          Element sizes size_surface of the Table 1 mesh study, m; at least two; absent = no
          Table 1 rows.
      table1_points:
        type: integer
        minimum: 2
        default: 10
        description: Stations along the free surface of the Table 1 velocity difference.

  fem_hopper:
    type: object
    description: FEM discharge of a hopper (granseg.fem.hopper).
    additionalProperties: false
    required: [rheology, mesh_size, regularisation, viscosity_min]
    properties:
      rheology:
        enum: [drucker_prager, mu_i]
        description: Plastic rheology.
      mesh_size:
        type: number
        exclusiveMinimum: 0
        maximum: 0.03
        description: Element size, m.
      regularisation:
        $ref: "#/$defs/positive"
        description: Strain-rate regularisation lambda, s-1.
      viscosity_min:
        $ref: "#/$defs/positive"
        description: Viscosity floor eta_min, Pa s (a model choice; it changes the discharge rate).
      stop_mass_fraction:
        type: number
        minimum: 0
        exclusiveMaximum: 1
        description: Share of the initial mass left at which the discharge run stops, 1.
      stop_rate_fraction:
        type: number
        minimum: 0
        exclusiveMaximum: 1
        description: >-
          The discharge run also stops when the rate W falls below this share of its steady
          value (the flow has stopped), 1.
      max_stages:
        type: integer
        minimum: 1
        description: Largest number of quasi-static discharge stages, 1.
      grid_dx:
        $ref: "#/$defs/positive"
        description: Cell size of the exported ADS grid, m.
      mesh_levels:
        type: array
        minItems: 2
        items: {type: number, exclusiveMinimum: 0, maximum: 0.03}
        description: Element sizes of this hopper's Table 1 mesh study, m; absent = no rows.
      beverloo:
        type: object
        description: >-
          Beverloo study (rule run_beverloo_study): steady-phase discharge rate for several outlet
          diameters and the fit W = C rho sqrt(g) (D0 - k d)^n; absent = no study.
        additionalProperties: false
        required: [diameters, k, discharged_fraction]
        properties:
          diameters:
            type: array
            minItems: 2
            items: {type: number, exclusiveMinimum: 0, maximum: 0.1}
            description: Outlet diameters D0, m.
          k:
            type: number
            minimum: 0
            description: Beverloo's empty-annulus coefficient k, 1.
          discharged_fraction:
            type: number
            exclusiveMinimum: 0
            maximum: 1
            description: Share of the load each run discharges (W is the median over it), 1.

  ads:
    type: object
    description: Grid and time integration of the advection-diffusion-segregation solve.
    additionalProperties: false
    required: [nx, ny, t_end]
    properties:
      nx:
        type: integer
        minimum: 4
        description: Number of ADS cells along x (drum diameter, or hopper radius).
      ny:
        type: integer
        minimum: 4
        description: Number of ADS cells along y.
      scheme:
        type: ["string", "null"]
        default: null
        description: ADS scheme name; null selects granseg.ads.DEFAULT_SCHEME.
      dt:
        $ref: "#/$defs/nullable_positive"
        default: null
        description: Fixed time step, s; null lets the solver choose a stable step.
      t_end: {$ref: "#/$defs/positive", description: "Simulated time, s."}
      steady_tol:
        $ref: "#/$defs/nullable_positive"
        default: null
        description: Stop before t_end once max |dc/dt| falls below this, s-1; null runs to t_end.
      steady_solver:
        enum: [explicit, implicit]
        default: explicit
        description: >-
          How steady runs reach the steady state: explicit time marching, or the implicit
          pseudo-transient solve (needs steady_tol).

  elastic_check:
    type: object
    description: >-
      Check that E, nu and the dilation angle of the paper drum's material do not change the FEM
      velocity field (granseg.fem.elastic, granseg.fem.evp_layer; rule check_elastic_constants).
    additionalProperties: false
    required: [exaggerated_modulus_factor, exaggerated_dilation_angle, picard_tol,
               picard_max_iter, newton_tol, layer]
    properties:
      exaggerated_modulus_factor:
        type: number
        exclusiveMinimum: 0
        exclusiveMaximum: 1
        description: Factor on E of the control case (psi = 0), 1.
      exaggerated_dilation_angle:
        type: number
        exclusiveMinimum: 0
        maximum: 5
        description: Dilation angle of the control case, deg.
      picard_tol:
        type: number
        exclusiveMinimum: 0
        maximum: 0.1
        description: Relative change of the volume source that ends the Picard updates, 1.
      picard_max_iter:
        type: integer
        minimum: 1
        description: Largest number of Picard updates of the volume source.
      newton_tol:
        type: number
        exclusiveMinimum: 0
        maximum: 1.0e-6
        description: Newton tolerance (scaled residual) of the drum re-solves, 1.
      layer:
        type: object
        description: 1-D elasto-viscoplastic layer (depth delta0, angle the repose angle).
        additionalProperties: false
        required: [cells, dt_initial, dt_growth, dt_max, t_end]
        properties:
          cells: {type: integer, minimum: 4, description: "Cells across the layer."}
          dt_initial: {$ref: "#/$defs/positive", description: "First time step, s."}
          dt_growth:
            type: number
            minimum: 1
            maximum: 2
            description: Growth factor of the time step per step, 1.
          dt_max: {$ref: "#/$defs/positive", description: "Largest time step, s."}
          t_end: {$ref: "#/$defs/positive", description: "Simulated start-up time, s."}

  segregation_drum:
    type: object
    description: ADS model parameters of eq. (5).
    additionalProperties: false
    required: [diffusivity, percolation_length, initial_fines]
    properties:
      diffusivity: {$ref: "#/$defs/nonnegative", description: "Diffusion coefficient D, m2 s-1."}
      percolation_length:
        $ref: "#/$defs/nonnegative"
        description: Percolation length scale S, m.
      initial_fines:
        $ref: "#/$defs/fraction"
        description: Well-mixed initial concentration of small particles c0, 1.

  drum:
    type: object
    description: >-
      Quasi-2-D rotating drum. sweeps, convergence and reference are the paper drum's studies
      (paper.drum_scene); another drum runs its baseline ADS run and report only.
    additionalProperties: false
    required: [kind, geometry, rotation_rate, gravity, material, particles, segregation, flow,
               ads, figures]
    properties:
      kind: {const: drum, description: "Kind of scene."}
      geometry:
        type: object
        description: Drum geometry.
        additionalProperties: false
        required: [radius, fill_fraction]
        properties:
          radius: {$ref: "#/$defs/positive", description: "Drum radius R0, m."}
          fill_fraction:
            type: number
            exclusiveMinimum: 0
            exclusiveMaximum: 1
            description: >-
              Filled fraction of the drum volume, 1 (the FEM drum meshes 0.05 to 0.95;
              granseg.scenes.check).
      rotation_rate: {$ref: "#/$defs/positive", description: "Angular speed omega, rad s-1."}
      gravity: {$ref: "#/$defs/positive", description: "Gravitational acceleration along -y, m s-2."}
      material: {$ref: "#/$defs/material"}
      particles: {$ref: "#/$defs/particles"}
      segregation: {$ref: "#/$defs/segregation_drum"}
      flow:
        type: object
        description: Source of the bulk flow field.
        additionalProperties: false
        required: [source]
        properties:
          source:
            enum: [lens, fem]
            description: >-
              lens = analytic thin-layer field (granseg.flows.analytic.lens_drum); fem = FEM flow
              exported on the ADS grid.
          lens:
            type: object
            description: Analytic thin-layer ("lens") drum flow.
            additionalProperties: false
            required: [delta0]
            properties:
              delta0:
                $ref: "#/$defs/positive"
                description: Maximum flowing-layer thickness at the drum centre, m.
          fem: {$ref: "#/$defs/fem_drum"}
      elastic_check: {$ref: "#/$defs/elastic_check"}
      ads: {$ref: "#/$defs/ads"}
      figures:
        type: object
        description: Drum figure settings.
        additionalProperties: false
        required: [snapshot_times]
        properties:
          snapshot_times:
            type: array
            minItems: 1
            items: {$ref: "#/$defs/nonnegative"}
            description: Times of the Fig. 5 snapshots, s (each at most ads.t_end).
          snapshot_grid_factor:
            type: number
            exclusiveMinimum: 0
            maximum: 8
            default: 1.0
            description: >-
              Factor on ads.nx and ads.ny of the time-stepped Fig. 5 run, 1 (it runs to the last
              snapshot time).
      sweeps:
        type: object
        description: Fig. 7 parameter sweeps, each with the other parameter at its baseline value.
        additionalProperties: false
        required: [diffusivity, percolation_length]
        properties:
          diffusivity:
            type: array
            minItems: 1
            items: {$ref: "#/$defs/nonnegative"}
            description: Diffusion coefficients D of Fig. 7a, m2 s-1.
          percolation_length:
            type: array
            minItems: 1
            items: {$ref: "#/$defs/nonnegative"}
            description: Percolation lengths S of Fig. 7b, m.
      ensemble:
        type: ["object", "null"]
        description: >-
          Fig. 6 band of the paper drum (granseg.drum_ensemble): steady ADS members with D and
          S log-uniform within a factor of their configured values; null = no band.
        additionalProperties: false
        required: [members, seed, grid_factor, diffusivity_factor, percolation_factor, level]
        properties:
          members: {type: integer, minimum: 1, description: "Member runs, one job each."}
          seed: {type: integer, minimum: 0, description: "Seed of the members' (D, S) draws."}
          grid_factor:
            type: number
            exclusiveMinimum: 0
            maximum: 8
            description: Factor on ads.nx and ads.ny of the member runs, 1.
          diffusivity_factor: {type: number, minimum: 1, description: "D prior: log-uniform in [D/f, D f], 1."}
          percolation_factor: {type: number, minimum: 1, description: "S prior: log-uniform in [S/f, S f], 1."}
          level: {type: number, exclusiveMinimum: 0, exclusiveMaximum: 1, description: "Band level, 1."}
      convergence:
        type: object
        description: ADS grid-dependence study of the baseline case.
        additionalProperties: false
        required: [grid_factors]
        properties:
          grid_factors:
            type: array
            minItems: 2
            items:
              type: number
              exclusiveMinimum: 0
              maximum: 8
            description: Factors applied to ads.nx and ads.ny, 1; at least two.
      reference:
        type: object
        description: Optional reference data files (with a provenance header).
        additionalProperties: false
        properties:
          dem_centreline:
            type: ["string", "null"]
            description: >-
              CSV of steady DEM c_s along the centre line (columns delta_over_R0, c_small); null
              when not available.

  hopper:
    type: object
    description: Conical hopper discharge (axisymmetric); consumed by the FEM work.
    additionalProperties: false
    required: [kind, geometry, gravity, material, particles, segregation, flow, ads]
    properties:
      kind: {const: hopper, description: "Kind of scene."}
      geometry:
        type: object
        description: >-
          Hopper geometry: a cone from the outlet, optionally meeting a vertical cylinder
          (cylinder_height or cylinder_diameter), filled flat to fill_height.
        additionalProperties: false
        required: [half_angle, fill_height, outlet_diameter]
        properties:
          half_angle:
            type: number
            exclusiveMinimum: 0
            exclusiveMaximum: 90
            description: Cone half-angle measured from the vertical axis, deg.
          fill_height: {$ref: "#/$defs/positive", description: "Initial fill height, m."}
          outlet_diameter: {$ref: "#/$defs/positive", description: "Outlet diameter, m."}
          cylinder_height:
            type: ["number", "null"]
            minimum: 0
            description: >-
              Height above the outlet plane at which the cone meets a vertical cylinder, m (0 or
              null = a purely conical vessel).
          cylinder_diameter:
            $ref: "#/$defs/positive"
            description: >-
              Instead of cylinder_height: diameter of the vertical cylinder, m (the cone widens
              from the outlet until it is this wide).
          height:
            $ref: "#/$defs/positive"
            description: Height of the vessel's top above the outlet plane, m; absent = unchecked.
          assumed:
            type: boolean
            description: True when some dimensions are assumptions (see note).
          note:
            type: string
            description: Which values are assumed and why.
      gravity: {$ref: "#/$defs/positive", description: "Gravitational acceleration along -y, m s-2."}
      material: {$ref: "#/$defs/material"}
      particles: {$ref: "#/$defs/particles"}
      segregation:
        type: object
        description: ADS model parameters of eq. (5).
        additionalProperties: false
        required: [diffusivity, percolation_length, fines_fractions]
        properties:
          diffusivity: {$ref: "#/$defs/nonnegative", description: "Diffusion coefficient D, m2 s-1."}
          percolation_length:
            anyOf:
              - {$ref: "#/$defs/nonnegative"}
              - {const: calibrated}
            description: >-
              Percolation length scale S, m; or `calibrated`: the S of the paper's calibration
              (paper.calibration_scene), which then runs.
          fines_fractions:
            type: array
            minItems: 1
            items: {$ref: "#/$defs/fraction"}
            description: Initial well-mixed fines mass fractions to simulate, 1.
      flow:
        type: object
        description: Source of the bulk flow field.
        additionalProperties: false
        required: [source]
        properties:
          source:
            enum: [fem]
            description: Hopper flows come from the FEM solver.
          fem: {$ref: "#/$defs/fem_hopper"}
      ads: {$ref: "#/$defs/ads"}
      calibration:
        type: object
        description: Calibration of S against measured discharge data (paper Fig. 9).
        additionalProperties: false
        properties:
          percolation_length:
            type: array
            minItems: 1
            items: {$ref: "#/$defs/positive"}
            description: Candidate percolation lengths S, m.
      reference:
        type: object
        description: Optional measured data files (with a provenance header).
        additionalProperties: false
        properties:
          discharge:
            type: ["string", "null"]
            description: CSV of measured x_i/x_f vs M/M_total; null when not available.
