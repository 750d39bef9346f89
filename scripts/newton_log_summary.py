#!/usr/bin/env python3
"""Where the Newton solver's iterations and seconds go, from its `-v -v` log.

Usage: scripts/newton_log_summary.py [--steps] LOG
LOG: the stderr of `unfold -v -v pose ... --solver newton` (or `unfold pose -vv`). Prints one row
per barrier stage (mu): iterations, factorizations, how many steps took the exact, projected or
convexified matrix, how many were cut (alpha < 1) and how many of those below 0.1 (which raise
the next shift), the largest shift; then the totals, with the seconds the log attributes to
assembly and factorization. --steps: first one row per iteration (E, mu, matrix, shift, alpha,
boundary rejects), the table session 28 read to find the iterations lost to shift decay.
"""
import collections
import re
import sys

ITERATION = re.compile(r"^newton\s+(\d+)\s+E (\S+)\s+primal (\S+)\s+dual (\S+)\s+compl (\S+)\s+mu (\S+)")
FACTORIZATION = re.compile(r"^\s+assemble (\S+)s factorize (\S+)s shift (\S+) negative")
STEP = re.compile(r"^\s+step with the (\w+) matrix, shift (\S+)")
LINE_SEARCH = re.compile(r"^\s+alpha (\S+) alpha_z \S+ nu \S+ boundary rejects (\d+)")


def parse(lines):
    """Per iteration: number, energy, mu, factorizations, matrix, shift, alpha, boundary rejects."""
    steps, current = [], None
    seconds = {"assemble": 0.0, "factorize": 0.0}
    for line in lines:
        m = ITERATION.match(line)
        if m:
            current = {"it": int(m.group(1)), "E": float(m.group(2)), "mu": float(m.group(6)),
                       "factorizations": 0, "matrix": None, "shift": None, "alpha": None, "rejects": 0}
            steps.append(current)
            continue
        if current is None:
            continue
        m = FACTORIZATION.match(line)
        if m:
            current["factorizations"] += 1
            seconds["assemble"] += float(m.group(1))
            seconds["factorize"] += float(m.group(2))
            continue
        m = STEP.match(line)
        if m:
            current["matrix"], current["shift"] = m.group(1), float(m.group(2))
            continue
        m = LINE_SEARCH.match(line)
        if m:
            current["alpha"], current["rejects"] = float(m.group(1)), int(m.group(2))
    return steps, seconds


def main():
    args = sys.argv[1:]
    show_steps = "--steps" in args
    args = [a for a in args if a != "--steps"]
    if args in (["-h"], ["--help"]):
        print(__doc__.strip())
        return 0
    if len(args) != 1:
        print(__doc__.strip(), file=sys.stderr)  # a usage error: the usage on stderr, rc 2
        return 2
    with open(args[0], errors="replace") as f:
        steps, seconds = parse(f)
    if not steps:
        print("%s: no 'newton N  E ...' lines: not a -v -v log of the Newton solver" % args[0], file=sys.stderr)
        return 1
    if show_steps:
        print("| iteration | E | mu | matrix | shift | alpha | boundary rejects |")
        print("|---:|---:|---:|---|---:|---:|---:|")
        for s in steps:
            if s["alpha"] is None:  # the last line: converged or stopped before a step
                print("| %d | %.10f | %.1e | | | | |" % (s["it"], s["E"], s["mu"]))
            else:
                print("| %d | %.10f | %.1e | %s | %.2e | %.3g | %d |" % (s["it"], s["E"], s["mu"], s["matrix"],
                                                                        s["shift"], s["alpha"], s["rejects"]))
        print()
    stages = collections.OrderedDict()
    for s in steps:
        if s["alpha"] is not None:
            stages.setdefault(s["mu"], []).append(s)
    print("| mu | iterations | factorizations | exact | projected | convexified | cut | cut below 0.1 | largest shift |")
    print("|---:|---:|---:|---:|---:|---:|---:|---:|---:|")
    for mu, rows in stages.items():
        kinds = collections.Counter(r["matrix"] for r in rows)
        print("| %.1e | %d | %d | %d | %d | %d | %d | %d | %.1e |" % (
            mu, len(rows), sum(r["factorizations"] for r in rows), kinds["exact"], kinds["projected"],
            kinds["convexified"], sum(r["alpha"] < 1 for r in rows), sum(r["alpha"] < 0.1 for r in rows),
            max(r["shift"] for r in rows)))
    taken = [s for s in steps if s["alpha"] is not None]
    print()
    print("%d iterations, %d factorizations; assembly %.2f s, factorization %.2f s (as the log times them)" % (
        len(taken), sum(s["factorizations"] for s in taken), seconds["assemble"], seconds["factorize"]))
    return 0


if __name__ == "__main__":
    sys.exit(main())
