#!/usr/bin/env bash
# Set-up, build, then unfold the built-in articulated example into build/example-out/:
# input.off, canonical.off, before_after.png and report.json.
set -euo pipefail
cd "$(dirname "$0")/.."
bash scripts/build.sh
./build/unfold example -o build/example-out "$@"
