#!/usr/bin/env bash
# Retrieval of one database re-ranked by K shared nearest neighbours (`unfold benchmark
# --shared-neighbours K --shared-weight W`) for several K and W: one table row each, K = 0 being the
# matcher's own ranking. Usage: scripts/shared_neighbours_sweep.sh DB [--ks "0 5 10 15 20"]
# [--weights "0.5"] [--match cmbof|corr] [--word-weights idf|none]. Outputs go to build/snn-sweep/.
# UNFOLD_BIN overrides the executable (default build/unfold).
set -euo pipefail
[ $# -ge 1 ] || { echo "usage: $0 DB [--ks LIST] [--weights LIST] [--match cmbof|corr] [--word-weights idf|none]" >&2; exit 2; }
db=$1; shift
[ -f "$db" ] || { echo "$0: $db: no such database" >&2; exit 2; }
db=$(realpath "$db")
cd "$(dirname "$0")/.."
source scripts/lib/retrieval.sh
ks="0 5 10 15 20"
weights="0.5"
match=cmbof
ww=idf
while [ $# -gt 0 ]; do
  case $1 in
    --ks) ks=$2; shift 2 ;;
    --weights) weights=$2; shift 2 ;;
    --match) match=$2; shift 2 ;;
    --word-weights) ww=$2; shift 2 ;;
    *) echo "$0: unknown option $1" >&2; exit 2 ;;
  esac
done
bin=${UNFOLD_BIN:-build/unfold}
out=build/snn-sweep/$(basename "$db" .db)-$match-$ww
mkdir -p "$out"
echo "$(realpath --relative-to=. "$db"), $match, word weights $ww"
printf '| %3s | %6s | %6s | %6s | %6s | %6s | %6s |\n' K weight NN 1-tier 2-tier E DCG
printf '|%s|\n' "-----|--------|--------|--------|--------|--------|--------"
for k in $ks; do
  for w in $weights; do
    [ "$k" = 0 ] && [ "$w" != "$(echo "$weights" | awk '{print $1}')" ] && continue  # K = 0 ignores the weight
    mapfile -t mo < <(match_options "$match" "$ww" "$k" "$w")
    "$bin" benchmark -q --db "$db" "${mo[@]}" --out "$out/k$k-w$w" --json > /dev/null
    python3 - "$out/k$k-w$w/metrics.json" "$k" "$w" <<'PY'
import json, sys
m = json.load(open(sys.argv[1]))
w = sys.argv[3] if sys.argv[2] != "0" else "-"
print("| %3s | %6s | %6.1f | %6.1f | %6.1f | %6.1f | %6.1f |" % (sys.argv[2], w, m["NN"], m["FT"], m["ST"], m["E"], m["DCG"]))
PY
  done
done
