#!/usr/bin/env bash
# Fuzzes every mesh reader with libFuzzer (clang, AddressSanitizer + UndefinedBehaviorSanitizer)
# for a bounded time and prints one line per reader: executions, corpus size, crashes found.
# Crashing inputs land in build/fuzz/crashes/; copy each into tests/io/fuzz_regressions/ (the
# test suite reads every file there) and fix the reader.
# Usage: scripts/fuzz.sh [--seconds TOTAL (default 600, split evenly over the 8 readers)] [--jobs J]
set -euo pipefail
cd "$(dirname "$0")/.."
total=600
jobs=1
while [ $# -gt 0 ]; do
  case "$1" in
    --seconds) total=$2; shift 2 ;;
    --jobs) jobs=$2; shift 2 ;;
    *) echo "usage: $0 [--seconds TOTAL] [--jobs J]" >&2; exit 2 ;;
  esac
done
command -v clang++ >/dev/null || { echo "fuzz: needs clang++ and libclang-rt-dev (apt-get install clang libclang-rt-dev)" >&2; exit 2; }
out=build/fuzz
mkdir -p "$out/crashes"
formats=(off obj ply stl medit tetgen xz gz)
per=$(( total / ${#formats[@]} ))
# libFuzzer reads -max_total_time=0 as no limit at all.
[ "$per" -ge 1 ] || { echo "fuzz: --seconds $total is less than 1 s per reader (${#formats[@]} readers)" >&2; exit 2; }
# Seed corpus: the small valid and invalid files the regression test also reads.
seeds=tests/io/fuzz_regressions
for i in "${!formats[@]}"; do
  f=${formats[$i]}
  bin=$out/fuzz_$f
  if [ ! -x "$bin" ] || [ -n "$(find src/unfold/io src/unfold/common fuzz -newer "$bin" -name '*.[ch]pp' | head -1)" ]; then
    clang++ -std=c++20 -O1 -g -fsanitize=fuzzer,address,undefined -fno-sanitize-recover=undefined \
      -DUNFOLD_FUZZ_FORMAT="$i" -Isrc -I/usr/include/eigen3 fuzz/fuzz_readers.cpp src/unfold/io/*.cpp src/unfold/common/coordinate_range.cpp \
      -lfmt -lz -llzma -lgmp -lmpfr -o "$bin"
  fi
  mkdir -p "$out/corpus_$f"
  case $f in
    xz) for s in "$seeds"/*.off; do [ -f "$s" ] && xz -c "$s" > "$out/corpus_$f/$(basename "$s").xz"; done ;;
    gz) for s in "$seeds"/*.off; do [ -f "$s" ] && gzip -c "$s" > "$out/corpus_$f/$(basename "$s").gz"; done ;;
    tetgen) for s in "$seeds"/*.node; do [ -f "$s" ] && { cat "$s"; printf '\0'; cat "${s%.node}.ele"; } > "$out/corpus_$f/$(basename "$s")"; done ;;
    medit) for s in "$seeds"/*.mesh; do [ -f "$s" ] && cp "$s" "$out/corpus_$f/"; done ;;
    *) for s in "$seeds"/*."$f"; do [ -f "$s" ] && cp "$s" "$out/corpus_$f/"; done ;;
  esac
done
# Crashes of this run only: the folder keeps those of earlier runs (until copied into the
# regression folder), which must not be counted again. The names there before the run are listed
# (a timestamp would miss a crash in the same clock tick as the start, on a seed).
before=$out/crashes-before-run
ls -1 "$out/crashes" | sort > "$before"
new_crashes() { ls -1 "$out/crashes" | sort | comm -13 "$before" -; }
run_one() {
  f=$1; per=$2; out=$3; before=$4
  log=$out/fuzz_$f.log
  "$out/fuzz_$f" "$out/corpus_$f" -max_total_time="$per" -max_len=65536 -timeout=10 -rss_limit_mb=2048 \
    -artifact_prefix="$out/crashes/$f-" -print_final_stats=1 > "$log" 2>&1 || true
  execs=$(grep -o 'stat::number_of_executed_units: *[0-9]*' "$log" | grep -o '[0-9]*$' || echo 0)
  crashes=$(ls -1 "$out/crashes" | sort | comm -13 "$before" - | grep -c "^$f-" || true)
  printf '%-8s %8s s %12s executions %6s corpus files %4s crashes\n' "$f" "$per" "${execs:-0}" \
    "$(ls "$out/corpus_$f" | wc -l)" "$crashes"
}
export -f run_one
printf '%s\n' "${formats[@]}" | xargs -P "$jobs" -I{} bash -c 'run_one "$@"' _ {} "$per" "$out" "$before"
found=$(new_crashes | wc -l)
earlier=$(wc -l < "$before")
echo "total: ${#formats[@]} readers x $per s, $found crashing inputs in $out/crashes (and $earlier from earlier runs)"
[ "$found" -eq 0 ]
