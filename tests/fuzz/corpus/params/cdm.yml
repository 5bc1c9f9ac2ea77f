CDM:
  N_gas: 100
  N_dm: 100
  sigma8: 0.7
  transfer: bbks
  constrain: true
