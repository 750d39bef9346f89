#!/usr/bin/env python3
"""Summary of the pose reports of an index database or of a folder of `unfold pose --report` files.

Usage: scripts/pose_reports_summary.py DB_OR_DIR
DB: an `unfold index` database (its shapes' pose_report and seconds columns); DIR: *.json reports
(as scripts/lib/canonical_poses.sh writes them). Prints how many failed (a database's shapes stored with an error), how many converged, the iterations (mean,
range), the stretch (median, range), the largest relative volume error and inverted-tet count
(where reported) and the solver seconds (sum, range; for a database the worker seconds per shape).
"""
import glob
import json
import os
import sqlite3
import statistics
import sys


def reports(path):
    if os.path.isdir(path):
        for f in sorted(glob.glob(os.path.join(path, "*.json"))):
            r = json.load(open(f))
            yield r, r.get("seconds", {}).get("solve", r.get("seconds", {}).get("total", 0.0))
    else:
        from urllib.parse import quote
        db = sqlite3.connect("file:%s?mode=ro" % quote(os.path.abspath(path)), uri=True)
        for rep, seconds in db.execute("select pose_report, seconds from shapes where ok = 1"):
            yield json.loads(rep), seconds


def failed_shapes(path):
    """How many shapes of a database failed (0 for a folder of reports)."""
    if os.path.isdir(path):
        return 0
    from urllib.parse import quote
    db = sqlite3.connect("file:%s?mode=ro" % quote(os.path.abspath(path)), uri=True)
    return db.execute("select count(*) from shapes where ok = 0").fetchone()[0]


def main():
    if sys.argv[1:] in (["-h"], ["--help"]):
        print(__doc__.strip())
        return
    if len(sys.argv) != 2:
        sys.exit(__doc__)
    if not os.path.exists(sys.argv[1]):
        sys.exit("%s: no such database or folder" % sys.argv[1])
    rows = list(reports(sys.argv[1]))
    failed = failed_shapes(sys.argv[1])
    if failed:
        print("failed %d (stored with an error, no pose report: `unfold list --db DB` names them)" % failed)
    if not rows:
        sys.exit("%s: no pose reports" % sys.argv[1])
    its = [r["iterations"] for r, _ in rows if "iterations" in r]
    stretch = [r["stretch_percent"] for r, _ in rows]
    secs = [s for _, s in rows]
    cons = [r["constraints"] for r, _ in rows if "constraints" in r]
    print("reports %d, converged %d" % (len(rows), sum(1 for r, _ in rows if r.get("converged", True))))
    if its:
        print("iterations mean %.1f, range %d-%d" % (statistics.mean(its), min(its), max(its)))
    print("stretch %% median %.1f, range %.1f-%.1f" % (statistics.median(stretch), min(stretch), max(stretch)))
    if cons:
        print("max relative volume error %.1e, inverted tets %d" % (
            max(c["max_relative_volume_error"] for c in cons), sum(c["inverted_tets"] for c in cons)))
    print("seconds total %.0f, range %.0f-%.0f" % (sum(secs), min(secs), max(secs)))


if __name__ == "__main__":
    main()
