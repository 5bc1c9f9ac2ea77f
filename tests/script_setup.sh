# Sourced by the shell tests: `bin` (the binaries, from $1), `here` (tests/), `py` (Debian's
# python3, which has h5py, yt and astropy), and a scratch folder `work`, removed on exit.
set -eu
bin=$(cd "$1" && pwd)
here=$(cd "$(dirname "${BASH_SOURCE[1]}")" && pwd)
py=/usr/bin/python3
[ -x "$py" ] || py=python3
work=$(mktemp -d)
trap 'rm -rf "$work"' EXIT
