#!/usr/bin/env bash
# Issue 15, item 9: the measurements the scaling model of docs/scaling.md rests on, and the
# model's predictions for 64 and 512 processes (bench/processes_model.py).
#
# protogal-sim on King models of N1 and N2 particles (default 2.5e5 and 1e6; theta = 0.5,
# every particle active: a constant step, the first forces and two steps) on 1, 2, 4, 8 and
# 16 processes of one thread each. On this 2-core machine the runs of more than 2 processes
# share the cores, so their times are not used; what is used of them are the counts, which
# do not depend on timing: the bytes each process sends per force computation, the other
# processes' particles its gravity imports, the interactions of all processes and the CPU
# seconds of the exchange's own work. The time per interaction comes from the one-process run. Prints the measured table, then the model.
# STEP (default 0.01) is the constant step: the particles drift across the domains' boundaries
# between cuts, which adds work (docs/scaling.md); STEP=1e-6 measures the split without it.
# Usage: [STEP=...] bench/processes_model.sh [N1] [N2] [MAX_PROCESSES]
source "$(dirname "$0")/lib.sh"
n1=${1:-250000}
n2=${2:-1000000}
max_r=${3:-16}
export OMPI_ALLOW_RUN_AS_ROOT=1 OMPI_ALLOW_RUN_AS_ROOT_CONFIRM=1 OMP_NUM_THREADS=1
computations=3  # the first forces and two steps
step=${STEP:-0.01}
echo "N,R,computations,gravity_walk_s,communication_s,bytes_sent,imported_particles,interactions,exchange_cpu_s" > measured.csv
for n in "$n1" "$n2"; do
  "$bin/protogal-ics" king -q -o "king_$n.hdf5" -P King:N="$n"
  for r in 1 2 4 8 16; do
    [ "$r" -le "$max_r" ] || continue
    mpirun --oversubscribe -np "$r" "$bin/protogal-sim" -q "$root/pipelines/king/sim.yml" \
      -P InitialConditions:file="king_$n.hdf5" -P Gravity:theta=0.5 -P TimeIntegration:individual_steps=false \
      -P TimeIntegration:max_step="$step" -P TimeIntegration:time_end="$(awk -v s="$step" 'BEGIN {print 2 * s}')" \
      -P Output:delta_time=1 \
      -P Output:directory="run_${n}_$r" > /dev/null
    t=run_${n}_$r/timing.csv
    interactions=$(sed -n 's/^# interactions[^:]*: //p' "$t")
    echo "$n,$r,$computations,$(col "$t" gravity_walk_s),$(col "$t" communication_s),$(col "$t" bytes_sent),$(col "$t" imported_particles),$interactions,$(col "$t" gravity_exchange_cpu_s)" >> measured.csv
  done
done
cat measured.csv
/usr/bin/python3 "$root/bench/processes_model.py" measured.csv
