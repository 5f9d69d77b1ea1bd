# Hokuyo UTM-30LX (the paper's future work): same physics, other constants. Datasheet: 270 deg,
# 0.25 deg steps (1081 beams), 25 ms/scan (40 Hz), 0.1-30 m, +-30 mm (0.1-10 m), 905 nm class 1.
# Its intensity scale and near-range response differ from the SICK's (smaller optics: the
# near-range effect ends earlier); reflectances are properties of the materials, kept equal.
name: hokuyo_utm30lx
beams: 1081
wavelength_nm: 905
fov_deg: 270
scan_rate_hz: 40
mirror_fov_deg: 360
range_min: 0.1
range_max: 30
range_noise_sigma: 0.01
range_bias_sigma: 0.01
range_resolution: 0.001
dropout_probability: 0.002
min_power: 0.004
beam_divergence_deg: 0.1
mixed_pixel_min_jump: 0.15
footprint_max_step: 0.1
near_range: 1.5
near_exponent: 3.5
near_floor: 0
remission_max: 12000
remission_gain: 2.5
remission_noise: 0.05
remission_floor: 40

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
