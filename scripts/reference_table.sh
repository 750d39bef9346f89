#!/usr/bin/env bash
# Unfolds the reference meshes with the default settings and the Ipopt reference solver
# (`unfold pose --solver ipopt`; extra options may name another solver) and prints the README's
# reference table. Reports and outputs go to build/reference/.
# Usage: scripts/reference_table.sh [--jobs J] [-- extra unfold pose options]
set -euo pipefail
cd "$(dirname "$0")/.."
jobs=1
extra=()
while [ $# -gt 0 ]; do
  case "$1" in
    --jobs) jobs=$2; shift 2 ;;
    --) shift; extra=("$@"); break ;;
    *) echo "unknown argument $1" >&2; exit 2 ;;
  esac
done
solver_given=0
for a in "${extra[@]}"; do [ "$a" = --solver ] || [[ "$a" == --solver=* ]] && solver_given=1; done
[ "$solver_given" = 1 ] || extra+=(--solver ipopt)
data=../shared/data
out=build/reference
mkdir -p "$out"
inputs=()
build/unfold example --generate-only -o "$out/example3k" --vertices 3000 -q  # set -e stops the script if this fails
inputs+=("$out/example3k/input.off")
for f in mcgill_articulated/b177.obj.xz mcgill_articulated/b60.obj.xz scape/mesh000.off.xz; do
  if [ -f "$data/$f" ]; then inputs+=("$data/$f"); else echo "skip: $data/$f not found" >&2; fi
done
export out
# With parallel jobs, one BLAS thread each: OpenBLAS threads spinning against the other jobs made a
# SCAPE solve take 20 minutes of CPU instead of 2 (session 12).
[ "$jobs" -gt 1 ] && export OPENBLAS_NUM_THREADS=1
# Report names FOLDER_STEM (the sh -c below names its outputs the same way). An earlier run's
# report must not stand in for a solve that fails now.
names=()
for f in "${inputs[@]}"; do
  names+=("$(basename "$(dirname "$f")")_$(basename "$f" | cut -d. -f1)")
  rm -f "$out/${names[-1]}.json"
done
# The path and the options go in as arguments, never pasted into the shell code.
printf '%s\n' "${inputs[@]}" | xargs -d '\n' -P "$jobs" -I{} sh -c \
  'p=$1; shift; n=$(basename "$(dirname "$p")")_$(basename "$p" | cut -d. -f1)
   build/unfold pose -q "$p" -o "$out/$n.off" --report "$out/$n.json" "$@" || [ $? -eq 4 ] || echo "$p failed" >&2' _ {} "${extra[@]}"  # 4: not converged (tabled as such)

reports=()
missing=0
for n in "${names[@]}"; do
  if [ -f "$out/$n.json" ]; then reports+=("$out/$n.json"); else missing=$((missing + 1)); fi
done
[ "${#reports[@]}" -eq 0 ] || build/report_table "${reports[@]}"
# A table without a row is not a result: the solves that failed (named above) fail the script.
if [ "$missing" -gt 0 ]; then
  echo "$0: $missing of ${#names[@]} solves failed (no report); their rows are missing" >&2
  exit 1
fi
