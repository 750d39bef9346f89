# Sourced by the retrieval scripts.

# bench_folder MATCH WEIGHTS [K]: the suffix of a benchmark's output folder: the matcher,
# "-unweighted" for CM-BOF with --word-weights none (the view distance of Lian et al.; the default
# weighs words by the database's inverse view frequency), and "-snnK" when the ranking is re-ranked
# by K shared nearest neighbours (`unfold benchmark --shared-neighbours K`; K empty or 0: not).
bench_folder() {
  local f=$1
  [ "$1" = cmbof ] && [ "$2" = none ] && f=$f-unweighted
  [ -n "${3:-}" ] && [ "${3:-}" != 0 ] && f=$f-snn$3
  echo "$f"
}

# shared_row_suffix K: what a table row's method name gets when re-ranked by K shared neighbours.
shared_row_suffix() {
  if [ -n "${1:-}" ] && [ "$1" != 0 ]; then echo " + SNN $1"; fi
}

# recorded_unfold_options CHARGE: the `unfold index` options of our method with which the README's
# retrieval tables were measured (before session 12 changed the defaults to the log charge and a
# quality tet mesh): TetGen -pY meshes, and for the log charge alpha 10000, which is alpha 5000
# of its former calibration (kAlphaCalibrationLog). CHARGE "defaults" means today's defaults: no
# options (databases *-unfold-defaults.db; an index of older defaults is refused, see index_settings).
recorded_unfold_options() {
  case $1 in
    log) echo --quality 0 --charge log --alpha 10000 ;;
    defaults) echo ;;
    *) echo --quality 0 --charge linear ;;
  esac
}

# check_unfold_charge SCRIPT CHARGE: exits 2 with a message unless CHARGE is a mode above.
check_unfold_charge() {
  case $2 in linear|log|defaults) ;; *) echo "$1: --charge takes linear, log or defaults" >&2; exit 2 ;; esac
}

# unfold_db_stem CHARGE: the database stem of our method (the log charge and the defaults have
# their own databases: unfold-log, unfold-defaults).
unfold_db_stem() {
  if [ "$1" = linear ]; then echo unfold; else echo "unfold-$1"; fi
}

# unfold_row_name CHARGE: our method's row label in the printed tables.
unfold_row_name() {
  case $1 in log) echo "Ours (log charge)" ;; defaults) echo "Ours (defaults)" ;; *) echo "Our method" ;; esac
}

# mcgill_setup: sets data (the McGill folder), bin (UNFOLD_BIN, default build/unfold), out
# (build/retrieval, created) and the array files (the 255 models in natural order, b0 b1 ... b254,
# so shards and logs read like the labels file); exits 0 with a skip message without the data.
mcgill_setup() {
  data=../shared/data/mcgill_articulated
  [ -d "$data" ] || { echo "skip: $data not found"; exit 0; }
  bin=${UNFOLD_BIN:-build/unfold}
  out=build/retrieval
  mkdir -p "$out"
  mapfile -t files < <(ls "$data"/*.obj.xz | sort -V)
}

# match_options MATCH WORD_WEIGHTS K [SHARED_WEIGHT]: the matching options of `unfold query` and
# `unfold benchmark`, each only where it applies (unfold refuses the others with exit 2):
# --word-weights for CM-BOF only (the correspondence cost has no words), --shared-weight only with
# K > 0 (K = 0 turns the re-ranking off). Prints one option or value per line, for mapfile -t.
match_options() {
  printf '%s\n' --match "$1"
  [ "$1" = cmbof ] && printf '%s\n' --word-weights "$2"
  printf '%s\n' --shared-neighbours "$3"
  if [ -n "${4:-}" ] && [ "$3" != 0 ]; then printf '%s\n' --shared-weight "$4"; fi
  return 0
}
