# Queues at a red light, the ego waiting at the western stop line with traffic all round: many
# vehicles hidden behind others in the top view yet seen over them (the paper's Fig. 8).
sumo: {config: crowded-crossroads.sumocfg, nodes: ../crossroads/crossroads.nod.xml, edges: ../crossroads/crossroads.edg.xml}
sensor: {calibration: 64e_s2-nominal, height: 1.73, rate_hz: 10}
ego: {vehicle: ego}
start_time: 85   # [s]: scans begin once queues have built on every arm round the waiting ego
frames: 200
seed: 1
