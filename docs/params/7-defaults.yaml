# 6 + a compass search of up to 120 evaluations from the best particle: velopose's defaults.
