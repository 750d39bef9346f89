#!/usr/bin/env python3
"""Counts the defects `unfold check --json` found, per data folder.

Usage: build/unfold check --json FILES... | python3 scripts/check_summary.py
(`unfold check` exits 1 when any file has a defect; its JSON is complete either way.) Prints, per
folder (the file's parent directory) and in all, how many files are clean and how many have each
kind of defect (a file can have several kinds).
"""
import collections
import json
import os
import sys


def main():
    if len(sys.argv) > 1:
        print(__doc__.strip())
        return 0 if sys.argv[1] in ("-h", "--help") else 2
    try:
        files = json.load(sys.stdin)
    except json.JSONDecodeError as e:
        sys.exit("check_summary.py: error: standard input is not the JSON of `unfold check --json` (%s)" % e)
    if not isinstance(files, list):
        sys.exit("check_summary.py: error: standard input is not the JSON array of `unfold check --json`")
    per_folder = collections.defaultdict(collections.Counter)
    for f in files:
        for folder in (os.path.basename(os.path.dirname(f["file"])) or ".", "all"):
            c = per_folder[folder]
            c["files"] += 1
            if "error" in f:
                c["unreadable"] += 1
                continue
            c["clean"] += bool(f["clean"])
            for kind, count in f["defects"].items():
                if (kind == "components" and count > 1) or (kind != "components" and count > 0):
                    c[kind] += 1
            if not f["size_supported"]:
                c["unsupported_size"] += 1
    kinds = sorted({k for c in per_folder.values() for k in c} - {"files", "clean"})
    print("| " + " | ".join(["folder", "files", "clean"] + kinds) + " |")
    print("|---|" + "---:|" * (len(kinds) + 2))
    for folder in sorted(per_folder, key=lambda x: (x == "all", x)):
        c = per_folder[folder]
        print("| " + " | ".join([folder, str(c["files"]), str(c["clean"])] + [str(c[k]) for k in kinds]) + " |")
    return 0


if __name__ == "__main__":
    sys.exit(main())
