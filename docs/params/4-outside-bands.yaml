# 2 with the bands outside the edges (velopose's placement).
model: {band_placement: outside, hidden_edge_gap: 0}
search: {refine_evaluations: 0, particles_per_neighbourhood: 20, max_neighbourhoods: 30}
relaxed_field_lookup: bilinear  # the search as the paper runs it: 20 particles per neighbourhood
voxel_size: 0.1
voxel_weight_exponent: 0
