#!/usr/bin/env python3
"""Open the page of `shearzone validate` (REPORT_DIR/index.html, written by
scripts/validation_report.py) in a real headless browser (Debian's
chromium) and check what a reader would see:

* every <img> of the page loaded: the page's own script records, on the
  window's load event, `data-images-loaded="k/n"` and
  `data-images-failed='["src", ...]'` on <body> (complete and
  naturalWidth > 0); the DOM is read back after that with --dump-dom;
* the Fig. 2, Fig. 3 and ratio-against-I (data-figure="ratio_vs_I")
  images are there, and for every run of REPORT_DIR/report.json its Fig. 1
  image, and its profiles image or the page's note that it has none; the
  page has no other images (their count is those);
* <table id="verdicts"> exists with at least one row; where report.json
  has a non-empty `comparisons` list, <table id="comparisons"> exists with
  a row per comparison;
* no console errors: the page's own record of script errors and
  console.error calls (`data-console-errors` on <body>, written by the
  same load script) is empty, and the browser's log (--enable-logging)
  has no console message of an uncaught exception or an error.

Exit status 0 if all hold, 1 with a message per failure, 2 for usage, 77
(skipped) if chromium is not installed. $CHROMIUM names another browser
binary.

usage: check_page.py REPORT_DIR [--screenshot FILE] [--timeout SECONDS]
"""
import argparse
import json
import os
import re
import shutil
import subprocess
import sys
import tempfile
from html.parser import HTMLParser

SKIP = 77
# the report's own figures, one image each
REPORT_FIGURES = (("fig2", "Fig. 2"), ("fig3", "Fig. 3"),
                  ("ratio_vs_I", "the ratio against I"))
# a console message of the browser's log (--enable-logging=stderr):
# [pid:tid:time:INFO:CONSOLE:line] "message", source: url (line)
CONSOLE_LINE = re.compile(r":CONSOLE[^\]]*\]\s*\"(.*)\", source: (\S*)")
CONSOLE_ERROR = re.compile(r"Uncaught|Error|error")


class Page(HTMLParser):
    """The parts of the dumped DOM that the checks need."""

    def __init__(self):
        super().__init__(convert_charrefs=True)
        self.body = None
        self.images = []
        self.absent = []
        # table id -> [tables of that id, rows with a cell]
        self.tables = {}
        self._stack = []          # the open tables' ids (None: no id)
        self._row_has_cell = False

    @property
    def verdict_tables(self):
        return self.tables.get("verdicts", [0, 0])[0]

    @property
    def verdict_rows(self):
        return self.tables.get("verdicts", [0, 0])[1]

    def handle_starttag(self, tag, attrs):
        a = dict(attrs)
        if tag == "body" and self.body is None:
            self.body = a
        elif tag == "img":
            self.images.append(a)
        elif "data-absent" in a:
            self.absent.append(a)
        if tag == "table":
            self._stack.append(a.get("id"))
            if a.get("id"):
                self.tables.setdefault(a["id"], [0, 0])[0] += 1
        elif self._stack and self._stack[-1] and tag == "tr":
            self._row_has_cell = False
        elif self._stack and self._stack[-1] and tag == "td" \
                and not self._row_has_cell:
            self._row_has_cell = True
            self.tables[self._stack[-1]][1] += 1

    def handle_endtag(self, tag):
        if tag == "table" and self._stack:
            self._stack.pop()


def chromium():
    for name in (os.environ.get("CHROMIUM"), "chromium", "chromium-browser"):
        if name and shutil.which(name):
            return shutil.which(name)
    return None


def browse(browser, url, extra, timeout):
    """Run the headless browser on url; (stdout, stderr)."""
    with tempfile.TemporaryDirectory(prefix="check_page.") as profile:
        cmd = [browser, "--headless", "--no-sandbox", "--disable-gpu",
               "--no-first-run", "--no-default-browser-check",
               "--disable-extensions", "--user-data-dir=" + profile,
               # the DOM is read once the page (images included) has
               # loaded; the virtual time budget lets the load handlers run
               "--virtual-time-budget=5000"] + extra + [url]
        p = subprocess.run(cmd, stdout=subprocess.PIPE,
                           stderr=subprocess.PIPE, timeout=timeout,
                           text=True)
        return p.returncode, p.stdout, p.stderr


def read_report(report_dir, failures):
    """(run names, comparisons: the number of objects in report.json's
    `comparisons`, 0 where absent or empty)."""
    path = os.path.join(report_dir, "report.json")
    try:
        with open(path, encoding="utf-8") as f:
            report = json.load(f)
        names = [r["name"] for r in report["runs"]]
    except (OSError, ValueError, KeyError, TypeError) as e:
        failures.append("cannot read the runs of %s (%s)" % (path, e))
        return [], 0
    comparisons = report.get("comparisons")
    if not isinstance(comparisons, list):
        return names, 0
    return names, sum(isinstance(c, dict) for c in comparisons)


def console_errors(log):
    """The console messages of the browser's log that report an error."""
    out = []
    for line in log.splitlines():
        m = CONSOLE_LINE.search(line)
        if m and CONSOLE_ERROR.search(m.group(1)):
            out.append("%s (%s)" % (m.group(1), m.group(2)))
    return out


def main():
    ap = argparse.ArgumentParser(
        description="Check the validation page in headless chromium.")
    ap.add_argument("report_dir")
    ap.add_argument("--screenshot", metavar="FILE",
                    help="write a PNG of the first screen (1280 x 900)")
    ap.add_argument("--timeout", type=float, default=120.0,
                    help="seconds allowed per browser run (default 120)")
    a = ap.parse_args()

    browser = chromium()
    if browser is None:
        print("check_page: SKIP: chromium is not installed (Debian: "
              "apt-get install chromium); the page was not checked")
        return SKIP
    index = os.path.abspath(os.path.join(a.report_dir, "index.html"))
    if not os.path.isfile(index):
        print("check_page: FAIL: %s does not exist" % index)
        return 1
    url = "file://" + index
    try:
        rc, dom, err = browse(browser, url, [
            "--enable-logging=stderr", "--v=0", "--dump-dom"], a.timeout)
    except subprocess.TimeoutExpired:
        print("check_page: FAIL: %s did not finish within %g s on %s"
              % (browser, a.timeout, url))
        return 1
    if rc != 0 or not dom.strip():
        tail = "\n".join(err.strip().splitlines()[-5:])
        print("check_page: FAIL: %s --dump-dom %s exited %d with no page%s"
              % (browser, url, rc, ("\n" + tail) if tail else ""))
        return 1

    page = Page()
    page.feed(dom)
    failures = []

    body = page.body or {}
    loaded = body.get("data-images-loaded")
    if loaded is None:
        failures.append("the page's load script did not run (no "
                        "data-images-loaded on <body>): the load event "
                        "did not fire before the DOM was dumped, or the "
                        "page is not validation_report.py's")
    else:
        try:
            k, n = (int(x) for x in loaded.split("/"))
        except ValueError:
            k = n = -1
            failures.append("data-images-loaded = %r is not k/n" % loaded)
        try:
            failed = json.loads(body.get("data-images-failed") or "[]")
        except ValueError:
            failed = [body.get("data-images-failed")]
        if n == 0:
            failures.append("the page has no images")
        if k != n or failed:
            failures.append("%s of %s images loaded; failed: %s"
                            % (k, n, ", ".join(str(f) for f in failed)
                               or "(not named)"))
        if n != len(page.images):
            failures.append("the load script counted %d images, the DOM "
                            "has %d" % (n, len(page.images)))

    def images(kind, run=None):
        return [i for i in page.images if i.get("data-figure") == kind
                and (run is None or i.get("data-run") == run)]

    expected = 0
    for kind, what in REPORT_FIGURES:
        if not images(kind):
            failures.append("no %s image (data-figure=\"%s\")" % (what, kind))
        expected += 1
    runs, comparisons = read_report(a.report_dir, failures)
    for run in runs:
        expected += 1
        if not images("fig1", run):
            failures.append("run '%s': no Fig. 1 image" % run)
        if images("profiles", run):
            expected += 1
        elif not any(
                x.get("data-absent") == "profiles" and x.get("data-run") == run
                for x in page.absent):
            failures.append("run '%s': no profiles image and no note that "
                            "it has none" % run)
    if len(page.images) != expected:
        failures.append("the page has %d images, expected %d (%s, a Fig. 1 "
                        "per run and the runs' profiles)"
                        % (len(page.images), expected,
                           ", ".join(w for _, w in REPORT_FIGURES)))
    if page.verdict_tables == 0:
        failures.append('no <table id="verdicts">')
    elif page.verdict_rows == 0:
        failures.append('<table id="verdicts"> has no rows')
    table = page.tables.get("comparisons")
    if comparisons:
        if table is None:
            failures.append('report.json has %d comparisons, the page no '
                            '<table id="comparisons">' % comparisons)
        elif table[1] != comparisons:
            failures.append('<table id="comparisons"> has %d rows for the '
                            "%d comparisons of report.json"
                            % (table[1], comparisons))

    if "data-console-errors" in body:
        try:
            errors = json.loads(body.get("data-console-errors") or "[]")
        except ValueError:
            errors = [body.get("data-console-errors")]
        for e in errors if isinstance(errors, list) else [errors]:
            failures.append("console error on the page: %s" % e)
    elif loaded is not None:
        failures.append("the page's load script does not record console "
                        "errors (no data-console-errors on <body>)")
    for e in console_errors(err):
        failures.append("console error in the browser's log: %s" % e)

    if a.screenshot:
        shot = os.path.abspath(a.screenshot)
        if os.path.exists(shot):
            os.remove(shot)
        try:
            rc, _, err = browse(browser, url, [
                "--hide-scrollbars", "--window-size=1280,900",
                "--run-all-compositor-stages-before-draw",
                "--screenshot=" + shot], a.timeout)
        except subprocess.TimeoutExpired:
            rc = -1
        if not os.path.isfile(shot) or os.path.getsize(shot) == 0:
            failures.append("no screenshot written to %s (exit %d)"
                            % (shot, rc))

    if failures:
        for f in failures:
            print("check_page: FAIL: %s" % f)
        return 1
    print("check_page: OK: %s: %s images loaded, %d runs, %d verdict rows, "
          "%d comparison rows, no console errors%s"
          % (index, loaded, len(runs), page.verdict_rows,
             (table or [0, 0])[1],
             ", screenshot %s" % a.screenshot if a.screenshot else ""))
    return 0


if __name__ == "__main__":
    sys.exit(main())
