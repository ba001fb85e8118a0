# 4 + R3 kept 0.25 m off the hidden edges and the visible bands' outer corners.
model: {band_placement: outside, hidden_edge_gap: 0.25}
search: {refine_evaluations: 0, particles_per_neighbourhood: 20, max_neighbourhoods: 30}
relaxed_field_lookup: bilinear  # the search as the paper runs it: 20 particles per neighbourhood
voxel_size: 0.1
voxel_weight_exponent: 0
