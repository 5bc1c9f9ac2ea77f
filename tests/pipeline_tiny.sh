#!/usr/bin/env bash
# A pipeline's CI-sized chain through make (target tiny), then its products checked.
# Usage: pipeline_tiny.sh BIN_DIR king|evrard|rotating|box
source "$(dirname "$0")/script_setup.sh" "$1"
make -s -f "$here/../pipelines/$2/Makefile" BIN="$bin" TINY_OUT="$work/out" -j2 tiny > "$work/log.txt" 2>&1 ||
  { cat "$work/log.txt"; echo "FAIL make tiny"; exit 1; }
"$py" "$here/check_pipeline_products.py" "$2" "$work/out"
