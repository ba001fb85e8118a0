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
  raked_front: false
  band_placement: outside
  alpha: 0
search:
  particles_per_neighbourhood: 32
  iterations: 8
  initial_inflation: 1
  initial_yaw_radius: 1.5707963267948966
  zoom: 0.70710678118654757
  prune_ratio: 0.01
  max_neighbourhoods: 8
  max_draw_attempts: 50
  refine_evaluations: 120
  refine_step_xy: 0.040000000000000001
  refine_step_yaw: 0.02
voxel_size: 0.10000000000000001
voxel_weight_exponent: 0.5
use_precomputed_field: true
field_resolution: 0.01
relaxed_field_resolution: 0.02
relaxed_field_lookup: nearest
min_points: 3
max_abs_coordinate: 10000
max_points: 200000
petrovskaya:
  length: 4.7999999999999998
  width: 1.8
  particles_per_neighbourhood: 20
  max_neighbourhoods: 30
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
  edges: per_point
  closeness_d0: 0.01
  refine: true
  refine_tolerance_deg: 0.01
  outline_bin_deg: 0.10000000000000001
  outline_min_points: 40
size_prior:
  classes:
    - {name: car, min_length: 3, max_length: 5.7999999999999998, default_length: 4.4000000000000004, min_width: 1.2, max_width: 2.5, default_width: 1.8500000000000001}
    - {name: truck, min_length: 4, max_length: 7.9000000000000004, default_length: 5.9500000000000002, min_width: 1.5, max_width: 3.2000000000000002, default_width: 2.3500000000000001}
    - {name: bus, min_length: 5, max_length: 17, default_length: 7, min_width: 2, max_width: 3.2000000000000002, default_width: 2.6000000000000001}
face_fit:
  enabled: true
  yaw_span_deg: 15
  yaw_step_deg: 0.25
  face_band: 0.20000000000000001
  refine_tolerance_deg: 0.01
  face_iterations: 10
  min_points: 30
size_classes:
  classes:
    - {name: small_car, length: 4, width: 1.7, min_height: 1.2, max_height: 1.6499999999999999, needs_height: false, raked_front: false}
    - {name: car, length: 4.7999999999999998, width: 1.8, min_height: 1.2, max_height: 1.8, needs_height: false, raked_front: false}
    - {name: small_van, length: 4.4000000000000004, width: 1.8, min_height: 1.6000000000000001, max_height: 2, needs_height: true, raked_front: false}
    - {name: van, length: 5.5, width: 2, min_height: 1.8, max_height: 2.7999999999999998, needs_height: false, raked_front: true}
    - {name: truck, length: 10, width: 2.5, min_height: 2.5, max_height: 4, needs_height: false, raked_front: false}
    - {name: bus, length: 12, width: 2.5499999999999998, min_height: 2.7999999999999998, max_height: 3.5, needs_height: false, raked_front: false}
  margin: 0.029999999999999999
  shared_iterations: 6
  height_tolerance: 0.14999999999999999
  max_elevation_deg: 2
  elevation_margin_deg: 0.5
  range_tolerance: 0.29999999999999999
flip_check:
  enabled: true
  margin: 0.10000000000000001
  yaw_radius: 0.39269908169872414
see_through:
  enabled: true
  step: 0.10000000000000001
  margin: 0.02
  height_margin: 0.29999999999999999
  range_tolerance: 0.29999999999999999
  empty_rays: true
front_check:
  enabled: true
  depth: 0.40000000000000002
  inset: 0.20000000000000001
  top_margin: 0.20000000000000001
  range_tolerance: 0.29999999999999999
  min_rays: 3
  ratio: 2
  min_shift: 0.10000000000000001
  face_height: 0.40000000000000002
  bonnet_height: 0.44
  bonnet_from: 0.029999999999999999
  windscreen_height: 0.47999999999999998
  windscreen_from: 0.12
  roof_height: 0.94999999999999996
  roof_from: 0.26000000000000001
tracker:
  particles: 400
  accel_sigma: 3
  yaw_accel_sigma: 0.5
  position_jitter: 0.050000000000000003
  heading_jitter: 0.01
  max_speed: 25
  max_yaw_rate: 1
  effective_points: 20
  gate: 2
  confirm_hits: 3
  min_birth_points: 10
  max_coast: 1
  sign_share: 0.94999999999999996
  moving_speed: 1
  local_iterations: 4
  local_radius: 0.29999999999999999
  resize_every: 10
  max_length_growth: 0.5
  shift_speed_time: 1
  compensate_spin: true
  stop_speed: 1
  stop_rate: 0
  start_rate: 0.5
  birth_standing: 0
  reacquire_gate: 1.5
  reacquire_time: 0.5
  lost_time: 0
  lost_gate_growth: 2
  reseed_margin: 0.5
  lag_margin: 1
  velocity_window: 1
  max_accel: 3
  max_decel: 5
