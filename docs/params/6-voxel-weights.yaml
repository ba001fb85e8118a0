# 5 + each grid cell weighing sqrt(points in it), normalised to mean 1.
model: {band_placement: outside, hidden_edge_gap: 0.25}
search: {refine_evaluations: 0}
voxel_size: 0.1
voxel_weight_exponent: 0.5
