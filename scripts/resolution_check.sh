#!/usr/bin/env bash
# Resolution independence of alpha: unfolds the built-in example shape (same pose) at a coarse
# and a fine resolution and prints tets and stretch for each. Outputs in build/resolution/
# (with extra options: build/resolution-OPTIONS/).
# Usage: scripts/resolution_check.sh [COARSE_VERTICES FINE_VERTICES [POSE]] [-- extra unfold example options]
set -euo pipefail
cd "$(dirname "$0")/.."
source scripts/lib/canonical_poses.sh
positional=()
extra=()
while [ $# -gt 0 ]; do
  case "$1" in
    --) shift; extra=("$@"); break ;;
    *) positional+=("$1"); shift ;;
  esac
done
coarse=${positional[0]:-800}
fine=${positional[1]:-7000}
pose=${positional[2]:-3}
out=build/resolution
if [ ${#extra[@]} -gt 0 ]; then
  out="$out$(options_suffix "${extra[@]}")"
fi
mkdir -p "$out"
for n in "$coarse" "$fine"; do
  build/unfold example -q -o "$out/v$n" --vertices "$n" --pose "$pose" "${extra[@]}" > /dev/null ||
    [ $? -eq 4 ]  # 4: not converged, which the table below says
done
printf '%-10s %10s %8s %12s %10s\n' vertices tets converged stretch_% solve_s
for n in "$coarse" "$fine"; do
  build/report_table "$out/v$n/report.json" | tail -1 |
    awk -F'|' -v n="$n" '{gsub(/ /,"",$3); gsub(/ /,"",$8); gsub(/ /,"",$13); gsub(/ /,"",$6); printf "%-10s %10s %8s %12s %10s\n", n, $3, $8, $13, $6}'
done
