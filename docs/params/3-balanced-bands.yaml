# 2 with the bands split across the edge so that the optimum sits on it (estimator-notes.md).
model: {band_placement: balanced, hidden_edge_gap: 0}
search: {refine_evaluations: 0, particles_per_neighbourhood: 20, max_neighbourhoods: 30}
relaxed_field_lookup: bilinear  # the search as the paper runs it: 20 particles per neighbourhood
voxel_size: 0.1
voxel_weight_exponent: 0
