#!/usr/bin/env python3
"""Every GoogleTest test of the given binaries is run by some ctest entry:
its full name matches a --gtest_filter pattern that tests/CMakeLists.txt
passes to that binary (an entry without a filter runs all of them; tests
named DISABLED_ are left out, as gtest does).
A test that no entry names would compile, pass locally and never run in CI.

usage: check_registered.py tests/CMakeLists.txt BINARY...
"""
import fnmatch
import os
import re
import subprocess
import sys

text = open(sys.argv[1]).read()
missing = []
for binary in sys.argv[2:]:
    name = os.path.basename(binary)
    patterns = []
    # the binary as a command: `COMMAND name ...` or `$<TARGET_FILE:name>`
    for m in re.finditer(r"(?:COMMAND\s+|\$<TARGET_FILE:)%s\b>?([^\n]*)" % re.escape(name), text):
        rest = m.group(1)
        f = re.search(r"--gtest_filter=([^\s)\"]+)", rest)
        if f:
            patterns += f.group(1).split(":")
        elif re.match(r"\s*\)", rest):  # COMMAND name) : every test
            patterns.append("*")
    listing = subprocess.run([binary, "--gtest_list_tests"], check=True,
                             capture_output=True, text=True).stdout
    suite = None
    for line in listing.splitlines():
        if not line.strip():
            continue
        if not line.startswith(" "):
            suite = line.split()[0]
            continue
        test = suite + line.split()[0]
        if "DISABLED_" in test:  # switched off on purpose; gtest skips them
            continue
        if not any(fnmatch.fnmatchcase(test, p) for p in patterns if not p.startswith("-")):
            missing.append(f"{name}: {test}")
for m in missing:
    print("not run by any ctest entry:", m)
print(f"{len(missing)} tests not registered")
sys.exit(1 if missing else 0)
