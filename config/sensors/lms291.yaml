# SICK LMS291-S05 (Wurm et al. 2009): flat `key: value` sensor model for `simulate --sensor`.
# Every constant of the laser model lives here; another scanner is another file (utm30lx.yaml).
# Model and sources: docs/simulator.md. Unknown keys are errors.
#
# Geometry / timing (LMS291 datasheet: 180 deg, 1 deg or 0.5 deg, 75 Hz mirror, 80 m max range,
# +-35 mm systematic / 10 mm statistical error). time_increment = 1/rate * inc / mirror_fov.
# Returns: detected if P/P_ref >= min_power: ~37 m at 10 % reflectance with this response (the
# datasheet: 30 m); no lower, so that dark asphalt at grazing incidence ~1 m away still returns.
# Remission: P = rho_eff * N(R) / R^2 (normalised to a white target at normal incidence at
# near_range); N(R) = n0 min(1, (R/Rn)^2) + (1 - n0) q / (1 + q), q = (R/Rn)^k, is the
# near-range receiver response (n0 = near_floor: below 1 m the received power is nearly flat,
# 0.8 of its 1 m value at 0.5 m; it rises ~40-fold from 1 m to its peak at ~3 m, so vegetation
# 1-2 m away reads as dark as street 3-5 m away: the paper's Fig. 2; docs/simulator.md);
# remission = remission_max * (1 - exp(-remission_gain * P)) plus relative and floor noise.
# Per material (905 nm): reflectance (diffuse), variation (+- relative, per patch),
# incidence_exponent n in cos(alpha)^n (1 = Lambertian, < 1 = volume scattering of a canopy),
# retro (glass-bead road paint), specular + specular_width (wet lobe), wet_darkening.
# footprint_max_step [m]: with the canopy's edge_mixing on, a footprint across a lawn edge mixes
# the parts within this height of its centre into one echo (core/sim/footprint.hpp); 0 = never.
name: sick_lms291_s05
beams: 181
wavelength_nm: 905
fov_deg: 180
scan_rate_hz: 75
mirror_fov_deg: 360
range_min: 0.1
range_max: 80
range_noise_sigma: 0.01
range_bias_sigma: 0.005
range_resolution: 0.001
dropout_probability: 0.002
min_power: 0.001
beam_divergence_deg: 0.25
mixed_pixel_min_jump: 0.15
footprint_max_step: 0.1
near_range: 2.6
near_exponent: 8
near_floor: 0.012
remission_max: 8000
remission_gain: 3
remission_noise: 0.04
remission_floor: 20

# asphalt
asphalt.reflectance: 0.12
asphalt.variation: 0.35
asphalt.incidence_exponent: 0.8
asphalt.retro: 0
asphalt.specular: 0.8
asphalt.specular_width: 0.15
asphalt.wet_darkening: 0.45

# concrete_tile
concrete_tile.reflectance: 0.24
concrete_tile.variation: 0.12
concrete_tile.incidence_exponent: 1
concrete_tile.retro: 0
concrete_tile.specular: 0.4
concrete_tile.specular_width: 0.15
concrete_tile.wet_darkening: 0.35

# tile_joint_grass
tile_joint_grass.reflectance: 0.42
tile_joint_grass.variation: 0.12
tile_joint_grass.incidence_exponent: 0.35
tile_joint_grass.retro: 0
tile_joint_grass.specular: 0
tile_joint_grass.specular_width: 0.15
tile_joint_grass.wet_darkening: 0

# paint
paint.reflectance: 0.6
paint.variation: 0.15
paint.incidence_exponent: 1
paint.retro: 1.2
paint.specular: 0.3
paint.specular_width: 0.15
paint.wet_darkening: 0.2

# grass
grass.reflectance: 0.5
grass.variation: 0.16
grass.incidence_exponent: 0.3
grass.retro: 0
grass.specular: 0
grass.specular_width: 0.15
grass.wet_darkening: 0

# dry_grass
dry_grass.reflectance: 0.38
dry_grass.variation: 0.12
dry_grass.incidence_exponent: 0.4
dry_grass.retro: 0
dry_grass.specular: 0
dry_grass.specular_width: 0.15
dry_grass.wet_darkening: 0

# curb
curb.reflectance: 0.3
curb.variation: 0.15
curb.incidence_exponent: 1
curb.retro: 0
curb.specular: 0.3
curb.specular_width: 0.15
curb.wet_darkening: 0.35

# wall
wall.reflectance: 0.35
wall.variation: 0.3
wall.incidence_exponent: 1
wall.retro: 0
wall.specular: 0
wall.specular_width: 0.15
wall.wet_darkening: 0

# tree_trunk
tree_trunk.reflectance: 0.3
tree_trunk.variation: 0.2
tree_trunk.incidence_exponent: 0.8
tree_trunk.retro: 0
tree_trunk.specular: 0
tree_trunk.specular_width: 0.15
tree_trunk.wet_darkening: 0

# bush
bush.reflectance: 0.45
bush.variation: 0.15
bush.incidence_exponent: 0.3
bush.retro: 0
bush.specular: 0
bush.specular_width: 0.15
bush.wet_darkening: 0

# box
box.reflectance: 0.35
box.variation: 0.2
box.incidence_exponent: 1
box.retro: 0
box.specular: 0
box.specular_width: 0.15
box.wet_darkening: 0

# column
column.reflectance: 0.4
column.variation: 0.15
column.incidence_exponent: 1
column.retro: 0
column.specular: 0
column.specular_width: 0.15
column.wet_darkening: 0

# soil
soil.reflectance: 0.2
soil.variation: 0.2
soil.incidence_exponent: 0.8
soil.retro: 0
soil.specular: 0.2
soil.specular_width: 0.15
soil.wet_darkening: 0.4
