#!/usr/bin/env bash
# Fig. 11 of the paper: precision-recall on McGill (CM-BOF) of our canonical pose, least-squares MDS
# and the HKS bag of features, from the benchmark folders that scripts/retrieval_mcgill.sh (and,
# for LS-MDS at full resolution, the README's command) left in build/retrieval/. Runs that are
# missing are left out of the picture with a note. Ours re-ranked by 10 shared neighbours
# (retrieval_mcgill.sh --shared-neighbours 10) is drawn beside ours when present. Writes build/figure11.png.
set -euo pipefail
cd "$(dirname "$0")/.."
runs=()
add() {  # NAME DIR [any]: a CM-BOF folder counts only if benchmarked with the idf word weights
  if [ ! -f "$2/precision_recall.csv" ]; then echo "figure11: no $2 (left out)" >&2; return; fi
  if [ "${3:-}" != any ] && ! grep -q '"word_weights": *"idf"' "$2/metrics.json"; then
    echo "figure11: $2 was benchmarked before the word weights (left out; run its script again)" >&2; return
  fi
  runs+=("$1=$2")
}
add "Ours" build/retrieval/mcgill-unfold-defaults-cmbof
add "Ours + shared-neighbour re-ranking (K 10)" build/retrieval/mcgill-unfold-defaults-cmbof-snn10
add "Ours (session 4, linear charge)" build/retrieval/mcgill-unfold-cmbof
add "LS-MDS" build/retrieval/mcgill-lsmds-full-cmbof
add "HKS BoF" build/retrieval/mcgill-hks any
[ ${#runs[@]} -gt 0 ] || { echo "figure11: no benchmark folders yet; run scripts/retrieval_mcgill.sh first" >&2; exit 1; }
build/pr_plot -o build/figure11.png "${runs[@]}"
echo "build/figure11.png: ${#runs[@]} curves"
