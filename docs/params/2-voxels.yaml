# 1 + the cluster merged on a 0.1 m grid, every cell weighing the same.
model: {band_placement: straddle, hidden_edge_gap: 0}
search: {refine_evaluations: 0}
voxel_size: 0.1
voxel_weight_exponent: 0
