# 4 + R3 kept 0.25 m off the hidden edges and the visible bands' outer corners.
model: {band_placement: outside, hidden_edge_gap: 0.25}
search: {refine_evaluations: 0}
voxel_size: 0.1
voxel_weight_exponent: 0
