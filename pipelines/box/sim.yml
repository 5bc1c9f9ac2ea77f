# protogal-sim parameters for a periodic dark-matter box (issue 16; docs/physics.md#treepm).
# The initial conditions (protogal-ics cdm-box) are in GADGET units (comoving kpc/h,
# 1e10 Msun/h, km/s) at z = 49; the run is comoving to a = 1 with TreePM gravity.
InitialConditions:
  file: ics.hdf5                # set by the Makefile
Gravity:
  theta: 0.5
  softening_type1: 30.0         # comoving kpc/h; the Makefile sets 1/25 of the mean spacing
  pm_mesh: 64                   # the Makefile sets twice the particles per side
TimeIntegration:
  time_end: 1.0
  max_step: 0.05                # in ln a
Output:
  directory: out
  output_list: outputs.txt
Restart:
  wall_interval_s: 600
