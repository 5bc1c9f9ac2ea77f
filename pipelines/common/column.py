"""Prints FACTOR x the first value of COLUMN in a protogal CSV table.
Usage: column.py TABLE.csv COLUMN [FACTOR]"""
import sys

import protocsv

if len(sys.argv) not in (3, 4):
    raise SystemExit(__doc__)
factor = float(sys.argv[3]) if len(sys.argv) == 4 else 1.0
print(repr(factor * protocsv.column(sys.argv[1], sys.argv[2])[0]))
