#!/usr/bin/env python3
"""Screenshots of a validation report's page in headless chromium: its
first screen, and one run's section (its Fig. 1 analogue and profiles) cut
out of the same page into a temporary file beside it (the page's own CSS
and images).

usage: results/validation/screenshots.py REPORT_DIR RUN OUT_DIR
  e.g. results/validation/screenshots.py results/validation/refraction/report \\
           A_alpha30_R40_L20_I0.03 results/validation
writes OUT_DIR/page_first_screen.png and OUT_DIR/page_fig1_RUN.png
"""
import os
import re
import subprocess
import sys
import tempfile

report, run, out = sys.argv[1:4]
page = os.path.join(report, "index.html")
html = open(page).read()


def shoot(path, target, height):
    with tempfile.TemporaryDirectory() as profile:
        subprocess.run(["chromium", "--headless", "--no-sandbox", "--disable-gpu",
                        "--hide-scrollbars", "--run-all-compositor-stages-before-draw",
                        "--virtual-time-budget=8000", f"--user-data-dir={profile}",
                        f"--window-size=1280,{height}", f"--screenshot={target}",
                        "file://" + os.path.abspath(path)],
                       check=True, stdout=subprocess.DEVNULL,
                       stderr=subprocess.DEVNULL)
    print("screenshots.py: wrote", target)


shoot(page, os.path.join(out, "page_first_screen.png"), 900)
# the run's section: from its heading to the next run's (or the set-up)
start = html.index(f'<h3 id="run-{run}">')
end = min([m.start() for m in re.finditer(r'<h3 id="run-|<h2 id="setup"', html)
           if m.start() > start] or [len(html)])
head = html[:html.index("<body")]
cut = os.path.join(report, ".screenshot.html")
with open(cut, "w") as f:
    f.write(head + "<body>" + html[start:end] + "</body></html>")
try:
    shoot(cut, os.path.join(out, f"page_fig1_{run}.png"), 1100)
finally:
    os.remove(cut)
