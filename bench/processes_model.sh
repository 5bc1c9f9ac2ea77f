#!/usr/bin/env bash
# Issue 15, item 9: the measurements the scaling model of docs/scaling.md rests on, and the
# model's predictions for 64 and 512 processes (bench/processes_model.py).
#
# protogal-sim on King models of N1 and N2 particles (default 2.5e5 and 1e6; theta = 0.5,
# every particle active: a constant step, the first forces and two steps) on 1, 2, 4, ... 64
# processes (MAX_PROCESSES) of one thread each. On this 2-core machine the runs of more than
# 2 processes share the cores, so their times are not used; what is used of them are the
# counts, which do not depend on timing: the bytes each process sends per force computation,
# the other processes' particles its gravity imports, the interactions of all processes and
# the CPU seconds of the exchange's own work. The time per interaction comes from the
# one-process run. Prints the measured table, then the model.
# STEP (default 0.01) is the constant step: the particles drift across the domains' boundaries
# between cuts, which adds work (docs/scaling.md); STEP=1e-6 measures the split without it.
# The SPH halo's terms come from Evrard spheres of G1 and G2 gas particles (default 10^5 and
# 10^6; self-gravitating, a constant step, every particle active) on the same processes: the
# bytes the halo sends, the ghosts it copies and the CPU seconds of its exchange, and the SPH
# passes' time per particle on one process, on up to 16 processes.
# A third series of each keeps WEAK particles a process (default 25000; N = WEAK R, no
# one-process run): for gravity in a uniform cube (a King model's particles placed by
# bench/uniform_cube.py), whose domains have the same shape at any R, so that what grows
# with R there is what the other processes cost and, until the domains are surrounded, the
# surface they share (a King model's domains change shape as R grows: the halo's become
# shells); for SPH Evrard spheres.
# Usage: [STEP=...] [WEAK=...] [WEAK_MAX=...] bench/processes_model.sh [N1] [N2] [MAX_PROCESSES] [G1] [G2]
source "$(dirname "$0")/lib.sh"
n1=${1:-250000}
n2=${2:-1000000}
max_r=${3:-64}
g1=${4:-100000}
g2=${5:-1000000}
export OMPI_ALLOW_RUN_AS_ROOT=1 OMPI_ALLOW_RUN_AS_ROOT_CONFIRM=1 OMP_NUM_THREADS=1
computations=3  # the first forces and two steps
step=${STEP:-0.01}
# Two steps of STEP with every particle active on R processes: run_steps R PARAMS.yml ICS DIR [-P ...]
run_steps() {
  local r=$1 yml=$2 ics=$3 dir=$4
  shift 4
  mpirun --oversubscribe -np "$r" "$bin/protogal-sim" -q "$yml" -P InitialConditions:file="$ics" \
    -P TimeIntegration:individual_steps=false -P TimeIntegration:max_step="$step" \
    -P TimeIntegration:time_end="$(awk -v s="$step" 'BEGIN {print 2 * s}')" -P Output:delta_time=1 \
    -P Output:directory="$dir" "$@" > /dev/null < /dev/null  # not the series the loop reads
}
processes=$(for r in 1 2 4 8 16 32 64; do [ "$r" -gt "$max_r" ] || echo "$r"; done)
gas_processes=$(for r in $processes; do [ "$r" -gt 16 ] || echo "$r"; done)
weak=${WEAK:-25000}
# The uniform cube goes on to WEAK_MAX processes (default 64; 1.6e6 particles, 45 MB a
# process): the per-process terms are fitted where other domains surround a domain.
weak_processes=$(for r in 2 4 8 16 32 64; do [ "$r" -gt "${WEAK_MAX:-64}" ] || echo "$r"; done)
# Each series: "N R" pairs, the two sizes on every R, then WEAK particles a process (gravity:
# "N R cube").
series=$(for n in "$n1" "$n2"; do for r in $processes; do echo "$n $r king"; done; done
  for r in $weak_processes; do echo "$((weak * r)) $r cube"; done)
gas_series=$(for n in "$g1" "$g2"; do for r in $gas_processes; do echo "$n $r"; done; done
  for r in $gas_processes; do [ "$r" -eq 1 ] || echo "$((weak * r)) $r"; done)
echo "N,R,model,computations,gravity_walk_s,communication_s,bytes_sent,imported_particles,interactions,exchange_cpu_s" > measured.csv
while read -r n r model; do
  ics=${model}_$n.hdf5
  if [ ! -f "$ics" ]; then
    "$bin/protogal-ics" king -q -o "$ics" -P King:N="$n"
    [ "$model" = king ] || /usr/bin/python3 "$root/bench/uniform_cube.py" "$ics"
  fi
  {
    run_steps "$r" "$root/pipelines/king/sim.yml" "$ics" "run_${model}_${n}_$r" -P Gravity:theta=0.5
    t=run_${model}_${n}_$r/timing.csv
    interactions=$(sed -n 's/^# interactions[^:]*: //p' "$t")
    echo "$n,$r,$model,$computations,$(col "$t" gravity_walk_s),$(col "$t" communication_s),$(col "$t" bytes_sent),$(col "$t" imported_particles),$interactions,$(col "$t" gravity_exchange_cpu_s)" >> measured.csv
  }
done <<<"$series"
echo "N,R,computations,sph_s,communication_s,sph_bytes_sent,ghosts_received,sph_exchange_cpu_s" > measured_sph.csv
while read -r n r; do
  [ -f "evrard_$n.hdf5" ] || "$bin/protogal-ics" evrard -q -o "evrard_$n.hdf5" -P Evrard:N="$n"
  {
    run_steps "$r" "$root/pipelines/evrard/sim.yml" "evrard_$n.hdf5" "gas_${n}_$r"
    t=gas_${n}_$r/timing.csv
    sph=$(awk -v a="$(col "$t" sph_density_s)" -v b="$(col "$t" sph_force_s)" 'BEGIN {print a + b}')
    echo "$n,$r,$(( $(col "$t" steps) + 1 )),$sph,$(col "$t" communication_s),$(col "$t" sph_bytes_sent),$(col "$t" ghosts_received),$(col "$t" sph_exchange_cpu_s)" >> measured_sph.csv
  }
done <<<"$gas_series"
cat measured.csv measured_sph.csv
/usr/bin/python3 "$root/bench/processes_model.py" measured.csv --sph measured_sph.csv
