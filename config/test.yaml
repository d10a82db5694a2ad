# Tiny configuration for CI: `snakemake --configfile config/test.yaml`. Merged over
# config/config.yaml key by key, so only the keys that shrink the run are here: coarse ADS grid,
# a few seconds of simulated time, two-point sweeps, the quick verification set. Its outputs go
# to results-test/, so a test run never overwrites the full run's results/.
results_dir: results-test
scenes:
  drum:
    flow:
      fem:
        size_surface: 0.008      # m, one coarse FEM mesh
        warm_start_size: null    # m, no coarse first solve
        mesh_levels: [0.008, 0.006]  # m, a 2-level Table 1
        viscosity_min_calibration:
          rtol: 0.05             # 1, loose: two or three solves of the coarse mesh
          max_fine: 3            # solves at most
    elastic_check:
      layer:
        cells: 40                # cells across the 1-D layer
        dt_growth: 1.2           # 1
        dt_max: 0.05             # s
        t_end: 5.0               # s
    ads:
      nx: 48                     # cells across the drum diameter, along x
      ny: 48                     # cells across the drum diameter, along y
      t_end: 6.0                 # s
    figures:
      snapshot_times: [0.0, 2.0, 6.0]  # s
    sweeps:
      diffusivity: [8.0e-6, 16.1e-6]          # m2 s-1
      percolation_length: [0.29e-3, 0.58e-3]  # m
    convergence:
      grid_factors: [0.5, 1.0]   # 1
    ensemble:
      members: 2                 # 1, a two-member Fig. 6 band
  hopper55:
    flow:
      fem:
        mesh_size: 0.012         # m, coarse FEM mesh
        stop_mass_fraction: 0.9  # 1, stop after a tenth of the mass has left
  hopper15:
    flow:
      fem:
        mesh_size: 0.012         # m
        stop_mass_fraction: 0.9  # 1
        mesh_levels: [0.016, 0.012]  # m, a 2-level Table 1
        beverloo:                # a 2-outlet Beverloo study on the coarse mesh
          diameters: [0.025, 0.030]  # m
          k: 1.5                 # 1
          discharged_fraction: 0.05  # 1
verification:
  quick: true
figures:
  dpi: 80
studies:
  work_precision:
    ads_exact_grids: [8, 16, 32, 64]
    ads_drum_grids: [16, 24, 32, 48]
    ads_drum_reference_grid: 96
    ads_drum_t_end: 2.0
    ads_drum_timing_processes: 2
    fem_sizes: [0.015, 0.012, 0.009]
    fem_kinematic_tol: 0.03
  stability:
    ads:
      layer_ny: 16
      drum_n: 24
      t_drum: 1.0
      peclets: [0.1, 10.0, 1.0e+4]
      percolation_factors: [100.0]
      fines: [0.01, 0.99]
      under_resolved: [8]
    fem:
      size: 0.015
      max_surface_steps: 10
      lambdas: [0.3, 0.003]
      angles: [5.0]
      cohesions: [50.0]
      froudes: [1.0e-5, 1.0e-2]
      coarse: []
      cfls: [8.0]
hopper_segregation:
  sample_fraction: 0.02          # 1, the test flows discharge only a tenth of the load
  output_every: 0.02             # s
  twin:
    refine: 2
    noise: 0.001                 # 1, small: a tenth of the load gives a weak segregation signal
  coverage:                      # 4 twins of the short test flow
    coarsen: 4
    twin_coarsen: 2
    percolation_length: [1.4e-3, 2.5e-3]  # m
    seeds: [1, 2]
  ensemble:
    members: 2                   # 1, two members per case
    seed: 4711
    coarsen: 2
    diffusivity_factor: 2.0
    level: 0.9
  snapshot_fractions: [0.0, 0.05, 0.1]
  order_variants:                # five of the full list: the paper's model and the heap fill on
                                 #   both hoppers, each flux variant once (15 deg), the
                                 #   Gray-Thornton direction on both hoppers
    default-planar: null
    upwind-axi: null
    heap-dfield-axi: null
  surface_tracer:
    order_sensitivity:
      percolation_length: [1.0e-3, 2.0e-3]  # m, two runs of the short test flow
      diffusivity_factors: [1.0]            # 1
