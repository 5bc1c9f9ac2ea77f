# Sourced by the whole-run benchmarks: `root`, `bin`, the SD93 0.1-solar cooling options
# (`cooling`: the table data/sd93/m-10.cie by name), a scratch folder (the current
# directory, removed on exit) and col FILE NAME, the values of a named CSV column.
set -euo pipefail
root=$(cd "$(dirname "${BASH_SOURCE[1]}")/.." && pwd)
bin=$root/build/bin
cooling=(-P Cooling:model=table -P Cooling:table=m-10)
work=$(mktemp -d)
trap 'rm -rf "$work"' EXIT
cd "$work"
col() {
  awk -F, -v name="$2" '/^#/ {next} !c {for (i = 1; i <= NF; i++) if ($i == name) c = i; next} {print $c}' "$1"
}
