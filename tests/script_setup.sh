# Sourced by the shell tests: `bin` (the binaries, from $1), `here` (tests/), `py` (Debian's
# python3, which has h5py, yt and astropy), and a scratch folder `work`, removed on exit.
set -eu
bin=$(cd "$1" && pwd)
here=$(cd "$(dirname "${BASH_SOURCE[1]}")" && pwd)
py=/usr/bin/python3
[ -x "$py" ] || py=python3
work=$(mktemp -d)
trap 'rm -rf "$work"' EXIT

# stop_and_resume PARAMS DIR STEPS: the simulator on PARAMS into DIR, stopped with its
# checkpoint after STEPS steps (status 3 expected), then resumed to the end.
stop_and_resume() {
  local rc=0
  "$bin/protogal-sim" -q "$1" -P Output:directory="$2" -P Restart:stop_after_steps="$3" || rc=$?
  [ "$rc" -eq 3 ] || { echo "FAIL the stopped run ended with status $rc, not 3"; exit 1; }
  "$bin/protogal-sim" -q "$1" -P Output:directory="$2" --restart
}

# mpi_stopped NP STEPS DIR ARGS...: protogal-sim ARGS on NP processes into DIR, stopped with
# its checkpoint after STEPS steps (status 3 expected).
mpi_stopped() {
  local np=$1 steps=$2 dir=$3 rc=0
  shift 3
  mpirun --oversubscribe -np "$np" "$bin/protogal-sim" "$@" -P Output:directory="$dir" \
    -P Restart:stop_after_steps="$steps" 2> /dev/null || rc=$?
  [ "$rc" -eq 3 ] || { echo "FAIL the run stopped on $np processes ended with status $rc, not 3"; exit 1; }
}
