# 1 + the cluster merged on a 0.1 m grid, every cell weighing the same.
model: {band_placement: straddle, hidden_edge_gap: 0}
search: {refine_evaluations: 0, particles_per_neighbourhood: 20, max_neighbourhoods: 30}
relaxed_field_lookup: bilinear  # the search as the paper runs it: 20 particles per neighbourhood
voxel_size: 0.1
voxel_weight_exponent: 0
