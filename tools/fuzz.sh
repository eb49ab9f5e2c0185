#!/usr/bin/env bash
# Builds every libFuzzer target in build-fuzz (clang; all libraries instrumented, ASan + UBSan)
# and runs each for a given time, then reports runs and faults per target.
# Usage: tools/fuzz.sh [SECONDS-PER-TARGET (default 30)] [TARGET...]   (targets: fuzz/*.cpp names)
# Environment: FLAPS_FUZZ_BUILD (default build-fuzz), FLAPS_FUZZ_JOBS (build jobs, default 2).
# Seeds: fuzz/corpus/<target>/ (kept in git); the grown corpus stays in build-fuzz/corpus/.
# A fault leaves its input in build-fuzz/artifacts/; the exit status is 1 when any target failed.
set -euo pipefail
root=$(cd "$(dirname "$0")/.." && pwd)
secs=${1:-30}
[ $# -gt 0 ] && shift
build=${FLAPS_FUZZ_BUILD:-$root/build-fuzz}

# clang and its libFuzzer/sanitizer runtimes (Debian 12: clang 14).
missing=()
for p in clang libclang-rt-14-dev; do
  dpkg-query -W -f='${Status}' "$p" 2>/dev/null | grep -q "install ok installed" || missing+=("$p")
done
if [ ${#missing[@]} -gt 0 ]; then
  echo "fuzz: installing ${missing[*]}" >&2
  sudo=""; [ "$(id -u)" -ne 0 ] && sudo=sudo
  $sudo apt-get update -qq
  DEBIAN_FRONTEND=noninteractive $sudo apt-get install -y -qq --no-install-recommends "${missing[@]}" >&2
fi

CC=clang CXX=clang++ cmake -S "$root" -B "$build" -DCMAKE_BUILD_TYPE=RelWithDebInfo \
  -DFLAPS_BUILD_FUZZERS=ON -DFLAPS_BUILD_TESTS=OFF >/dev/null
nice cmake --build "$build" -j"${FLAPS_FUZZ_JOBS:-2}" --target fuzzers >&2

if [ $# -gt 0 ]; then targets=("$@"); else
  targets=(); for f in "$root"/fuzz/*.cpp; do targets+=("$(basename "$f" .cpp)"); done
fi
mkdir -p "$build/artifacts"
export UBSAN_OPTIONS=print_stacktrace=1:halt_on_error=1
export ASAN_OPTIONS=detect_leaks=1
status=0
total=0
printf '%-22s %12s %8s  %s\n' target runs seconds result
for t in "${targets[@]}"; do
  bin="$build/fuzz/$t"
  [ -x "$bin" ] || { echo "fuzz: no target $t (fuzz/$t.cpp)" >&2; status=1; continue; }
  corpus="$build/corpus/$t"
  mkdir -p "$corpus"
  seeds=()
  [ -d "$root/fuzz/corpus/$t" ] && seeds+=("$root/fuzz/corpus/$t")
  log="$build/artifacts/$t.log"
  start=$(date +%s)
  # TMPDIR: a private directory, so any temporary file a target leaves behind is seen here.
  tmp=$(mktemp -d)
  set +e
  TMPDIR="$tmp" "$bin" -max_total_time="$secs" -timeout=20 -rss_limit_mb=2048 -print_final_stats=1 \
    -artifact_prefix="$build/artifacts/$t-" "$corpus" "${seeds[@]}" >"$log" 2>&1
  rc=$?
  set -e
  runs=$(grep -o 'stat::number_of_executed_units: *[0-9]*' "$log" | grep -o '[0-9]*$' | tail -1)
  runs=${runs:-0}
  total=$((total + runs))
  result="ok"
  if [ $rc -ne 0 ]; then
    result="FAULT (exit $rc): $(grep -m1 -E 'ERROR:|runtime error:|deadly signal' "$log" || echo "see $log")"
    status=1
  fi
  left=$(find "$tmp" -mindepth 1 | wc -l)
  if [ "$left" -gt 0 ]; then result="$result; left $left temporary file(s)"; status=1; fi
  rm -rf "$tmp"
  printf '%-22s %12s %8s  %s\n' "$t" "$runs" "$(( $(date +%s) - start ))" "$result"
done
echo "total runs: $total (logs and fault inputs in $build/artifacts)"
exit $status
