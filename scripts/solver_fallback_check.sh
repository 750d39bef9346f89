#!/usr/bin/env bash
# The Newton solver with and without its projected barrier fallback at the index settings
# (3,000-vertex simplifications, quality 2, log charge, --repair) on every 16th McGill model of
# labels.tsv (b1, b17, ..., b241): one row per model and variant (iterations, factorizations,
# converged, solve seconds, final energy), then the sums. The two variants run side by side (one
# process each), so compare iterations and factorizations; the seconds share the machine.
# Usage: scripts/solver_fallback_check.sh [--every N] [--out DIR (default build/solver-fallback-check)]
# UNFOLD_BIN overrides the executable (default build/unfold).
set -euo pipefail
cd "$(dirname "$0")/.."
every=16
out=build/solver-fallback-check
while [ $# -gt 0 ]; do
  case $1 in
    --every) every=$2; shift 2 ;;
    --out) out=$2; shift 2 ;;
    *) echo "usage: $0 [--every N] [--out DIR]" >&2; exit 2 ;;
  esac
done
data=../shared/data/mcgill_articulated
if [ ! -f "$data/labels.tsv" ]; then
  echo "$0: $data absent: nothing to measure" >&2
  exit 0
fi
bin=${UNFOLD_BIN:-build/unfold}
mkdir -p "$out"
# Lines 2, 2 + e, 2 + 2e, ... (b1, b17, ... for the default 16; e = 1: every model; the former
# test NR % e == 2 selected nothing for e <= 2).
models=$(awk -v e="$every" '(NR - 2 + e) % e == 0 { sub(/\.obj$/, "", $1); print $1 }' "$data/labels.tsv")
for m in $models; do
  [ -f "$out/$m.off" ] || "$bin" -q simplify "$data/$m.obj.xz" --vertices 3000 -o "$out/$m.off"
done

run_variant() {  # NAME FLAGS...
  local name=$1
  shift
  for m in $models; do
    rm -f "$out/$m-$name.json"  # an earlier run's report must not stand in for a failed solve
    "$bin" -q pose "$out/$m.off" -o "$out/$m-$name.off" --repair --report "$out/$m-$name.json" "$@" ||
      [ $? -eq 4 ] || echo "$0: $m ($name) failed" >&2  # 4: not converged (the row says so)
  done
}
run_variant projected &
run_variant shift --no-projected-fallback &
wait

python3 - "$out" $models <<'PY'
import json, sys
out, models = sys.argv[1], sys.argv[2:]
print("| model | variant | iterations | factorizations | converged | solve seconds | final energy |")
print("|---|---|---:|---:|---|---:|---:|")
variants = ("projected", "shift")
reports = {}
for m in models:
    for v in variants:
        try:
            r = reports[m, v] = json.load(open(f"{out}/{m}-{v}.json"))
        except FileNotFoundError:
            print(f"| {m} | {v} | failed | | | | |")
            continue
        print(f"| {m} | {v} | {r['iterations']} | {r['factorizations']} | {'yes' if r['converged'] else '**no**'} "
              f"| {r['seconds']['solve']:.1f} | {r['energy']['final']:.12f} |")
# The sums compare like with like: only models that both variants solved.
both = [m for m in models if all((m, v) in reports for v in variants)]
failed = {v: sum((m, v) not in reports for m in models) for v in variants}
for v in variants:
    rs = [reports[m, v] for m in both]
    print(f"{v}: {sum(r['iterations'] for r in rs)} iterations, {sum(r['factorizations'] for r in rs)} factorizations, "
          f"{sum(bool(r['converged']) for r in rs)} of {len(both)} converged, {sum(r['seconds']['solve'] for r in rs):.1f} s"
          f" (over the {len(both)} of {len(models)} models both variants solved; {failed[v]} failed)")
sys.exit(1 if any(failed.values()) else 0)
PY
