#!/usr/bin/env bash
# Set-up, build and the whole test suite: what CI runs. Tests that need ../shared/data skip
# with a message when it is absent.
set -euo pipefail
cd "$(dirname "$0")/.."
bash scripts/build.sh
# Each test's time limit is CMakeLists.txt's TIMEOUT property (600 s), which ctest's --timeout
# would not override.
ctest --test-dir build --output-on-failure -j2
