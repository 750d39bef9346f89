#!/usr/bin/env python3
"""First tier per class of `unfold benchmark` outputs, side by side.

Usage: scripts/per_class_tiers.py [--intruders] [--nn-errors] [--worst-queries K] [--merge A=B,C=D] DIR_A [DIR_B ...]
Each DIR is an `unfold benchmark --out` folder (models.tsv, distances.matrix: N x N little-endian
float32). Prints one row per class (sorted by the first folder's value) with the first tier in
percent (the query itself excluded, as the benchmark does) for every folder, and the change from
the first folder to the last. --intruders: then, per class of the last folder, the other classes
that fill its queries' first-tier slots (how many slots each, the largest four). --nn-errors:
then, for the last folder, the queries whose nearest neighbour is of another class, counted per
(query class, neighbour class) pair. --worst-queries K: then, for the last folder, the K queries
with the lowest first tier, with the classes that fill their first-tier slots. --merge A=B,...: class A is counted as class B everywhere
(e.g. the same kind of shape under two folders' names), and the overall NN, first and second tier
(per query, averaged, the query excluded, as `unfold benchmark` does) are printed per folder.
"""
import collections
import os
import struct
import sys


MERGE = {}  # class -> the class it is counted as (--merge)


def read_benchmark(folder):
    """The class of every model (matrix order, after --merge) and the N x N distances, row-major."""
    classes, d, _ = read_benchmark_with_names(folder)
    return classes, d


def read_benchmark_with_names(folder):
    """read_benchmark and the file name of every model (models.tsv's second column)."""
    with open(folder + "/models.tsv") as f:
        rows = [line.rstrip("\n").split("\t") for line in f][1:]
    classes = [MERGE.get(r[2], r[2]) for r in rows]
    n = len(classes)
    with open(folder + "/distances.matrix", "rb") as f:
        raw = f.read()
    if len(raw) != 4 * n * n:
        raise SystemExit("%s/distances.matrix: %d bytes, not 4 x %d^2 for the %d models of models.tsv" % (
            folder, len(raw), n, n))
    d = struct.unpack("<%df" % (n * n), raw)
    return classes, d, [r[1] for r in rows]


def worst_queries(folder, count):
    """The `count` queries of lowest first tier: (first tier %, file, class, Counter of intruders)."""
    classes, d, names = read_benchmark_with_names(folder)
    n = len(classes)
    rows = []
    for i in range(n):
        k = classes.count(classes[i]) - 1
        if k == 0 or not classes[i]:
            continue
        ranked = ranking(d, n, i)[:k]
        others = collections.Counter(classes[j] for j in ranked if classes[j] != classes[i])
        rows.append((100.0 * (k - sum(others.values())) / k, names[i], classes[i], others))
    return sorted(rows, key=lambda r: r[0])[:count]


def ranking(d, n, i):
    """The other models in order of distance from model i (ties by index)."""
    return [j for _, j in sorted((d[i * n + j], j) for j in range(n) if j != i)]


def nearest_neighbour_errors(folder):
    classes, d = read_benchmark(folder)
    n = len(classes)
    errors = collections.Counter()
    for i in range(n):
        if not classes[i] or classes.count(classes[i]) < 2:  # not a query, as in overall_tiers
            continue
        nearest = min((d[i * n + j], j) for j in range(n) if j != i)[1]
        if classes[nearest] != classes[i]:
            errors[(classes[i], classes[nearest])] += 1
    return errors


def overall_tiers(folder):
    """NN, first tier and second tier in percent, averaged over the queries of classes of >= 2."""
    classes, d = read_benchmark(folder)
    n = len(classes)
    nn = ft = st = queries = 0
    for i in range(n):
        k = classes.count(classes[i]) - 1
        if k == 0 or not classes[i]:  # unlabelled shapes are never queries (nor relevant)
            continue
        ranked = ranking(d, n, i)
        relevant = [classes[j] == classes[i] for j in ranked]
        nn += relevant[0]
        ft += sum(relevant[:k]) / k
        st += sum(relevant[:2 * k]) / k
        queries += 1
    if queries == 0:
        raise SystemExit("%s: no query (no labelled class of 2 or more models)" % folder)
    return 100.0 * nn / queries, 100.0 * ft / queries, 100.0 * st / queries


def first_tier_per_class(folder, intruders=None):
    classes, d = read_benchmark(folder)
    n = len(classes)
    tiers = {}
    for i in range(n):
        k = classes.count(classes[i]) - 1
        if k == 0 or not classes[i]:  # unlabelled shapes are never queries
            continue
        first = ranking(d, n, i)[:k]
        hits = sum(1 for j in first if classes[j] == classes[i])
        if intruders is not None:
            intruders.setdefault(classes[i], collections.Counter()).update(
                classes[j] for j in first if classes[j] != classes[i])
        tiers.setdefault(classes[i], []).append(hits / k)
    return {c: 100.0 * sum(v) / len(v) for c, v in tiers.items()}


def main():
    args = sys.argv[1:]
    if "-h" in args or "--help" in args:
        print(__doc__.strip())
        return
    show_intruders = "--intruders" in args
    show_nn_errors = "--nn-errors" in args
    if "--merge" in args:
        at = args.index("--merge")
        if at + 1 >= len(args) or "=" not in args[at + 1]:
            sys.exit("per_class_tiers.py: error: --merge needs A=B[,C=D...]")
        for pair in args[at + 1].split(","):
            parts = pair.split("=")
            if len(parts) != 2 or not all(parts):
                sys.exit("per_class_tiers.py: error: --merge needs A=B[,C=D...], got '%s'" % pair)
            MERGE[parts[0]] = parts[1]
        del args[at:at + 2]
    worst = 0
    if "--worst-queries" in args:
        at = args.index("--worst-queries")
        if at + 1 >= len(args) or not args[at + 1].isdigit():
            sys.exit("per_class_tiers.py: error: --worst-queries needs a count")
        worst = int(args[at + 1])
        del args[at:at + 2]
    folders = [a for a in args if a not in ("--intruders", "--nn-errors")]
    if not folders:
        sys.exit(__doc__)
    for folder in folders:
        if folder.startswith("-"):
            sys.exit("per_class_tiers.py: error: unknown option %s (--help lists them)" % folder)
        for name in ("models.tsv", "distances.matrix"):
            if not os.path.isfile(os.path.join(folder, name)):
                sys.exit("per_class_tiers.py: error: %s: no %s (not an `unfold benchmark --out` folder)" % (folder, name))
    intruders = {}
    tables = [first_tier_per_class(folder, intruders if i == len(folders) - 1 else None)
              for i, folder in enumerate(folders)]
    print("%-12s" % "class" + "".join(" %8s" % ("run %d" % (i + 1)) for i in range(len(tables))) +
          ("   change" if len(tables) > 1 else ""))
    for c in sorted(tables[0], key=lambda c: -tables[0][c]):
        row = "%-12s" % c + "".join(" %8.1f" % t.get(c, float("nan")) for t in tables)
        if len(tables) > 1:
            row += " %+8.1f" % (tables[-1].get(c, float("nan")) - tables[0][c])
        print(row)
    if show_intruders:
        print("first-tier slots taken by other classes (%s):" % folders[-1])
        for c in sorted(tables[-1], key=lambda c: -tables[-1][c]):
            print("%-12s %s" % (c, ", ".join("%s %d" % kv for kv in intruders[c].most_common(4))))
    if MERGE:
        for folder in folders:
            print("overall with %s (%s): NN %.1f  FT %.1f  ST %.1f" % (
                ", ".join("%s=%s" % kv for kv in MERGE.items()), folder, *overall_tiers(folder)))
    if show_nn_errors:
        errors = nearest_neighbour_errors(folders[-1])
        print("nearest neighbour of another class (%s): %d queries" % (folders[-1], sum(errors.values())))
        for (query, neighbour), count in errors.most_common():
            print("%-12s -> %-12s %d" % (query, neighbour, count))
    if worst:
        print("the %d queries of lowest first tier (%s):" % (worst, folders[-1]))
        for tier, name, c, others in worst_queries(folders[-1], worst):
            print("%5.1f  %-40s %-12s %s" % (tier, name, c, ", ".join("%s %d" % kv for kv in others.most_common(4))))


if __name__ == "__main__":
    main()
