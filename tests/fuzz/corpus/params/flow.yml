# a comment
CDM: {grid: 32, nu: 2.5, seed: 7}
