#!/usr/bin/env bash
# Table I of the paper: stretching S (Eq. 7, along mesh edges) and geodesic error A (Eq. 8) of our canonical poses,
# per shape class averaged over the class's first 5 models (label-file order), beside the paper's
# values. Classes: the 9 Watertight ones (rope = spring), SCAPE (mesh000..004), hand (McGill
# hands). Canonical poses are cached in build/table1/ (SCAPE: build/scape-poses/) and computed
# only when missing. Glasses use alpha = 20000 as in the paper (Sec. 4.2.2, Fig. 8: "models of
# the glasses class overstretch with the usual value of alpha = 5K"); all others the default.
# Usage: scripts/table1.sh [--jobs J] [--samples N (A's farthest-point samples, default 1000)]
#                          [--cached-only (no new unfolding: models without a pose are counted missing)]
#                          [--solver ipopt|newton (default ipopt, as measured; another solver's poses are
#                           cached in build/table1-SOLVER/ and build/scape-poses-SOLVER/)]
#                          [--charge log (the log charge term; poses cached in build/table1-log/ and
#                           build/scape-poses-log/)]
set -euo pipefail
cd "$(dirname "$0")/.."
source scripts/lib/canonical_poses.sh
data=../shared/data
[ -d "$data/watertight" ] && [ -d "$data/scape" ] && [ -d "$data/mcgill_articulated" ] ||
  { echo "skip: $data (watertight, scape, mcgill_articulated) not found"; exit 0; }
jobs=2
samples=1000
cached_only=0
# Table I in the README was measured with the defaults before session 12 (linear charge, TetGen
# -pY meshes); these options keep reproducing it. The log charge's alpha is doubled for its
# session-12 calibration (kAlphaCalibrationLog), so --charge log reproduces its rows too.
solver=ipopt
charge_options=(--charge linear)
alpha_factor=1
root=build/table1
scape_dir=build/scape-poses
while [ $# -gt 0 ]; do
  case "$1" in
    --jobs) jobs=$2; shift 2 ;;
    --samples) samples=$2; shift 2 ;;
    --cached-only) cached_only=1; shift ;;
    --solver) solver=$2; shift 2 ;;
    --charge)
      [ "$2" = log ] || { echo "$0: --charge takes log (linear is the default)" >&2; exit 2; }
      charge_options=(--charge log); alpha_factor=2; root=build/table1-log; scape_dir=build/scape-poses-log; shift 2 ;;
    *) echo "usage: $0 [--jobs J] [--samples N] [--cached-only] [--solver ipopt|newton] [--charge log]" >&2; exit 2 ;;
  esac
done
# Another solver's poses get folders of their own (the measured table is Ipopt's).
[ "$solver" = ipopt ] || { root=$root-$solver; scape_dir=$scape_dir-$solver; }
solver_options=(--quality 0 --solver "$solver")
list=$root/models.tsv
mkdir -p $root/watertight $root/glasses-alpha20000 $root/mcgill
: > "$list"
first5() { awk -F'\t' -v c="$2" '$2 == c { print $1 }' "$1" | head -5; }
wt=(); gl=(); mc=(); sc=()
for class in glasses ant chair octopus table fish spring armadillo fourleg; do
  column=$class; [ "$class" = spring ] && column=rope
  dir=$root/watertight; [ "$class" = glasses ] && dir=$root/glasses-alpha20000
  for f in $(first5 "$data/watertight/labels.tsv" "$class"); do
    if [ "$class" = glasses ]; then gl+=("$data/watertight/$f.xz"); else wt+=("$data/watertight/$f.xz"); fi
    printf '%s\t%s\t%s\n' "$column" "$data/watertight/$f.xz" "$dir/${f%.*}.off" >> "$list"
  done
done
for p in 000 001 002 003 004; do
  sc+=("$data/scape/mesh$p.off.xz")
  printf 'SCAPE\t%s\t%s\n' "$data/scape/mesh$p.off.xz" "$scape_dir/mesh$p.off" >> "$list"
done
for f in $(first5 "$data/mcgill_articulated/labels.tsv" hands); do
  mc+=("$data/mcgill_articulated/$f.xz")
  printf 'hand\t%s\t%s\n' "$data/mcgill_articulated/$f.xz" "$root/mcgill/${f%.*}.off" >> "$list"
done
# poses ALPHA DIR INPUT...: the poses of INPUT in DIR, computed where missing (unless
# --cached-only); DIR must hold poses of these options and this solver revision (its
# .pose-options), so that --solver newton never prints a table of the Ipopt poses.
poses() {
  local alpha=$1 dir=$2
  shift 2
  POSE_OPTIONS=("${solver_options[@]}" "${charge_options[@]}" --alpha $((alpha * alpha_factor)))
  if [ "$cached_only" = 0 ]; then make_canonical_poses unfold "$jobs" "$dir" "$@"; else check_pose_cache unfold "$dir"; fi
}
poses 5000 $root/watertight "${wt[@]}"
poses 20000 $root/glasses-alpha20000 "${gl[@]}"
poses 5000 $scape_dir "${sc[@]}"
poses 5000 $root/mcgill "${mc[@]}"
build/paper_table1 --models "$list" --samples "$samples"
