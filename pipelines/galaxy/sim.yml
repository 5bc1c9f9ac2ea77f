# protogal-sim parameters for the CDM proto-galaxy (paper Sect. 4.4; docs/physics.md#cdm-proto-galaxy).
# The initial conditions are cosmological (GADGET units: comoving kpc/h, 1e10 Msun/h, km/s;
# h = 0.5), so the run is comoving, from their redshift (30) to a = 1.
InitialConditions:
  file: ics.hdf5                # set by the Makefile
Gravity:
  theta: 0.7
  # Physical softening at every redshift: 2 kpc gas, 5 kpc dark matter = 1 and 2.5 kpc/h
  # (h = 0.5); the comoving values equal them at z = 30 and the physical cap holds after.
  softening_type0: 31.0
  softening_type1: 77.5
  softening_max_physical_type0: 1.0
  softening_max_physical_type1: 2.5
Hydro:
  neighbours: 64
  # v_sig from each particle's own kernel: diffuse halo particles with large kernels no
  # longer force the disk onto tiny steps. Measured on run A of make small: 5.7x fewer
  # CPU seconds (12 838 steps instead of 91 647), the same object mass, hot fraction and
  # V_c to 1-2%; the Evrard collapse is unchanged (tests/test_evrard.cpp).
  signal_velocity: gather
Cooling:
  model: table                  # SD93 CIE, 0.1 solar (m-10.cie); the Makefile gives the path or
  T_floor: 100                  # falls back to the built-in primordial function
  compton: true
Merging:
  enabled: false                # runs B and C turn it on
  h_over_softening: 1.0         # merge once h < the gas softening (SPH below gravitational resolution)
  T_max: 3.0e4
  # Merged gas may grow to the dark-matter particle mass of runs A and B (9 gas masses;
  # a tenth of it in run C), so it adds no two-body heating beyond the dark matter's own.
  # With the default cap of 4, merging stops while h is still ~4x below the softening
  # (median 0.35 against 1.4 comoving kpc/h at z = 0.4). On run B
  # (4000 + 4000): 809 instead of 1269 gas particles at z = 0, 106 s instead of 142 s,
  # the same object (8.73 vs 8.78e10 Msun), hot fraction (1.3% vs 1.0%) and V_c (1.5%).
  max_mass_factor: 9
TimeIntegration:
  time_end: 1.0                 # scale factor: z = 0
  max_step: 0.02                # in ln a
Output:
  directory: out
  output_list: outputs.txt      # redshifts (the Makefile passes the path)
Restart:
  wall_interval_s: 0
