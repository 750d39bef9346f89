#!/usr/bin/env bash
# Topological noise (Sec. 4.3): McGill retrieval with CM-BOF when every model gets K = 10 virtual
# edges between random vertex pairs (springs for our unfolding, geodesic shortcuts for LS-MDS),
# beside K = 0 (the databases of scripts/retrieval_mcgill.sh, indexed here if missing).
# Usage: scripts/retrieval_noise.sh [--jobs N] [--edges K] [--methods "unfold lsmds"] [--simplify V]
# --simplify V is passed to `unfold index` (default: its own, 3000 vertices); V = 0 poses the full
# resolution models into mcgill-M-full*.db (how the LS-MDS rows are measured: MDS on heat geodesics of
# edge-collapsed meshes is unreliable, see README).
set -euo pipefail
cd "$(dirname "$0")/.."
jobs=2
edges=10
methods="unfold lsmds"
simplify=()
suffix=
while [ $# -gt 0 ]; do
  case $1 in
    --jobs) jobs=$2; shift 2 ;;
    --edges) edges=$2; shift 2 ;;
    --methods) methods=$2; shift 2 ;;
    --simplify) simplify=(--simplify "$2"); [ "$2" = 0 ] && suffix=-full || suffix=-s$2; shift 2 ;;
    *) echo "usage: $0 [--jobs N] [--edges K] [--methods LIST] [--simplify V]" >&2; exit 2 ;;
  esac
done
source scripts/lib/retrieval.sh
mcgill_setup
for m in $methods; do
  for k in 0 "$edges"; do
    if [ "$k" = 0 ]; then db=$out/mcgill-$m$suffix.db; noise=(); else db=$out/mcgill-$m$suffix-noise$k.db; noise=(--virtual-edges "$k"); fi
    extra=(); [ "$m" = unfold ] && read -r -a extra <<< "$(recorded_unfold_options linear)"
    "$bin" index -q "${files[@]}" --db "$db" --labels "$data/labels.tsv" --method "$m" --jobs "$jobs" \
      "${simplify[@]}" "${noise[@]}" "${extra[@]}" || [ $? -eq 3 ]  # 3: some shapes failed (recorded)
    "$bin" benchmark -q --db "$db" --match cmbof --out "${db%.db}-cmbof" --name "$m K=$k" --json > /dev/null
  done
done
echo "Topological noise on McGill (CM-BOF${suffix:+, ${simplify[*]}}): K = 0 vs K = $edges virtual edges per model"
printf '| %-18s | %3s | %6s | %6s | %6s | %14s |\n' method K NN 1-tier 2-tier "1-tier change"
printf '|%s|\n' "--------------------|-----|--------|--------|--------|----------------"
for m in $methods; do
  python3 - "$out/mcgill-$m$suffix-cmbof/metrics.json" "$out/mcgill-$m$suffix-noise$edges-cmbof/metrics.json" "$m" "$edges" <<'PY'
import json, sys
a = json.load(open(sys.argv[1])); b = json.load(open(sys.argv[2]))
name = {"unfold": "Our method", "lsmds": "Least-squares MDS", "cmds": "Classical MDS"}.get(sys.argv[3], sys.argv[3])
print("| %-18s | %3d | %6.1f | %6.1f | %6.1f | %14s |" % (name, 0, a["NN"], a["FT"], a["ST"], ""))
print("| %-18s | %3s | %6.1f | %6.1f | %6.1f | %+14.1f |" % (name, sys.argv[4], b["NN"], b["FT"], b["ST"], b["FT"] - a["FT"]))
PY
done
