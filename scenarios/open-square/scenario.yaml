# The protocol of the paper's Table I: one static car in an empty square, the ego driving round
# it clockwise and counter-clockwise at radii 5, 10, 15, 20 and 25 m: ten circuits of 200 scans
# (20 s at 10 Hz) each, 2000 scans in all. No traffic.
ego:
  trajectory: {type: circle, center: [0, 0], radii: [5, 10, 15, 20, 25], directions: [cw, ccw],
               speed: 4, segment_seconds: 20, start_angle: -1.5707963267948966}
static_vehicles:
  - {id: target, type: car, pose: [0, 0, 0.3], length: 4.8, width: 1.8, height: 1.5}
frames: 2000
seed: 1
