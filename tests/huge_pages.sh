#!/usr/bin/env bash
# Every executable starts itself again with glibc's malloc on transparent huge pages
# (core/cli.hpp, restart_with_huge_pages), keeps tunables the user set, and keeps the
# ordinary pages with PROTOGAL_HUGE_PAGES=0: what -v logs of it, for one tool of each kind
# (protogal-sim enters MPI after it, protogal-profile is a file tool).
# Usage: huge_pages.sh BIN_DIR
source "$(dirname "$0")/script_setup.sh" "$1"
cd "$work"
fail=0
# says WANT ENV... -- TOOL ARGS: the tool's -v log names WANT.
says() {
  local want=$1; shift
  local envs=()
  while [ "$1" != "--" ]; do envs+=("$1"); shift; done
  shift
  local log
  log=$(env -u GLIBC_TUNABLES "${envs[@]}" "$@" 2>&1) || true  # the tools stop at the missing file
  if grep -qF "$want" <<<"$log"; then echo "ok   ${envs[*]:-(no setting)} $1: '$want'"
  else echo "FAIL ${envs[*]:-(no setting)} $1: no '$want' in: $(grep -i pages <<<"$log" | head -2)"; fail=1; fi
}
for tool in "protogal-sim -v missing.yml" "protogal-profile -v missing.hdf5 -o out.csv"; do
  read -r -a cmd <<<"$tool"
  cmd[0]=$bin/${cmd[0]}
  says "transparent huge pages (GLIBC_TUNABLES=glibc.malloc.hugetlb=1)" -- "${cmd[@]}"
  says "transparent huge pages (GLIBC_TUNABLES=glibc.malloc.check=0:glibc.malloc.hugetlb=1)" \
    GLIBC_TUNABLES=glibc.malloc.check=0 -- "${cmd[@]}"
  says "large arrays on ordinary pages" PROTOGAL_HUGE_PAGES=0 -- "${cmd[@]}"
done
exit $fail
