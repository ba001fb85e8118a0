# The defaults (8) with 40 particles per neighbourhood instead of 32.
search: {particles_per_neighbourhood: 40}
