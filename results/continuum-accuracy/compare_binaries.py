#!/usr/bin/env python3
"""Two builds side by side on the scenes of run.py, with the default
settings: for each scene the two runs start together, one pinned to each
core (swapped from one scene to the next), so that both see the same moment
of the machine. Prints per scene the errors, cycles and CPU time of each,
the bar's count and the CPU time ratio new/old (compare_settings.py's
table, the binaries differing instead of the settings).

usage: results/continuum-accuracy/compare_binaries.py OLD_SHEARZONE NEW_SHEARZONE
"""
import sys

import compare_settings

if __name__ == "__main__":
    if len(sys.argv) != 3:
        raise SystemExit(__doc__)
    compare_settings.main(sys.argv[1], sys.argv[2], "", "")
