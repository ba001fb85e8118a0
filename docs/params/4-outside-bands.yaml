# 2 with the bands outside the edges (velopose's placement).
model: {band_placement: outside, hidden_edge_gap: 0}
search: {refine_evaluations: 0}
voxel_size: 0.1
voxel_weight_exponent: 0
