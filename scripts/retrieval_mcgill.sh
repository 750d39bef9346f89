#!/usr/bin/env bash
# Table IV: retrieval on the McGill articulated set with CM-BOF, for our canonical pose and the
# MDS baselines, beside the paper's numbers. Indexes ../shared/data/mcgill_articulated once per
# method into build/retrieval/mcgill-METHOD.db (resumable: a re-run skips what is indexed), then
# runs `unfold benchmark` on each. Usage: scripts/retrieval_mcgill.sh [--jobs N] [--methods "unfold lsmds cmds"]
# [--match cmbof|corr] [--word-weights idf|none (CM-BOF's view distance; none: Lian et al.'s, into
#  build/retrieval/mcgill-DB-cmbof-unweighted)] [--charge log (our method with the log charge term: build/retrieval/mcgill-unfold-log.db)
#  | --charge defaults (our method with today's defaults: ...-unfold-defaults.db; linear and log are the
#  options the README's older tables were measured with, scripts/lib/retrieval.sh)]
# [--region-charge W (our method with the region charge and the Newton solver: ...-regionW.db)]
# [--alpha A (our method with edge-spring weight A instead of 5000: ...-alphaA.db)]
# [--shared-neighbours K (rankings re-ranked by K shared nearest neighbours, `unfold benchmark
#  --shared-neighbours K`, into ...-cmbof-snnK; the paper ranks by the matcher alone)].
# Method input indexes the input poses themselves (no canonical form: what CM-BOF alone does).
# Method hks is the descriptor-only baseline of the paper's Fig. 11 (heat kernel signatures in a bag of
# features, build/hks_retrieval, no canonical pose and no matcher: its row is the same for either --match).
# UNFOLD_BIN overrides the executable (default build/unfold).
set -euo pipefail
cd "$(dirname "$0")/.."
jobs=2
methods="unfold lsmds cmds"
match=cmbof
charge=linear
region=0
alpha=
shared=0
weights=idf
while [ $# -gt 0 ]; do
  case $1 in
    --jobs) jobs=$2; shift 2 ;;
    --methods) methods=$2; shift 2 ;;
    --match) match=$2; shift 2 ;;
    --word-weights) weights=$2; shift 2 ;;
    --charge) charge=$2; shift 2 ;;
    --region-charge) region=$2; shift 2 ;;
    --alpha) alpha=$2; shift 2 ;;
    --shared-neighbours) shared=$2; shift 2 ;;
    *) echo "usage: $0 [--jobs N] [--methods LIST] [--match cmbof|corr] [--word-weights idf|none] [--charge log|defaults] [--region-charge W] [--alpha A] [--shared-neighbours K]" >&2; exit 2 ;;
  esac
done
source scripts/lib/retrieval.sh
check_unfold_charge "$0" "$charge"
if [ -n "$alpha" ] && [ "$charge" = log ]; then
  echo "$0: --alpha with --charge log: that charge's recorded options fix alpha (scripts/lib/retrieval.sh)" >&2; exit 2
fi
mcgill_setup
# db: the database stem of a method (our method with the log charge or a region charge has its own).
db() {
  local stem=$1
  if [ "$1" = unfold ]; then
    stem=$(unfold_db_stem "$charge")
    [ "$region" = 0 ] || stem=$stem-region$region
    [ -z "$alpha" ] || stem=$stem-alpha$alpha
  fi
  echo "$stem"
}
for m in $methods; do
  if [ "$m" = hks ]; then
    # Run every time (a few minutes): an earlier folder may hold another build's or other
    # options' numbers. One folder for either --match, which HKS does not use.
    build/hks_retrieval --labels "$data/labels.tsv" --out "$out/mcgill-hks" "${files[@]}" > /dev/null
    [ "$shared" = 0 ] || echo "$0: HKS has no matcher to re-rank; its row is not re-ranked" >&2
    continue
  fi
  extra=(); [ "$m" = unfold ] && read -r -a extra <<< "$(recorded_unfold_options "$charge")"
  [ "$m" = unfold ] && [ "$region" != 0 ] && extra+=(--solver newton --region-charge "$region")
  [ "$m" = unfold ] && [ -n "$alpha" ] && extra+=(--alpha "$alpha")
  "$bin" index -q "${files[@]}" --db "$out/mcgill-$(db "$m").db" --labels "$data/labels.tsv" --method "$m" \
    --jobs "$jobs" --report "$out/mcgill-$(db "$m")-index.json" "${extra[@]}" \
    || [ $? -eq 3 ]  # 3: some shapes failed; they are recorded, and the table counts them
  mapfile -t mo < <(match_options "$match" "$weights" "$shared")
  "$bin" benchmark -q --db "$out/mcgill-$(db "$m").db" "${mo[@]}" --out "$out/mcgill-$(db "$m")-$(bench_folder "$match" "$weights" "$shared")" \
    --name "$m" --json > /dev/null
done

paper() {  # NN 1-tier 2-tier of Table IV (CM-BOF only: the paper has no McGill table for Eq. 10)
  [ "$match" = cmbof ] || { echo "- - -"; return; }
  case $1 in
    unfold) echo "99.7 92.1 98.6" ;; lsmds) echo "98.1 80.9 86.9" ;; cmds) echo "95.2 75.1 80.9" ;; *) echo "- - -" ;;
  esac
}
name() { case $1 in unfold) if [ -n "$alpha" ]; then echo "Ours ($charge, alpha $alpha)"; elif [ "$region" != 0 ]; then echo "Ours ($charge, region $region)"; else unfold_row_name "$charge"; fi ;; lsmds) echo "Least-squares MDS" ;; input) echo "Input pose (none)" ;; cmds) echo "Classical MDS" ;; hks) echo "HKS BoF (no pose)" ;; *) echo "$1" ;; esac; }
echo "Table IV (McGill, $(bench_folder "$match" "$weights" "$shared")): ours vs paper"
printf '| %-26s | %6s | %6s | %6s | %6s | %6s | %6s | %8s | %8s | %8s | %6s |\n' method models NN 1-tier 2-tier E DCG "paper NN" "paper 1t" "paper 2t" failed
printf '|%s|\n' "----------------------------|--------|--------|--------|--------|--------|--------|----------|----------|----------|--------"
for m in $methods; do
  read -r pnn pft pst <<< "$(paper "$m")"
  folder=$(bench_folder "$match" "$weights" "$shared"); suffix=$(shared_row_suffix "$shared")
  dir=$out/mcgill-$(db "$m")-$folder
  [ "$m" = hks ] && { dir=$out/mcgill-hks; suffix=; }
  python3 - "$dir/metrics.json" "$out/mcgill-$(db "$m")-index.json" "$(name "$m")$suffix" "$pnn" "$pft" "$pst" <<'PY'
import json, os, sys
m = json.load(open(sys.argv[1])); idx = json.load(open(sys.argv[2])) if os.path.exists(sys.argv[2]) else {}
failed = m.get("failed_left_out", idx.get("failed", 0))
print("| %-26s | %6d | %6.1f | %6.1f | %6.1f | %6.1f | %6.1f | %8s | %8s | %8s | %6d |" % (
    sys.argv[3], m["models"], m["NN"], m["FT"], m["ST"], m["E"], m["DCG"], sys.argv[4], sys.argv[5], sys.argv[6], failed))
PY
done
