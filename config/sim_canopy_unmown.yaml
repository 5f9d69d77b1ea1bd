# Grass canopy of the simulated world, a turbid medium (sim::CanopyConfig; sources in
# docs/simulator.md, "Grass canopy"). A beam's first return comes from a blade inside the
# canopy: gap probability exp(-G * L(depth) / cos(theta)), L the cumulative leaf area index
# from the top down, leaf area density growing as depth^p. Read by `simulate --canopy FILE`
# (and evaluate_remission / evaluate_map / label_bag). config/sim_canopy_turbid.yaml with 10 % of
# the lawns in unmown patches of 8-15 cm (a gtest checks that it differs in unmown_share only).
volume: true
edge_mixing: false                      # as config/sim_canopy_turbid.yaml
grass_leaf_area_index: 4.5              # [m^2/m^2] dense mown turf
dry_grass_leaf_area_index: 2.5          # [m^2/m^2] dry, sparser patches
tile_joint_grass_leaf_area_index: 1.5   # [m^2/m^2] tufts in tile joints
leaf_projection: 0.5                    # G, spherical leaf angle distribution
profile_exponent: 1.0                   # p, densest near the crowns
unmown_share: 0.1                       # share of grass cells in unmown patches (strips along trees, beds)
unmown_height_min_m: 0.08               # [m] canopy of unmown patches: one height per patch,
unmown_height_max_m: 0.15               # [m] between these
