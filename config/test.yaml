# Tiny configuration for CI: `snakemake --configfile config/test.yaml`. Merged over
# config/config.yaml key by key, so only the keys that shrink the run are here: coarse ADS grid,
# a few seconds of simulated time, two-point sweeps, the quick verification set.
scenes:
  drum:
    flow:
      fem:
        size_surface: 0.008      # m, one coarse FEM mesh
        warm_start_size: null    # m, no coarse first solve
        mesh_levels: [0.008, 0.006]  # m, a 2-level Table 1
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
verification:
  quick: true
figures:
  dpi: 80
