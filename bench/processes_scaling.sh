#!/usr/bin/env bash
# Issue 15, item 9: the cost of several processes, measured as 2 processes x 1 thread
# against 1 process x 2 threads on the same work (so the ratio is what communication and
# the split cost), for
#  - protogal-sim on a King model (default N = 1e5, theta = 0.5, individual steps, to
#    t = 0.1), with the bytes sent between the processes per step;
#  - protogal-sim on the Evrard collapse (default N = 1e5, to t = 0.1: gravity and SPH),
#    and through the collapse to t = 0.8 (EVRARD_COLLAPSE_T; 0 leaves it out), the run
#    the issue's goal names, whose steps shorten to a hundredth of the first;
#  - protogal-fof on a GADGET-style 4-piece set of 2.2e6 particles (clumps of dark matter,
#    gas attached), with its peak memory per particle on 1, 2 and 4 processes;
#  - protogal-sim on the CDM sphere of the galaxy run (CDM_N particles, default 1e6, half gas
#    and half dark matter, z = 30 with cooling, 5 top steps to a = 0.035), with the peak
#    memory of each process in bytes per particle of the run (on two, to a checkpoint and
#    resumed from it).
# Prints wall times and ratios (medians of REPS runs, default 3), for protogal-sim also those
# of the runs' own wall_s (without the processes' start), and for the Evrard run the 2 x 1
# wall time again with `--mca pml ob1 --mca btl self,vader` (the shared memory that a plain
# mpirun also ends up with on a machine without network fabrics, whose probing protogal
# leaves out on one node: docs/scaling.md); never asserts.
# Usage: [CDM_N=...] [EVRARD_COLLAPSE_T=...] bench/processes_scaling.sh [N] [REPS]
source "$(dirname "$0")/lib.sh"
n=${1:-100000}
reps=${2:-3}
export OMPI_ALLOW_RUN_AS_ROOT=1 OMPI_ALLOW_RUN_AS_ROOT_CONFIRM=1
median() { sort -g | awk '{v[NR] = $1} END {print v[int((NR + 1) / 2)]}'; }
timed() {  # prints the wall seconds of "$@"
  /usr/bin/time -f "%e" -o t.txt "$@" > /dev/null 2>&1
  tail -1 t.txt
}
# compare LABEL OUTPUT PROGRAM ARGS...: the program as 1 x 2 and 2 x 1, OUTPUT (the option
# naming its output folder, with %s for the name) giving folders t2 and p2.
compare() {
  local label=$1 out=$2 program=$3 threads=() procs=() threads_in=() procs_in=()
  shift 3
  rm -rf t2 p2  # another program's folders
  for r in $(seq "$reps"); do
    # shellcheck disable=SC2046  # OUTPUT is an option and its value
    threads+=("$(OMP_NUM_THREADS=2 timed "$bin/$program" "$@" $(printf -- "$out" t2))")
    # shellcheck disable=SC2046
    procs+=("$(timed mpirun --oversubscribe -np 2 -x OMP_NUM_THREADS=1 "$bin/$program" "$@" $(printf -- "$out" p2))")
    if [ -f t2/timing.csv ]; then threads_in+=("$(col t2/timing.csv wall_s)"); procs_in+=("$(col p2/timing.csv wall_s)"); fi
  done
  local a b
  a=$(printf "%s\n" "${threads[@]}" | median); b=$(printf "%s\n" "${procs[@]}" | median)
  threads_median=$a  # for a further 2 x 1 variant against the same 1 x 2 runs
  printf "%s: 1 process x 2 threads %.2f s, 2 processes x 1 thread %.2f s, ratio %.2f\n" \
    "$label" "$a" "$b" "$(awk -v a="$a" -v b="$b" 'BEGIN {print b / a}')"
  if [ "${#threads_in[@]}" -gt 0 ]; then
    # The run's own wall_s leaves out the start of the processes (MPI_Init: 0.25 s with
    # OpenMPI 4.1's defaults here) and the exit.
    a=$(printf "%s\n" "${threads_in[@]}" | median); b=$(printf "%s\n" "${procs_in[@]}" | median)
    printf "  inside the run (timing.csv wall_s): %.2f s and %.2f s, ratio %.2f\n" \
      "$a" "$b" "$(awk -v a="$a" -v b="$b" 'BEGIN {print b / a}')"
  fi
}
sent() {  # what the last 2-process run of protogal-sim sent per process and step
  local steps bytes
  steps=$(col p2/timing.csv steps); bytes=$(col p2/timing.csv bytes_sent)
  printf "  %d steps; sent %.3g bytes per process per step (%.1f per particle)\n" "$steps" \
    "$(awk -v x="$bytes" -v s="$steps" 'BEGIN {print x / 2 / s}')" "$(awk -v x="$bytes" -v s="$steps" -v n="$n" 'BEGIN {print x / s / n}')"
}
"$bin/protogal-ics" king -q -o king.hdf5 -P King:N="$n"
compare "protogal-sim King N = $n to t = 0.1" "-P Output:directory=%s" protogal-sim -q "$root/pipelines/king/sim.yml" \
  -P InitialConditions:file=king.hdf5 -P TimeIntegration:time_end=0.1 -P Gravity:theta=0.5 -P Output:delta_time=0.1
sent
"$bin/protogal-ics" evrard -q -o evrard.hdf5 -P Evrard:N="$n"
evrard_sim=(protogal-sim -q "$root/pipelines/evrard/sim.yml" -P InitialConditions:file=evrard.hdf5)
evrard_run=("${evrard_sim[@]}" -P TimeIntegration:time_end=0.1 -P Output:delta_time=0.1)
compare "protogal-sim Evrard N = $n to t = 0.1" "-P Output:directory=%s" "${evrard_run[@]}"
sent
shared_memory=()
for r in $(seq "$reps"); do
  shared_memory+=("$(timed mpirun --oversubscribe -np 2 --mca pml ob1 --mca btl self,vader -x OMP_NUM_THREADS=1 \
    "$bin/${evrard_run[0]}" "${evrard_run[@]:1}" -P Output:directory=p2)")
done
b=$(printf "%s\n" "${shared_memory[@]}" | median)
printf "  2 x 1 with --mca pml ob1 --mca btl self,vader: %.2f s, ratio %.2f\n" \
  "$b" "$(awk -v a="$threads_median" -v b="$b" 'BEGIN {print b / a}')"
collapse_t=${EVRARD_COLLAPSE_T:-0.8}
if [ "$collapse_t" != 0 ]; then
  compare "protogal-sim Evrard N = $n to t = $collapse_t (through the collapse)" "-P Output:directory=%s" \
    "${evrard_sim[@]}" -P TimeIntegration:time_end="$collapse_t" -P Output:delta_time="$collapse_t"
  sent
fi
/usr/bin/python3 "$root/tests/make_gadget_fixture.py" big --pieces 4 --gas --scale 80
fof_n=$(/usr/bin/python3 -c "import h5py; print(sum(int(n) for n in h5py.File('big.0.hdf5')['Header'].attrs['NumPart_Total']))")
fof_run=(protogal-fof -q big.0.hdf5 -P FoF:secondary_types=0)
compare "protogal-fof $fof_n particles" "-o %s" "${fof_run[@]}"
fof_memory() {  # PROCESSES: prints the peaks in bytes per particle of the snapshot, rank by rank
  rm -f memf.txt
  mpirun --oversubscribe -np "$1" -x OMP_NUM_THREADS=1 /usr/bin/time -a -f "%M" -o memf.txt "$bin/${fof_run[0]}" \
    "${fof_run[@]:1}" -o f_mem >/dev/null 2>&1
  grep -E '^[0-9]+$' memf.txt | sort -g | awk -v n="$fof_n" '{printf "%s%.0f", (NR > 1 ? " + " : ""), $1 * 1024 / n}'
}
OMP_NUM_THREADS=2 /usr/bin/time -f "%M" -o memf1.txt "$bin/${fof_run[0]}" "${fof_run[@]:1}" -o f_mem >/dev/null 2>&1
printf "  peak memory per particle of the snapshot: 1 process %.0f bytes; 2 processes %s; 4 processes %s\n" \
  "$(awk -v n="$fof_n" '{print $1 * 1024 / n}' memf1.txt)" "$(fof_memory 2)" "$(fof_memory 4)"
cdm_n=${CDM_N:-1000000}
"$bin/protogal-ics" cdm-sphere -q -o cdm.hdf5 -P CDM:N_gas=$((cdm_n / 2)) -P CDM:N_dm=$((cdm_n / 2))
cdm_run=(protogal-sim -q "$root/pipelines/galaxy/sim.yml" -P InitialConditions:file=cdm.hdf5 -P Cooling:model=primordial
  -P Output:output_list="$root/pipelines/galaxy/outputs.txt" -P TimeIntegration:time_end=0.035)
compare "protogal-sim CDM sphere N = $cdm_n, z = 30 to 27.6" "-P Output:directory=%s" "${cdm_run[@]}"
n=$cdm_n sent
# Peak resident memory of each process over the particles of the run: one process, and two
# stopped with a checkpoint after 4 of the 5 steps, then resumed from it (each process reads
# its rows of the checkpoint).
per_particle() { grep -E '^[0-9]+$' "$1" | sort -g | awk -v n="$cdm_n" '{printf "%s%.0f", (NR > 1 ? " + " : ""), $1 * 1024 / n}'; }
OMP_NUM_THREADS=2 /usr/bin/time -f "%M" -o mem1.txt "$bin/${cdm_run[0]}" "${cdm_run[@]:1}" -P Output:directory=m1 >/dev/null 2>&1
mpirun --oversubscribe -np 2 -x OMP_NUM_THREADS=1 /usr/bin/time -a -f "%M" -o mem2.txt "$bin/${cdm_run[0]}" \
  "${cdm_run[@]:1}" -P Output:directory=m2 -P Restart:stop_after_steps=4 >/dev/null 2>&1 || true
mpirun --oversubscribe -np 2 -x OMP_NUM_THREADS=1 /usr/bin/time -a -f "%M" -o mem2r.txt "$bin/${cdm_run[0]}" \
  "${cdm_run[@]:1}" -P Output:directory=m2 --restart >/dev/null 2>&1
printf "  peak memory per particle: 1 process %.0f bytes; 2 processes %s bytes to the checkpoint, %s resumed (rank by rank, sorted)\n" \
  "$(awk -v n="$cdm_n" '{print $1 * 1024 / n}' mem1.txt)" "$(per_particle mem2.txt)" "$(per_particle mem2r.txt)"
