# Grass canopy of the simulated world, a turbid medium (sim::CanopyConfig; sources in
# docs/simulator.md, "Grass canopy"). A beam's first return comes from a blade inside the
# canopy: gap probability exp(-G * L(depth) / cos(theta)), L the cumulative leaf area index
# from the top down, leaf area density growing as depth^p. Read by `simulate --canopy FILE`;
# these are the built-in defaults (a gtest keeps them equal): the turbid medium, with footprints
# that mix at lawn edges. config/sim_canopy_opaque.yaml is the canopy before issue 12,
# config/sim_canopy_turbid.yaml the default until 2026-12-24, before the lawn-edge footprints.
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
