#!/usr/bin/env bash
# What the region charge changes: McGill b62 (hand, curled fingers) and b96 (human, arms at the
# sides), simplified to 3000 vertices like the retrieval index, unfolded with the log charge alone
# and with --region-charge W (default 5), drawn side by side (input, without, with) into
# build/region-gallery/region_charge.png. Prints each solve's stretch and iterations.
# Usage: scripts/region_charge_gallery.sh [--weight W] [--alpha A]
# The README's gallery was measured before session 12: on TetGen -pY meshes (--quality 0) and at
# alpha 5000 of the log charge's former calibration, which is alpha 10000 now.
set -euo pipefail
cd "$(dirname "$0")/.."
weight=5
alpha=10000
while [ $# -gt 0 ]; do
  case $1 in
    --weight) weight=$2; shift 2 ;;
    --alpha) alpha=$2; shift 2 ;;
    *) echo "usage: $0 [--weight W] [--alpha A]" >&2; exit 2 ;;
  esac
done
data=../shared/data/mcgill_articulated
[ -d "$data" ] || { echo "skip: $data not found"; exit 0; }
bin=${UNFOLD_BIN:-build/unfold}
out=build/region-gallery
mkdir -p "$out"
panels=()
printf '%-6s %-16s %9s %10s %9s\n' model charge stretch_% iterations converged
for m in b62 b96; do
  "$bin" simplify -q "$data/$m.obj.xz" -o "$out/$m.off" --vertices 3000
  panels+=("$out/$m.off")
  for w in 0 "$weight"; do
    "$bin" pose -q "$out/$m.off" -o "$out/$m-region$w.off" --solver newton --charge log --alpha "$alpha" --quality 0 \
      --region-charge "$w" --report "$out/$m-region$w.json" || [ $? -eq 4 ]  # 4: not converged (the report says so)
    panels+=("$out/$m-region$w.off")
    python3 - "$out/$m-region$w.json" "$m" "$w" <<'PY'
import json, sys
r = json.load(open(sys.argv[1]))
label = "log" if sys.argv[3] in ("0", "0.0") else "log + region " + sys.argv[3]
print("%-6s %-16s %9.1f %10d %9s" % (sys.argv[2], label, r["stretch_percent"], r["iterations"], "yes" if r["converged"] else "NO"))
PY
  done
done
"$bin" render -q "${panels[@]}" -o "$out/region_charge.png" --width 2400 --height 450
echo "$out/region_charge.png"
