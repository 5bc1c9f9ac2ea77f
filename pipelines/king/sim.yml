# protogal-sim parameters shared by the four King-model runs of the paper (Sect. 4.1).
# The Makefile sets the initial conditions, output folder, theta and the step scheme per run.
InitialConditions:
  file: ics.hdf5                # set per run by the Makefile
Units:
  GravityConstantInternal: 1    # N-body units: G = M = 1, <v^2> = 1 (E = -1/2)
Gravity:
  theta: 1.0                    # the paper's opening angle; run 3 uses 0.5
  opening: bh
  softening_type1: 0.02         # Plummer-equivalent softening (spline support 0.056), all runs
TimeIntegration:
  time_end: 7.5                 # about 20 half-mass dynamical times, t_dyn = sqrt(r_h^3 / (G M / 2)) = 0.367
  max_step: 0.05                # top of the step hierarchy (run 4: the constant step)
  eta: 0.2                      # dt_i = eta sqrt(eps / |a_i|)
  individual_steps: true
Output:
  directory: out
  delta_time: 0.25              # snapshots for the diffusion curve S(t)
Statistics:
  delta_time: 0                 # a row of energy.csv at every top step
Restart:
  wall_interval_s: 0            # short runs: no periodic checkpoints
