#!/usr/bin/env bash
# Unfolds SCAPE mesh000..mesh009 (or the poses given as NNN arguments) and prints the pose
# consistency table: per pair the aligned RMS distance / sqrt(area) of the original poses and
# of their canonical poses, and the means. Outputs go to build/scape-poses/.
# Usage: scripts/scape_pose_consistency.sh [--jobs J] [NNN ...] [-- extra unfold pose options]
set -euo pipefail
cd "$(dirname "$0")/.."
data=../shared/data/scape
[ -d "$data" ] || { echo "skip: $data not found"; exit 0; }
jobs=2
poses=()
extra=()
while [ $# -gt 0 ]; do
  case "$1" in
    --jobs) jobs=$2; shift 2 ;;
    --) shift; extra=("$@"); break ;;
    *) poses+=("$1"); shift ;;
  esac
done
[ ${#poses[@]} -gt 0 ] || poses=(000 001 002 003 004 005 006 007 008 009)
out=build/scape-poses
mkdir -p "$out"
export out data
printf '%s\n' "${poses[@]}" | xargs -P "$jobs" -I{} sh -c \
  'build/unfold pose -q "$data/mesh{}.off.xz" -o "$out/mesh{}.off" --report "$out/mesh{}.json" '"${extra[*]:-}"' || echo "mesh{} failed" >&2'
orig=(); canon=()
for p in "${poses[@]}"; do orig+=("$data/mesh$p.off.xz"); canon+=("$out/mesh$p.off"); done
build/pose_consistency --original "${orig[@]}" --canonical "${canon[@]}"
