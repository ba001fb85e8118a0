# The paper read literally: bands straddling the edges (Fig. 2), R3 against every edge, every
# raw point scored, the best particle of the last sampling (Algorithm 1, line 12) as the answer.
model: {band_placement: straddle, hidden_edge_gap: 0}
search: {refine_evaluations: 0, particles_per_neighbourhood: 20, max_neighbourhoods: 30}
relaxed_field_lookup: bilinear  # the search as the paper runs it: 20 particles per neighbourhood
voxel_size: 0
flip_check: {enabled: false}  # beyond the paper: off
see_through: {enabled: false}  # beyond the paper: off
front_check: {enabled: false}  # beyond the paper: off
