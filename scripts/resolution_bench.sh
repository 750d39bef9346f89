#!/usr/bin/env bash
# Resolution robustness (issue 12, Fig. 13): 5 benchmark shapes unfolded at input resolution and
# simplified to about 1.3K tets; distance between the two canonical poses, ours beside LS-MDS.
# Usage: scripts/resolution_bench.sh [--coarse-vertices N]
set -euo pipefail
cd "$(dirname "$0")/.."
data=../shared/data
[ -d "$data/scape" ] && [ -d "$data/watertight" ] && [ -d "$data/mcgill_articulated" ] ||
  { echo "skip: $data not found"; exit 0; }
OPENBLAS_NUM_THREADS=1 "${RESOLUTION_BENCH:-build/resolution_bench}" "$data/scape/mesh000.off.xz" "$data/mcgill_articulated/b60.obj.xz" \
  "$data/mcgill_articulated/b80.obj.xz" "$data/watertight/381.off.xz" "$data/watertight/281.off.xz" "$@"
