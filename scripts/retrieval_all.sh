#!/usr/bin/env bash
# Tables II and III: retrieval on the whole database (Watertight 9 classes + McGill + SCAPE = 506
# models here, 507 in the paper) with the correspondence cost (Eq. 10, Table II) and CM-BOF (Table
# III), for our canonical pose and the MDS baselines, beside the paper's numbers. Each folder is
# indexed into its own database under build/retrieval/ (the McGill ones are shared with
# scripts/retrieval_mcgill.sh), then `unfold merge` combines them (training one vocabulary on all)
# and `unfold benchmark` runs both matchers. Resumable. SCAPE's 71 poses are one class, "scape".
# Usage: scripts/retrieval_all.sh [--jobs N] [--methods "unfold lsmds cmds"] [--matchers "corr cmbof"]
#                                [--retry-failed]   (index again shapes stored as failed, after a fix)
#                                [--charge log]     (our method with the log charge: databases *-unfold-log.db)
#                                [--charge defaults] (our method with today's defaults: *-unfold-defaults.db)
#                                [--word-weights none] (CM-BOF's view distance of Lian et al.; the default,
#                                 idf, weighs words by the database's inverse view frequency)
#                                [--shared-neighbours K] (rankings re-ranked by K shared nearest neighbours,
#                                 into build/retrieval/all-DB-MATCH-snnK; the paper ranks by the matcher alone)
set -euo pipefail
cd "$(dirname "$0")/.."
source scripts/lib/retrieval.sh
jobs=2
methods="unfold lsmds cmds"
matchers="corr cmbof"
retry=()
charge=linear
weights=idf
shared=0
while [ $# -gt 0 ]; do
  case $1 in
    --jobs) jobs=$2; shift 2 ;;
    --methods) methods=$2; shift 2 ;;
    --matchers) matchers=$2; shift 2 ;;
    --retry-failed) retry=(--retry-failed); shift ;;
    --charge) charge=$2; shift 2 ;;
    --word-weights) weights=$2; shift 2 ;;
    --shared-neighbours) shared=$2; shift 2 ;;
    *) echo "usage: $0 [--jobs N] [--methods LIST] [--matchers LIST] [--retry-failed] [--charge log|defaults] [--word-weights idf|none] [--shared-neighbours K]" >&2; exit 2 ;;
  esac
done
check_unfold_charge "$0" "$charge"
# stem METHOD -> the database stem: our method with the log charge or the defaults has its own databases.
stem() { if [ "$1" = unfold ]; then unfold_db_stem "$charge"; else echo "$1"; fi; }
data=../shared/data
for d in watertight mcgill_articulated scape; do
  [ -d "$data/$d" ] || { echo "skip: $data/$d not found"; exit 0; }
done
bin=${UNFOLD_BIN:-build/unfold}
out=build/retrieval
mkdir -p "$out"
for f in "$data"/scape/*.off.xz; do n=$(basename "$f" .xz); printf '%s\tscape\n' "$n"; done > "$out/scape-labels.tsv"

index() {  # index NAME LABELS METHOD FILES...
  local name=$1 labels=$2 m=$3 extra=()
  shift 3
  [ "$m" = unfold ] && read -r -a extra <<< "$(recorded_unfold_options "$charge")"
  "$bin" index -q "$@" --db "$out/$name-$(stem "$m").db" --labels "$labels" --method "$m" "${extra[@]}" --jobs "$jobs" \
    --no-vocabulary "${retry[@]}" --report "$out/$name-$(stem "$m")-index.json" \
    || [ $? -eq 3 ]  # 3: some shapes failed; they are recorded, and the table counts them
}
for m in $methods; do
  s=$(stem "$m")
  mapfile -t wt < <(ls "$data"/watertight/*.off.xz | sort -V)
  mapfile -t mc < <(ls "$data"/mcgill_articulated/*.obj.xz | sort -V)
  mapfile -t sc < <(ls "$data"/scape/*.off.xz | sort -V)
  index watertight "$data/watertight/labels.tsv" "$m" "${wt[@]}"
  index mcgill "$data/mcgill_articulated/labels.tsv" "$m" "${mc[@]}"
  index scape "$out/scape-labels.tsv" "$m" "${sc[@]}"
  rm -f "$out/all-$s.db" "$out/all-$s.db-wal" "$out/all-$s.db-shm"
  "$bin" merge -q "$out/watertight-$s.db" "$out/mcgill-$s.db" "$out/scape-$s.db" --db "$out/all-$s.db"
  for x in $matchers; do
    mapfile -t mo < <(match_options "$x" "$weights" "$shared")
    "$bin" benchmark -q --db "$out/all-$s.db" "${mo[@]}" \
      --out "$out/all-$s-$(bench_folder "$x" "$weights" "$shared")" --name "$m" --json > /dev/null
  done
done

paper() {  # METHOD MATCHER -> NN 1-tier 2-tier (Table II: corr, Table III: cmbof)
  case "$1 $2" in
    "unfold corr") echo "99.1 90.2 97.3" ;; "lsmds corr") echo "96.4 82.8 87.5" ;; "cmds corr") echo "91.4 75.8 79.9" ;;
    "unfold cmbof") echo "99.2 89.9 97.5" ;; "lsmds cmbof") echo "96.1 82.4 87.6" ;; "cmds cmbof") echo "91.2 75.1 79.7" ;;
    *) echo "- - -" ;;
  esac
}
name() { case $1 in unfold) unfold_row_name "$charge" ;; lsmds) echo "Least-squares MDS" ;; cmds) echo "Classical MDS" ;; *) echo "$1" ;; esac; }
for x in $matchers; do
  [ "$x" = corr ] && t="Table II (506 models, correspondence cost Eq. 10)" || t="Table III (506 models, CM-BOF)"
  echo "$t: ours vs paper"
  printf '| %-26s | %6s | %6s | %6s | %6s | %6s | %6s | %8s | %8s | %8s |\n' method models NN 1-tier 2-tier E DCG "paper NN" "paper 1t" "paper 2t"
  printf '|%s|\n' "----------------------------|--------|--------|--------|--------|--------|--------|----------|----------|----------"
  for m in $methods; do
    read -r pnn pft pst <<< "$(paper "$m" "$x")"
    python3 - "$out/all-$(stem "$m")-$(bench_folder "$x" "$weights" "$shared")/metrics.json" "$(name "$m")$(shared_row_suffix "$shared")" "$pnn" "$pft" "$pst" <<'PY'
import json, sys
m = json.load(open(sys.argv[1]))
print("| %-26s | %6d | %6.1f | %6.1f | %6.1f | %6.1f | %6.1f | %8s | %8s | %8s |" % (
    sys.argv[2], m["models"], m["NN"], m["FT"], m["ST"], m["E"], m["DCG"], sys.argv[3], sys.argv[4], sys.argv[5]))
PY
  done
done
