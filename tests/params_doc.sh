#!/usr/bin/env bash
# docs/parameters.md must equal what the programs say about their parameters.
set -u
here=$(cd "$(dirname "$0")" && pwd)
if diff <(bash "$here/../scripts/gen-params-doc.sh" "$1") "$here/../docs/parameters.md"; then
  echo "1 passed, 0 failed"
else
  echo "docs/parameters.md is stale: run scripts/gen-params-doc.sh build/bin > docs/parameters.md"
  echo "0 passed, 1 failed"
  exit 1
fi
