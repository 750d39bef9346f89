#!/usr/bin/env bash
# Installs the Debian packages unfold needs to build, test and benchmark.
# Idempotent: packages already present are skipped, apt-get runs only when something is missing.
set -euo pipefail
PACKAGES=(
  build-essential cmake ninja-build pkg-config
  libeigen3-dev libsuitesparse-dev libopenblas0-pthread libopenblas-dev
  libtet1.5-dev coinor-libipopt-dev libmumps-dev libmumps-seq-dev libmetis-dev
  libcgal-dev libgmp-dev libmpfr-dev libboost-dev
  libnanoflann-dev libtbb-dev libcli11-dev nlohmann-json3-dev libfmt-dev
  libsqlite3-dev libssl-dev libpng-dev
  libopencv-core-dev libopencv-imgproc-dev libopencv-flann-dev libopencv-features2d-dev zlib1g-dev liblzma-dev
  libgtest-dev libgmock-dev libbenchmark-dev xz-utils libspectra-dev
  python3
)
missing=()
for p in "${PACKAGES[@]}"; do
  dpkg-query -W -f='${Status}' "$p" 2>/dev/null | grep -q "install ok installed" || missing+=("$p")
done
if [ ${#missing[@]} -eq 0 ]; then
  echo "install-deps: all ${#PACKAGES[@]} packages present"
  exit 0
fi
echo "install-deps: installing ${missing[*]}"
SUDO=""
[ "$(id -u)" -ne 0 ] && SUDO="sudo"
export DEBIAN_FRONTEND=noninteractive
$SUDO apt-get update -qq
$SUDO apt-get install -y -qq --no-install-recommends "${missing[@]}"
