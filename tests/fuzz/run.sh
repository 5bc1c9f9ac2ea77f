#!/usr/bin/env bash
# Builds the fuzz targets with clang (ASan + UBSan, libFuzzer) into BUILD_DIR and runs
# each for SECONDS on a copy of its seed corpus (tests/fuzz/corpus/TARGET); any crash,
# hang (-timeout), leak or sanitizer report fails it, and the input that did it is kept in
# BUILD_DIR/crashes/TARGET. Prints the executions per target.
# Usage: tests/fuzz/run.sh [SECONDS] [BUILD_DIR]   (default 60 s, build-fuzz); FUZZ_TARGETS
# names others (snapshot_hdf5 mostly exercises libhdf5 itself: see fuzz_snapshot_hdf5.cpp);
# FUZZ_SEED fixes libFuzzer's seed (the test suite's short run uses 1, so CI repeats itself);
# FUZZ_RUNS stops each target after that many executions (SECONDS is then only a cap).
set -euo pipefail
here=$(cd "$(dirname "$0")" && pwd)
root=$(cd "$here/../.." && pwd)
seconds=${1:-60}
build=${2:-$root/build-fuzz}
read -r -a targets <<<"${FUZZ_TARGETS:-params snapshot_binary cooling_table transfer_table tables}"
cmake -S "$root" -B "$build" -DCMAKE_BUILD_TYPE=RelWithDebInfo -DCMAKE_C_COMPILER=clang -DCMAKE_CXX_COMPILER=clang++ \
  -DPROTOGAL_FUZZ=ON -DPROTOGAL_OPENMP=OFF -DPROTOGAL_TESTS=OFF -DPROTOGAL_BENCH=OFF > "$build.configure.log" 2>&1 ||
  { cat "$build.configure.log"; exit 1; }
cmake --build "$build" -j2 --target "${targets[@]/#/fuzz_}" > "$build.build.log" 2>&1 || { tail -30 "$build.build.log"; exit 1; }
fail=0
export LSAN_OPTIONS="suppressions=$here/lsan.supp:print_suppressions=0"
for t in "${targets[@]}"; do
  work=$(mktemp -d)
  cp -r "$here/corpus/$t/." "$work/"
  mkdir -p "$build/crashes/$t"
  log="$build/fuzz_$t.log"
  if "$build/bin/fuzz_$t" -max_total_time="$seconds" -timeout=10 -rss_limit_mb=2048 -max_len=65536 -seed="${FUZZ_SEED:-0}" -runs="${FUZZ_RUNS:--1}" \
       -artifact_prefix="$build/crashes/$t/" "$work" > "$log" 2>&1; then
    echo "ok   fuzz_$t: $(grep -o 'Done [0-9]* runs in [0-9]* second' "$log" | tail -1)s, no crash"
  else
    echo "FAIL fuzz_$t: see $log and $build/crashes/$t/"; tail -30 "$log"; fail=1
  fi
  rm -rf "$work"
done
exit $fail
