"""The layering of the code, checked on its includes: core <- physics <- {ics, sim, analysis};
core includes nothing above it, physics nothing of the stages, ics and analysis nothing of
sim, and no sim/ module (hydro, cooling, merging, timestep) another one.
Usage: check_layering.py SOURCE_DIR"""
import os
import re
import sys

root = sys.argv[1]
LAYERS = ["core", "physics", "ics", "sim", "analysis"]
MODULES = ["hydro", "cooling", "merging", "timestep"]
ALLOWED = {"core": {"core"}, "physics": {"core", "physics"}, "ics": {"core", "physics", "ics"},
           "sim": {"core", "physics", "sim"}, "analysis": {"core", "physics", "analysis"}}

# Which layer (and sim module) owns each header, by the include path it is reached with.
owner = {}
for layer in LAYERS:
    for dirpath, _, files in os.walk(os.path.join(root, layer)):
        for f in files:
            if f.endswith(".hpp"):
                rel = os.path.relpath(os.path.join(dirpath, f), os.path.join(root, layer))
                module = rel.split(os.sep)[0] if os.sep in rel else None
                owner[rel.replace(os.sep, "/")] = (layer, module)

failures = []
include = re.compile(r'^\s*#\s*include\s+"([^"]+)"')
for layer in LAYERS:
    for dirpath, _, files in os.walk(os.path.join(root, layer)):
        for f in files:
            if not f.endswith((".cpp", ".hpp")):
                continue
            path = os.path.join(dirpath, f)
            rel = os.path.relpath(path, os.path.join(root, layer))
            my_module = rel.split(os.sep)[0] if os.sep in rel else None
            for n, line in enumerate(open(path), 1):
                m = include.match(line)
                if not m or m.group(1) not in owner:
                    continue
                their_layer, their_module = owner[m.group(1)]
                where = f"{os.path.relpath(path, root)}:{n}: includes {m.group(1)} ({their_layer}"
                if their_layer not in ALLOWED[layer]:
                    failures.append(f"{where}): {layer} may not include {their_layer}")
                elif (layer == "sim" and my_module in MODULES and their_module in MODULES
                      and their_module != my_module):
                    failures.append(f"{where}/{their_module}): one sim/ module includes another")
for f in failures:
    print("FAIL " + f)
print(f"{len(owner)} headers, {0 if failures else 1} passed, {len(failures)} failed")
sys.exit(1 if failures else 0)
