# A signalized four-way crossing, two lanes each way, mixed traffic with buses and trucks,
# buildings on the corners (crossroads.poly.xml); the ego comes from the west and turns left,
# as in the paper's Fig. 7 (bottom right).
sumo: {config: crossroads.sumocfg, nodes: crossroads.nod.xml, edges: crossroads.edg.xml}
sensor: {calibration: 64e_s2-nominal, height: 1.73, rate_hz: 10}
ego: {vehicle: ego}
frames: 200
seed: 1
