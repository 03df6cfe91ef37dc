#!/usr/bin/env python3
"""The modules' dependencies point one way (README.md, "Layout"): every
project header a module's sources, headers and tests include belongs to a
module it may use, and a library's CMakeLists links only such modules.

usage: test_layout.py SOURCE_DIR
"""
import os
import re
import sys

SOURCE = sys.argv[1]
# module -> the modules it may use (itself included)
ALLOWED = {
    "common": {"common"},
    "geometry": {"geometry"},
    "rheology": {"rheology", "common"},
    "continuum": {"continuum", "common", "geometry", "rheology"},
    "particles": {"particles", "common", "geometry"},
    "calibration": {"calibration", "particles", "rheology", "common",
                    "geometry"},
    "validation": {"validation", "calibration", "particles", "rheology",
                   "common", "geometry"},
}
LIBRARY = {"shearzone_common": "common", "shearzone_parameters": "common",
           "shearzone_geometry": "geometry", "shearzone_rheology": "rheology",
           "shearzone_continuum": "continuum",
           "shearzone_dem_core": "particles",
           "shearzone_particles": "particles",
           "shearzone_calibration_core": "calibration",
           "shearzone_calibration": "calibration",
           "shearzone_validation": "validation"}
include = re.compile(r'#include <shearzone/(\w+)/')
failures = []
for module, allowed in ALLOWED.items():
    for tree in (os.path.join(SOURCE, module),
                 os.path.join(SOURCE, "tests", module)):
        for root, _, files in os.walk(tree):
            for name in files:
                if not name.endswith((".h", ".cc")):
                    continue
                path = os.path.join(root, name)
                with open(path) as f:
                    for n, line in enumerate(f, 1):
                        m = include.match(line)
                        if m and m.group(1) not in allowed | {"revision.h"}:
                            failures.append(f"{path}:{n}: {module} includes "
                                            f"shearzone/{m.group(1)}/")
    cmake = os.path.join(SOURCE, module, "CMakeLists.txt")
    with open(cmake) as f:
        text = f.read()
    for block in re.findall(r"target_link_libraries\(([^)]*)\)", text):
        for word in block.split()[1:]:
            used = LIBRARY.get(word)
            if used and used not in allowed:
                failures.append(f"{cmake}: {module} links {word}")
for f in failures:
    print("FAIL", f)
print(f"{len(failures)} dependency against the layout" if failures
      else "every dependency points the way of the layout")
sys.exit(1 if failures else 0)
