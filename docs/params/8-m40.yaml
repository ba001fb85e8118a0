# 7 with 40 particles per neighbourhood instead of the paper's 20.
search: {particles_per_neighbourhood: 40}
