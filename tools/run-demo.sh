#!/usr/bin/env bash
# Sets up, builds apex alone (no tests: that is tools/test.sh), and runs one demo deck
# (default: the flagship flutter demo).
# Usage: tools/run-demo.sh [deck-name]
set -euo pipefail
root=$(cd "$(dirname "$0")/.." && pwd)
FLAPS_BUILD_TARGETS=apex "$root/tools/setup.sh"
deck=${1:-typsec}
work="$root/build/demo/$deck.d"
mkdir -p "$work"
cd "$work"
AXROOT="$root" FLAPS_SHARED_DATA="${FLAPS_SHARED_DATA:-$root/../shared/data}" "$root/build/apex" "$root/demo/$deck.ax"
