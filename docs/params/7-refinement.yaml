# 6 + a compass search of up to 120 evaluations from the best particle.
search: {particles_per_neighbourhood: 20, max_neighbourhoods: 30}
relaxed_field_lookup: bilinear
