# The defaults (8) with sigma 0.07 m instead of 0.1 m: sharper on ideal boxes.
model: {sigma: 0.07}
