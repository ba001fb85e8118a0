model:
  length: 4.7999999999999998
  width: 1.8
  visible_band: 0.40000000000000002
  outside_band: 1
  sigma: 0.10000000000000001
  c_length_side: 1
  c_width_side: 1
  c_inside: 0.29999999999999999
  c_outside: -2
  hidden_edge_gap: 0.25
  band_placement: outside
  alpha: 0
search:
  particles_per_neighbourhood: 20
  iterations: 8
  initial_inflation: 1
  initial_yaw_radius: 1.5707963267948966
  zoom: 0.70710678118654757
  prune_ratio: 0.01
  max_neighbourhoods: 30
  max_draw_attempts: 50
  refine_evaluations: 120
  refine_step_xy: 0.040000000000000001
  refine_step_yaw: 0.02
voxel_size: 0.10000000000000001
voxel_weight_exponent: 0.5
use_precomputed_field: true
field_resolution: 0.01
min_points: 3
max_abs_coordinate: 10000
petrovskaya:
  length: 4.7999999999999998
  width: 1.8
  surface_band: 0.10000000000000001
  free_band: 1
  cost_surface: 0
  cost_occluded: 1
  cost_free: 2
  cost_through: 1.6000000000000001
  ray_match_tolerance: 0.050000000000000003
  min_rays: 1
lshape:
  criterion: variance
  angle_step_deg: 1
  closeness_d0: 0.01
size_classes:
  classes:
    - {name: small_car, length: 4, width: 1.7, min_height: 1.2, max_height: 1.6499999999999999}
    - {name: car, length: 4.7999999999999998, width: 1.8, min_height: 1.2, max_height: 1.8}
    - {name: van, length: 5.5, width: 2, min_height: 1.8, max_height: 2.7999999999999998}
    - {name: truck, length: 10, width: 2.5, min_height: 2.5, max_height: 4}
    - {name: bus, length: 12, width: 2.5499999999999998, min_height: 2.5, max_height: 4}
  margin: 0.029999999999999999
  height_tolerance: 0.14999999999999999
  max_elevation_deg: 2
  elevation_margin_deg: 0.5
  range_tolerance: 0.3
flip_check:
  enabled: true
  margin: 0.10000000000000001
  yaw_radius: 0.39269908169872414
