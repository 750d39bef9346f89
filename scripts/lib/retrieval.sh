# Sourced by the McGill retrieval scripts.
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
