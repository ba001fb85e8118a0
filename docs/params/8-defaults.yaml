# 7 with the cheaper search: 32 particles per neighbourhood in at most 8 neighbourhoods, the
# relaxed levels' fields read at the nearest node: velopose's defaults.
