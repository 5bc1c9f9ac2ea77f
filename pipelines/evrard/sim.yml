# protogal-sim parameters for the Evrard collapse (paper Sect. 4.2). G = M = R = 1.
InitialConditions:
  file: ics.hdf5                # set by the Makefile
Units:
  GravityConstantInternal: 1
Gravity:
  theta: 0.5
  softening_type0: 0.04         # Plummer-equivalent, as GADGET-4's gassphere example (the paper's value is lost)
Hydro:
  neighbours: 64                # the paper's N_ngb
  alpha: 1.0                    # Monaghan-Gingold viscosity, standard values (the paper's are lost)
  beta: 2.0
  eta2: 0.01
  balsara: false
  courant: 0.3                  # = GADGET's CourantFac 0.15 (see docs/parameters.md)
TimeIntegration:
  time_end: 3.0
  max_step: 0.02
  eta: 0.2
Output:
  directory: out
  delta_time: 0.1               # snapshots every 0.1: t = 0.8 is snapshot 8
Restart:
  wall_interval_s: 0
