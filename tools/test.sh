#!/usr/bin/env bash
# Sets up, builds, and runs the whole test suite: unit tests and every demo deck.
set -euo pipefail
root=$(cd "$(dirname "$0")/.." && pwd)
"$root/tools/setup.sh"
cd "$root/build"
ctest --output-on-failure -j"$(nproc)" --timeout 900
