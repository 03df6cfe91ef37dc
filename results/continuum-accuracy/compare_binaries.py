#!/usr/bin/env python3
"""Two builds side by side on the scenes of run.py, with the default
settings: for each scene the two runs start together, one pinned to each
core (swapped from one scene to the next), so that both see the same moment
of the machine. Prints per scene the errors, cycles and CPU time of each,
the bar's count and the CPU time ratio new/old (compare_settings.py's
table, the binaries differing instead of the settings). With --sequential the
two runs of a scene go one after the other on core 0, each alone on the
machine as in run.py (which goes first alternates from scene to scene).

usage: results/continuum-accuracy/compare_binaries.py [--sequential] OLD_SHEARZONE NEW_SHEARZONE
"""
import sys

import compare_settings

if __name__ == "__main__":
    args = sys.argv[1:]
    sequential = "--sequential" in args
    args = [a for a in args if a != "--sequential"]
    if len(args) != 2:
        raise SystemExit(__doc__)
    compare_settings.main(args[0], args[1], "", "", sequential)
