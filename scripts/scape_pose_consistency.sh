#!/usr/bin/env bash
# Pose consistency (Sec. 4.2): canonical poses of SCAPE mesh000..mesh009 (or the poses given as
# NNN arguments), per pair the aligned RMS distance / sqrt(area) of the original poses and of
# their canonical poses, and the means. Canonical poses are cached in build/scape-poses-v4/ (ours)
# or build/scape-poses-METHOD/ (with extra pose options: build/scape-poses-rREVISION-OPTIONS/ or
# build/scape-poses-METHOD-OPTIONS/) and computed only when missing (scripts/lib/canonical_poses.sh).
# Usage: scripts/scape_pose_consistency.sh [--jobs J] [--method unfold|cmds|lsmds|lmds] [NNN ...]
#                                          [-- extra unfold pose options]
set -euo pipefail
cd "$(dirname "$0")/.."
source scripts/lib/canonical_poses.sh
data=../shared/data/scape
[ -d "$data" ] || { echo "skip: $data not found"; exit 0; }
jobs=2
method=unfold
poses=()
POSE_OPTIONS=()
while [ $# -gt 0 ]; do
  case "$1" in
    --jobs) jobs=$2; shift 2 ;;
    --method) method=$2; shift 2 ;;
    --) shift; POSE_OPTIONS=("$@"); break ;;
    *) poses+=("$1"); shift ;;
  esac
done
[ ${#poses[@]} -gt 0 ] || poses=(000 001 002 003 004 005 006 007 008 009)
# Extra pose options get their own cache, e.g. build/scape-poses-r3-solver-newton-charge-log.
out=$(canonical_poses_dir "$method")
orig=(); canon=()
for p in "${poses[@]}"; do orig+=("$data/mesh$p.off.xz"); canon+=("$out/mesh$p.off"); done
make_canonical_poses "$method" "$jobs" "$out" "${orig[@]}"
echo "method: $method"
# MDS forms are defined only up to a reflection (mds_canonical_form.hpp): compare them so. Ours
# deform the input continuously, so they keep its handedness and align by proper motions only.
reflections=()
[ "$method" = unfold ] || reflections=(--allow-reflections)
build/pose_consistency "${reflections[@]}" --original "${orig[@]}" --canonical "${canon[@]}"
