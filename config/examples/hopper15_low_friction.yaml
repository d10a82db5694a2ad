# A flow variant of the paper's 15 deg hopper: does a lower friction angle make its crater
# avalanche? In the FEM discharge of hopper15 the free surface never reaches the model's angle of
# repose, atan(sin phi) = 17.5 deg at phi = 18.4 deg (largest slope 16.4 deg,
# results/tables/hopper_flow_diagnosis.csv), so nothing rolls to the centre line. This scene is
# hopper15 with phi = 12 deg (repose 11.7 deg, below the 12-13 deg crater of hopper15) and the
# wall friction lowered from 0.31 to tan 12 deg = 0.21, since a wall rougher than the bulk
# would shear inside the bulk instead. Every other value is hopper15's, written out because a
# scene of one's own inherits the 55 deg hopper's values.
#
#   snakemake -c2 --configfile=config/examples/hopper15_low_friction.yaml scene_reports
#
# runs mesh, FEM discharge, export, one ADS run (S = 2 mm, the paper's calibrated value) and the
# page results/hopper15_phi12/report.png.
report_scenes: [hopper15_phi12]
scenes:
  hopper15_phi12:
    kind: hopper
    geometry:
      half_angle: 15.0
      fill_height: 0.210
      outlet_diameter: 0.025
      cylinder_height: 0.0
    material:
      density: 1500.0
      youngs_modulus: 3.65e+6
      poisson_ratio: 0.065
      friction_angle: 12.0       # deg (hopper15: 18.4)
      cohesion: 0.0
      dilation_angle: 0.1
      wall_friction: 0.21        # 1, tan 12 deg (hopper15: 0.31)
    particles:
      d_small: 1.16e-3
      d_large: 2.24e-3
    segregation:
      diffusivity: 0.6e-6
      percolation_length: 2.0e-3
      fines_fractions: [0.10]
    flow:
      source: fem
      fem:
        rheology: drucker_prager
        mesh_size: 0.005
        regularisation: 0.01
        viscosity_min: 0.2
        stop_mass_fraction: 0.003
        stop_rate_fraction: 0.02
        grid_dx: 1.0e-3
    ads:
      nx: 60
      ny: 300
      scheme: null
      dt: null
      t_end: 30.0
      steady_tol: null
