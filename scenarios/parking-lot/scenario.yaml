# Rows of parked cars either side of an aisle, the ego driving down it (SUMO).
sumo: {config: parking-lot.sumocfg, nodes: parking-lot.nod.xml, edges: parking-lot.edg.xml}
sensor: {calibration: 64e_s2-nominal, height: 1.73, rate_hz: 10}
ego: {vehicle: ego}
static_vehicles:
  - {id: parked_0, type: car_small, pose: [-47.51, -5.35, -1.549], length: 3.70, width: 1.65, height: 1.45}
  - {id: parked_1, type: car_large, pose: [-39.32, -5.97, -1.541], length: 4.95, width: 1.90, height: 1.60}
  - {id: parked_2, type: car_large, pose: [-36.80, -5.97, -1.593], length: 4.95, width: 1.90, height: 1.60}
  - {id: parked_3, type: car_small, pose: [-31.21, -5.35, -1.538], length: 3.70, width: 1.65, height: 1.45}
  - {id: parked_4, type: car, pose: [-28.66, -5.75, -1.604], length: 4.50, width: 1.80, height: 1.48}
  - {id: parked_5, type: car_large, pose: [-25.87, -5.97, -1.612], length: 4.95, width: 1.90, height: 1.60}
  - {id: parked_6, type: car, pose: [-23.21, -5.75, -1.603], length: 4.50, width: 1.80, height: 1.48}
  - {id: parked_7, type: car_large, pose: [-17.86, -5.97, -1.620], length: 4.95, width: 1.90, height: 1.60}
  - {id: parked_8, type: car_large, pose: [-15.10, -5.97, -1.536], length: 4.95, width: 1.90, height: 1.60}
  - {id: parked_9, type: car_large, pose: [-12.50, -5.97, -1.578], length: 4.95, width: 1.90, height: 1.60}
  - {id: parked_10, type: car_small, pose: [-9.71, -5.35, -1.613], length: 3.70, width: 1.65, height: 1.45}
  - {id: parked_11, type: van, pose: [-7.11, -6.20, -1.551], length: 5.40, width: 2.00, height: 2.30}
  - {id: parked_12, type: car_small, pose: [-4.39, -5.35, -1.580], length: 3.70, width: 1.65, height: 1.45}
  - {id: parked_13, type: car_large, pose: [-1.62, -5.97, -1.602], length: 4.95, width: 1.90, height: 1.60}
  - {id: parked_14, type: car, pose: [0.98, -5.75, -1.530], length: 4.50, width: 1.80, height: 1.48}
  - {id: parked_15, type: car, pose: [-47.37, 5.75, 1.533], length: 4.50, width: 1.80, height: 1.48}
  - {id: parked_16, type: car_small, pose: [-44.74, 5.35, 1.525], length: 3.70, width: 1.65, height: 1.45}
  - {id: parked_17, type: car_large, pose: [-41.96, 5.97, 1.594], length: 4.95, width: 1.90, height: 1.60}
  - {id: parked_18, type: car, pose: [-36.73, 5.75, 1.598], length: 4.50, width: 1.80, height: 1.48}
  - {id: parked_19, type: car_small, pose: [-34.09, 5.35, 1.550], length: 3.70, width: 1.65, height: 1.45}
  - {id: parked_20, type: car, pose: [-31.27, 5.75, 1.546], length: 4.50, width: 1.80, height: 1.48}
  - {id: parked_21, type: car_small, pose: [-28.61, 5.35, 1.557], length: 3.70, width: 1.65, height: 1.45}
  - {id: parked_22, type: car_large, pose: [-25.88, 5.97, 1.621], length: 4.95, width: 1.90, height: 1.60}
  - {id: parked_23, type: car, pose: [-23.29, 5.75, 1.563], length: 4.50, width: 1.80, height: 1.48}
  - {id: parked_24, type: car, pose: [-15.09, 5.75, 1.581], length: 4.50, width: 1.80, height: 1.48}
  - {id: parked_25, type: car_large, pose: [-12.51, 5.97, 1.621], length: 4.95, width: 1.90, height: 1.60}
  - {id: parked_26, type: van, pose: [-9.79, 6.20, 1.586], length: 5.40, width: 2.00, height: 2.30}
  - {id: parked_27, type: van, pose: [-7.14, 6.20, 1.562], length: 5.40, width: 2.00, height: 2.30}
  - {id: parked_28, type: car, pose: [-4.32, 5.75, 1.586], length: 4.50, width: 1.80, height: 1.48}
  - {id: parked_29, type: car, pose: [-1.67, 5.75, 1.524], length: 4.50, width: 1.80, height: 1.48}
  - {id: parked_30, type: car, pose: [1.08, 5.75, 1.598], length: 4.50, width: 1.80, height: 1.48}
  - {id: parked_31, type: car_large, pose: [3.93, 5.97, 1.526], length: 4.95, width: 1.90, height: 1.60}
frames: 250
seed: 1
