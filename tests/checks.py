"""The one pass/fail helper of the Python client tests: check(name, ok) prints a line per
check; finish() prints the tally ('N passed, M failed', as ctest's scripts report) and exits
non-zero on any failure."""
import sys

_failures = []
_count = [0]


def check(name, ok):
    _count[0] += 1
    print(("ok   " if ok else "FAIL ") + name)
    if not ok:
        _failures.append(name)


def finish():
    print(f"{_count[0] - len(_failures)} passed, {len(_failures)} failed")
    sys.exit(1 if _failures else 0)
