# Two scenes of your own, from configuration alone: one hopper and one drum.
#
#   snakemake -c2 --configfile=config/examples/my_scenes.yaml scene_reports
#
# writes results/my_hopper/report.png and results/my_drum/report.png (and .pdf) and runs only
# the jobs those pages need: mesh, FEM flow, export, one ADS run and the page of each scene (the
# paper's scenes and studies are not run; `all` would run them too). Merged over config/config.yaml,
# so every key left out here is the paper's: material, particles, D and S and the numerics come
# from the paper's 55 deg hopper (scenes.hopper55) and drum (scenes.drum); see scene_defaults.
# The numerics below are coarser than the paper's so the example runs in minutes.
report_scenes: [my_hopper, my_drum]  # the pages `scene_reports` builds (null: every scene)
scenes:
  my_hopper:
    kind: hopper
    geometry:
      half_angle: 30.0           # deg, cone half-angle from the vertical
      outlet_diameter: 0.020     # m
      cylinder_height: 0.060     # m, the cone meets a vertical cylinder 60 mm above the outlet
                                 #   (its diameter: 20 mm + 2 x 60 mm x tan 30 deg = 89 mm)
      fill_height: 0.150         # m, filled flat to 150 mm above the outlet
    segregation:
      fines_fractions: [0.20]    # 1, 20 % fines, well mixed; D and S are the paper hopper's
    flow:
      fem:
        mesh_size: 0.008         # m, coarse FEM mesh (the paper hoppers use 5 mm)
        stop_mass_fraction: 0.05  # 1, stop the discharge with 5 % of the load left
        grid_dx: 2.0e-3          # m, ADS cell size (the paper hoppers use 1 mm)
  my_drum:
    kind: drum
    geometry:
      radius: 0.10               # m
      fill_fraction: 0.35        # 1, 35 % full
    rotation_rate: 1.0           # rad s-1
    flow:
      fem:
        size_surface: 0.008      # m, coarse FEM mesh in the flowing layer (the paper's 3 mm)
        warm_start_size: null    # m, no coarse first solve
    ads:
      nx: 100                    # cells across the drum diameter (2 mm; the paper's 500)
      ny: 100
