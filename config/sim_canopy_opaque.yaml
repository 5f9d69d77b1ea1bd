# The grass canopy before issue 12: the built-in defaults of config/sim_canopy.yaml with the
# turbid medium off, so the canopy top is an opaque surface (the envelope) and a grass return
# lies on it. For comparisons (docs/simulator.md, "Grass canopy"); a gtest checks that it
# differs from the defaults in `volume` and `edge_mixing` only. The sweep assembler's normals/max_residual was 0.01 (max_residual_far 0) for it.
volume: false                           # true = turbid medium (the default)
edge_mixing: false                      # true = footprints mix at lawn edges (config/sim_canopy_edges.yaml)
grass_leaf_area_index: 4.5              # [m^2/m^2] dense mown turf
dry_grass_leaf_area_index: 2.5          # [m^2/m^2] dry, sparser patches
tile_joint_grass_leaf_area_index: 1.5   # [m^2/m^2] tufts in tile joints
leaf_projection: 0.5                    # G, spherical leaf angle distribution
profile_exponent: 1.0                   # p, densest near the crowns
unmown_share: 0                         # share of grass cells in unmown patches; 0 = mown heights only
unmown_height_min_m: 0.08               # [m] canopy of unmown patches: one height per patch,
unmown_height_max_m: 0.15               # [m] between these
