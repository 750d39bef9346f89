#!/usr/bin/env python3
"""Where the Newton solver's iterations and seconds go, from its `-v -v` log.

Usage: scripts/newton_log_summary.py [--steps] LOG
LOG: the stderr of `unfold -v -v pose ... --solver newton` (or `unfold pose -vv`). Prints one row
per barrier stage (mu): iterations, factorizations, how many steps took the exact, projected or
convexified matrix, how many were cut (alpha < 1) and how many of those below 0.1 (which raise
the next shift), the largest shift; then the totals, with the seconds the log attributes to
assembly and factorization. --steps: first one row per iteration (E, mu, matrix, shift, alpha,
boundary rejects), the table session 28 read to find the iterations lost to shift decay.

A step counts in the barrier stage it was taken in: the solver prints an iteration's line before
it lowers mu, so a step's mu is the one printed on the next iteration's line. Only steps that led
to a new iterate count as iterations (a failed line search does not); factorizations count in
every iteration. A log of several solves (a guided stage first: the iteration counter starts
again at 0) gets one table per solve. A coarse level (--coarse-start) is solved without a log of
its own: its counts are only on the log's "coarse start:" line, which is printed beside the
tables, and the totals here leave it out.
"""
import collections
import re
import sys

ITERATION = re.compile(r"^newton\s+(\d+)\s+E (\S+)\s+primal (\S+)\s+dual (\S+)\s+compl (\S+)\s+mu (\S+)")
FACTORIZATION = re.compile(r"^\s+assemble (\S+)s factorize (\S+)s shift (\S+) negative")
STEP = re.compile(r"^\s+step with the (\w+) matrix, shift (\S+)")
LINE_SEARCH = re.compile(r"^\s+alpha (\S+) alpha_z \S+ nu \S+ boundary rejects (\d+)")


def parse(lines):
    """Solves, each a list of iterations: number, energy, printed mu, the mu of its step,
    factorizations, matrix, shift, alpha, boundary rejects, and whether the step led to a new
    iterate. Also the seconds of assembly and factorization over the whole log."""
    solves, current = [], None
    seconds = {"assemble": 0.0, "factorize": 0.0}
    for line in lines:
        m = ITERATION.match(line)
        if m:
            it, mu = int(m.group(1)), float(m.group(6))
            if it == 0 or not solves:
                solves.append([])
            elif current is not None:
                current["step_mu"], current["taken"] = mu, current["alpha"] is not None
            current = {"it": it, "E": float(m.group(2)), "mu": mu, "step_mu": mu, "taken": False,
                       "factorizations": 0, "matrix": None, "shift": None, "alpha": None, "rejects": 0}
            solves[-1].append(current)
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
    return solves, seconds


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
    try:
        with open(args[0], errors="replace") as f:
            lines = f.readlines()
    except OSError as e:
        print("%s: cannot read: %s" % (args[0], e.strerror), file=sys.stderr)
        return 1
    solves, seconds = parse(lines)
    if not solves:
        print("%s: no 'newton N  E ...' lines: not a -v -v log of the Newton solver" % args[0], file=sys.stderr)
        return 1
    for number, steps in enumerate(solves, 1):
        if len(solves) > 1:
            print("solve %d of %d:" % (number, len(solves)))
            print()
        summarize(steps, show_steps)
    print("assembly %.2f s, factorization %.2f s in all (as the log times them)" % (
        seconds["assemble"], seconds["factorize"]))
    for line in lines:
        if line.startswith("coarse start:"):
            print("not in the tables (the coarse level logs no iterations): " + line.strip())
    return 0


def summarize(steps, show_steps):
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
        if s["taken"]:
            stages.setdefault(s["step_mu"], []).append(s)
    print("| mu | iterations | factorizations | exact | projected | convexified | cut | cut below 0.1 | largest shift |")
    print("|---:|---:|---:|---:|---:|---:|---:|---:|---:|")
    for mu, rows in stages.items():
        kinds = collections.Counter(r["matrix"] for r in rows)
        print("| %.1e | %d | %d | %d | %d | %d | %d | %d | %.1e |" % (
            mu, len(rows), sum(r["factorizations"] for r in rows), kinds["exact"], kinds["projected"],
            kinds["convexified"], sum(r["alpha"] < 1 for r in rows), sum(r["alpha"] < 0.1 for r in rows),
            max(r["shift"] for r in rows)))
    print()
    print("%d iterations, %d factorizations" % (sum(s["taken"] for s in steps), sum(s["factorizations"] for s in steps)))
    print()


if __name__ == "__main__":
    sys.exit(main())
