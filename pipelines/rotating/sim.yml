# protogal-sim parameters for the rotating collapse with cooling (paper Sect. 4.3; docs/physics.md#rotating-collapse).
# Units come from the initial conditions (kpc, 4.71 Myr, G = 1): no Units section here.
InitialConditions:
  file: ics.hdf5                # set by the Makefile
Gravity:
  theta: 0.7
  softening_type0: 2.0          # kpc, gas (the paper's value; Plummer-equivalent here)
  softening_type1: 5.0          # kpc, dark matter
Hydro:
  neighbours: 64                # the ngb32 run overrides this
Cooling:
  model: table                  # SD93 CIE, 0.1 solar (m-10.cie); the Makefile gives the path
  T_floor: 100
Merging:
  enabled: false                # the merge run turns it on
  h_over_softening: 1.0         # merge once h < the gas softening (SPH below gravitational resolution)
  T_max: 3.0e4
TimeIntegration:
  time_end: 170                 # ~1.5 collapse times; free fall of the outer shell: 111 units (523 Myr)
  max_step: 1.0
Output:
  directory: out
  delta_time: 10
Restart:
  wall_interval_s: 0
