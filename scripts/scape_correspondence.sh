#!/usr/bin/env bash
# Correspondence distortion D (Eq. 9, Sec. 4.2.2) over 20 random SCAPE pose pairs (fixed seed),
# beside the paper's 0.178: canonical poses are aligned (PCA + ICP), matched by closest points,
# and D is measured with geodesics on the original target pose. Canonical poses are cached in
# build/scape-poses-v4/ (ours), build/scape-poses-METHOD/ or, with extra pose options,
# build/scape-poses-rREVISION-OPTIONS/ (ours, REVISION the solver's) or build/scape-poses-METHOD-OPTIONS/,
# and computed only when missing (scripts/lib/canonical_poses.sh).
# Usage: scripts/scape_correspondence.sh [--jobs J] [--method unfold|cmds|lsmds|lmds] [--seed S]
#                                        [-- extra unfold pose options]
set -euo pipefail
cd "$(dirname "$0")/.."
source scripts/lib/canonical_poses.sh
data=../shared/data/scape
[ -d "$data" ] || { echo "skip: $data not found"; exit 0; }
jobs=2
method=unfold
seed=2013
POSE_OPTIONS=()
while [ $# -gt 0 ]; do
  case "$1" in
    --jobs) jobs=$2; shift 2 ;;
    --method) method=$2; shift 2 ;;
    --seed) seed=$2; shift 2 ;;
    --) shift; POSE_OPTIONS=("$@"); break ;;
    *) echo "usage: $0 [--jobs J] [--method M] [--seed S] [-- pose options]" >&2; exit 2 ;;
  esac
done
out=$(canonical_poses_dir "$method")
inputs=()
for p in $(build/scape_correspondence --list --seed "$seed" | tr ' ' '\n' | sort -u); do
  inputs+=("$data/mesh$p.off.xz")
done
make_canonical_poses "$method" "$jobs" "$out" "${inputs[@]}"
# MDS forms are defined only up to a reflection: their alignment may mirror (ours may not).
reflections=()
[ "$method" = unfold ] || reflections=(--allow-reflections)
build/scape_correspondence "${reflections[@]}" --data "$data" --canonical "$out" --seed "$seed" --label "$method"
