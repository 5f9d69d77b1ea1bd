# The built-in (turbid) grass canopy of config/sim_canopy.yaml with footprint mixing at lawn
# edges (sim::CanopyConfig::edge_mixing; docs/simulator.md, "Footprint at lawn edges"): a beam
# footprint across grass and pavement returns one echo, the parts' powers added, the range their
# power centroid. The default since 2026-12-24 (a gtest keeps this file equal to the defaults);
# it stays for the measurements and commands that name it.
volume: true                            # false = opaque canopy top (config/sim_canopy_opaque.yaml)
edge_mixing: true                       # a beam footprint across a lawn edge returns both sides (core/sim/footprint.hpp)
grass_leaf_area_index: 4.5              # [m^2/m^2] dense mown turf
dry_grass_leaf_area_index: 2.5          # [m^2/m^2] dry, sparser patches
tile_joint_grass_leaf_area_index: 1.5   # [m^2/m^2] tufts in tile joints
leaf_projection: 0.5                    # G, spherical leaf angle distribution
profile_exponent: 1.0                   # p, densest near the crowns
unmown_share: 0                         # share of grass cells in unmown patches; 0 = mown heights only
unmown_height_min_m: 0.08               # [m] canopy of unmown patches: one height per patch,
unmown_height_max_m: 0.15               # [m] between these
