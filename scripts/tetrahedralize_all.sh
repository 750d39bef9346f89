#!/usr/bin/env bash
# Tetrahedralizes every benchmark mesh (scape/*.off.xz, watertight/*.off.xz,
# mcgill_articulated/*.obj.xz) with the CLI and prints one line per mesh
#   FILE  TETS  PATH  SECONDS
# then a summary: meshes per path (and failures), total and largest tetrahedralize seconds.
# Each mesh's report (.json) and log (.log) go to a temporary folder (or --out DIR), kept for
# inspection; the .mesh outputs are deleted as soon as they are written (large; the report has
# what the summary needs).
# Usage: scripts/tetrahedralize_all.sh [--bin build/unfold] [--data DIR] [--out DIR]
#                                      [--jobs J] [--match SUBSTRING] [-- extra tetrahedralize options]
set -euo pipefail
cd "$(dirname "$0")/.."
bin=build/unfold
data=../shared/data
out=
jobs=1
match=
extra=()
while [ $# -gt 0 ]; do
  case "$1" in
    --bin) bin=$2; shift 2 ;;
    --data) data=$2; shift 2 ;;
    --out) out=$2; shift 2 ;;
    --jobs) jobs=$2; shift 2 ;;
    --match) match=$2; shift 2 ;;
    --) shift; extra=("$@"); break ;;
    -h|--help) sed -n '2,8p' "$0"; exit 0 ;;
    *) echo "unknown argument: $1" >&2; exit 2 ;;
  esac
done
[ -x "$bin" ] || { echo "no CLI at $bin (build it first: scripts/build.sh)" >&2; exit 2; }
[ -d "$data" ] || { echo "skip: $data not found"; exit 0; }
[ -n "$out" ] || out=$(mktemp -d /tmp/tetrahedralize_all.XXXXXX)
mkdir -p "$out"

# Report fields "tets path seconds" on one line: jq when installed, else python3.
report_fields() {  # FILE
  if command -v jq > /dev/null; then
    jq -r '"\(.volume.tets) \(.volume.path) \(.seconds.tetrahedralize)"' "$1"
  else
    python3 -c 'import json,sys; d=json.load(open(sys.argv[1])); print(d["volume"]["tets"], d["volume"]["path"], d["seconds"]["tetrahedralize"])' "$1"
  fi
}

files=()
for f in "$data"/scape/*.off.xz "$data"/watertight/*.off.xz "$data"/mcgill_articulated/*.obj.xz; do
  [ -e "$f" ] || continue
  if [ -n "$match" ] && [[ "$f" != *"$match"* ]]; then continue; fi
  files+=("$f")
done
[ ${#files[@]} -gt 0 ] || { echo "no meshes found under $data" >&2; exit 2; }
echo "# ${#files[@]} meshes, outputs in $out"

run_one() {  # FILE -> writes $out/NAME.{mesh,json,log}
  local f=$1 name
  name=$(basename "$(dirname "$f")")_$(basename "$f" | sed 's/\.[a-z]*\.xz$//')
  rm -f "$out/$name.json"
  # --repair: two McGill models (b68, b125) are open (3 boundary edges each: a missing triangle).
  if ! "$bin" tetrahedralize --repair "$f" -o "$out/$name.mesh" --report "$out/$name.json" ${extra[@]+"${extra[@]}"} \
      > "$out/$name.log" 2>&1; then
    rm -f "$out/$name.json"
  fi
  rm -f "$out/$name.mesh"  # large; the report has what the summary needs
  echo "$name"
}
export -f run_one
export bin out
extra_str=
[ ${#extra[@]} -eq 0 ] || extra_str=$(printf '%q ' "${extra[@]}")
export extra_str

printf '%-40s %8s %-22s %8s\n' file tets path seconds
# Run (possibly in parallel), then report in input order.
printf '%s\n' "${files[@]}" | xargs -P "$jobs" -I{} bash -c 'eval "extra=($extra_str)"; run_one "$1" > /dev/null' _ {}

declare -A count
failed=0
total=0
max=0
max_file=
for f in "${files[@]}"; do
  name=$(basename "$(dirname "$f")")_$(basename "$f" | sed 's/\.[a-z]*\.xz$//')
  rel=${f#"$data"/}
  if [ -s "$out/$name.json" ]; then
    read -r tets path secs < <(report_fields "$out/$name.json")
    printf '%-40s %8s %-22s %8.2f\n' "$rel" "$tets" "$path" "$secs"
    count[$path]=$(( ${count[$path]:-0} + 1 ))
    total=$(awk -v a="$total" -v b="$secs" 'BEGIN { printf "%.3f", a + b }')
    if awk -v a="$secs" -v b="$max" 'BEGIN { exit !(a > b) }'; then max=$secs; max_file=$rel; fi
  else
    reason=$(grep -m1 -i 'error' "$out/$name.log" 2>/dev/null || tail -n1 "$out/$name.log" 2>/dev/null || true)
    printf '%-40s %8s %-22s %8s  %s\n' "$rel" - FAILED - "$reason"
    failed=$((failed + 1))
  fi
done

echo
echo "# summary: ${#files[@]} meshes"
for p in "${!count[@]}"; do printf '#   %-22s %4d succeeded\n' "$p" "${count[$p]}"; done | sort
printf '#   %-22s %4d\n' failed "$failed"
printf '# tetrahedralize seconds: total %.2f, max %.2f (%s)\n' "$total" "$max" "${max_file:--}"
[ "$failed" -eq 0 ]
