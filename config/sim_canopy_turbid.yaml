# Grass canopy of the simulated world, a turbid medium (sim::CanopyConfig; sources in
# docs/simulator.md, "Grass canopy"). A beam's first return comes from a blade inside the
# canopy: gap probability exp(-G * L(depth) / cos(theta)), L the cumulative leaf area index
# from the top down, leaf area density growing as depth^p. Read by `simulate --canopy FILE`
# (and evaluate_remission / evaluate_map / label_bag). The turbid medium switched on; everything
# else is the built-in default (a gtest checks it). With it, run the sweep assembler with
# normals/max_residual 0.015 and normals/max_residual_far 0.008 (blade depths scatter grass
# points ~1 cm in height near the laser; docs/simulator.md, "Grass canopy").
volume: true
edge_mixing: false                      # true = footprints mix at lawn edges (config/sim_canopy_edges.yaml)
grass_leaf_area_index: 4.5              # [m^2/m^2] dense mown turf
dry_grass_leaf_area_index: 2.5          # [m^2/m^2] dry, sparser patches
tile_joint_grass_leaf_area_index: 1.5   # [m^2/m^2] tufts in tile joints
leaf_projection: 0.5                    # G, spherical leaf angle distribution
profile_exponent: 1.0                   # p, densest near the crowns
unmown_share: 0                         # share of grass cells in unmown patches (sim_canopy_unmown.yaml: 0.1)
unmown_height_min_m: 0.08               # [m] canopy of unmown patches: one height per patch,
unmown_height_max_m: 0.15               # [m] between these
