# Sourced by the measurement scripts: canonical poses cached under build/, computed once.
#
# canonical_poses_dir METHOD -> prints the cache directory of METHOD's canonical poses; with extra
#   pose options in the array POSE_OPTIONS, a directory of its own named after them and, for
#   unfold, after the solver revision of UNFOLD_BIN (`unfold --version`), so that a solver change
#   never leaves such a cache standing in for it (e.g. build/scape-poses-r3-charge-linear-quality-0)
# make_canonical_poses METHOD JOBS OUTDIR INPUT... : writes OUTDIR/STEM.off and OUTDIR/STEM.json
#   for every INPUT (STEM = file name without .off/.obj and .xz/.gz) that has no OUTDIR/STEM.off
#   yet, JOBS at a time; a failure is reported on stderr and the others go on. Extra options
#   for `unfold pose` come from the array POSE_OPTIONS if set; the executable from UNFOLD_BIN
#   (default build/unfold; point it at a copy to keep long runs apart from rebuilds).

# check_pose_cache METHOD OUTDIR : fails (a message on stderr) when OUTDIR holds poses that were
#   made with another method, other POSE_OPTIONS or another solver revision than asked for now,
#   as its .pose-options file records; a folder of poses with no such record fails too. (An
#   existing STEM.off used to be taken whatever it was made with: table1.sh --solver newton
#   printed the Ipopt poses.) MDS code changes are not recorded: remove the folder after one.

# options_suffix WORD... -> "-word-word" naming a cache directory after extra options
# (e.g. "--solver newton --quality 2" -> "-solver-newton-quality-2")
options_suffix() {
  printf '%s' "$*" | tr -s ' ' '-' | tr -cd 'A-Za-z0-9._-' | sed 's/^-*/-/; s/--*/-/g'
}

canonical_poses_dir() {
  # Our default poses changed in session 12 (log charge, quality tet mesh), session 13 (Newton
  # solver) and session 19 (its projected fallback, solver revision 3): a new name each time, so
  # that caches of former defaults (build/scape-poses, -v2, -v3) are never read as the current ones.
  local dir revision=
  if [ "$1" = unfold ]; then
    revision=$("${UNFOLD_BIN:-build/unfold}" --version | sed -n 's/^solver revision \([0-9][0-9]*\):.*/\1/p')
    [ -n "$revision" ] || { echo "canonical_poses_dir: no solver revision from ${UNFOLD_BIN:-build/unfold} --version" >&2; return 1; }
  fi
  if [ "$1" = unfold ]; then
    # build/scape-poses-v4 holds solver revision 3's default poses; a new revision must not read them.
    [ "$revision" = 3 ] || { echo "canonical_poses_dir: build/scape-poses-v4 holds solver revision 3's poses, this build is revision $revision: give its default poses a new folder here" >&2; return 1; }
    dir=build/scape-poses-v4
  else
    dir="build/scape-poses-$1"
  fi
  if [ -n "${POSE_OPTIONS[*]:-}" ]; then
    [ "$1" = unfold ] && dir=build/scape-poses-r$revision
    dir="$dir$(options_suffix "${POSE_OPTIONS[@]}")"
  fi
  echo "$dir"
}

# What the poses of a cache folder are made with.
pose_options_key() {
  printf 'method %s\noptions %s\n' "$1" "${POSE_OPTIONS[*]:-}"
  "${UNFOLD_BIN:-build/unfold}" --version | sed -n '/^solver revision/p'
}

check_pose_cache() {
  local key
  key=$(pose_options_key "$1")
  if [ -f "$2/.pose-options" ]; then
    [ "$(cat "$2/.pose-options")" = "$key" ] && return 0
    echo "$2 holds poses made otherwise ($2/.pose-options) than asked for now ($(printf '%s' "$key" | tr '\n' ';')): remove it to compute them again" >&2
    return 1
  fi
  if compgen -G "$2/*.off" > /dev/null; then
    echo "$2 holds poses with no record of how they were made: remove it to compute them again" >&2
    return 1
  fi
}

make_canonical_poses() {
  local method=$1 jobs=$2 outdir=$3
  shift 3
  mkdir -p "$outdir"
  check_pose_cache "$method" "$outdir" || return 1  # also where a caller has set -e off
  pose_options_key "$method" > "$outdir/.pose-options"
  local todo=()
  for f in "$@"; do
    local stem
    stem=$(basename "$f"); stem=${stem%.xz}; stem=${stem%.gz}; stem=${stem%.*}
    [ -f "$outdir/$stem.off" ] || todo+=("$f")
  done
  [ ${#todo[@]} -eq 0 ] && return 0
  echo "computing ${#todo[@]} canonical poses ($method) into $outdir" >&2
  export UNFOLD_BIN=${UNFOLD_BIN:-build/unfold} UNFOLD_POSE_METHOD=$method UNFOLD_POSE_OUT=$outdir
  # One BLAS thread per job: the jobs themselves fill the cores.
  # The path and the options go in as arguments, never pasted into the shell code.
  printf '%s\n' "${todo[@]}" | OPENBLAS_NUM_THREADS=1 xargs -d '\n' -P "$jobs" -I{} sh -c '
    f=$1; shift; s=$(basename "$f"); s=${s%.xz}; s=${s%.gz}; s=${s%.*}
    "$UNFOLD_BIN" pose -q --method "$UNFOLD_POSE_METHOD" "$f" -o "$UNFOLD_POSE_OUT/$s.off" \
      --report "$UNFOLD_POSE_OUT/$s.json" "$@" || [ $? -eq 4 ] || echo "$s failed" >&2' _ {} ${POSE_OPTIONS[@]+"${POSE_OPTIONS[@]}"}
}
