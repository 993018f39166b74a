#!/usr/bin/env bash
# Installs what is missing, builds, and runs every test:
#   1. the unit, integration and CLI tests (ctest) in build/ (Release);
#   2. the io and geometry tests under AddressSanitizer + UndefinedBehaviorSanitizer (build-asan/);
#   3. each libFuzzer target for a few seconds (build-fuzz/, clang);
#   4. the regression gate: the pipeline on a short default scenario against
#      results/reference/ (mkpose compare).
# Idempotent; the second run only rebuilds what changed.
set -euo pipefail
root=$(cd "$(dirname "$0")/.." && pwd)
cd "$root"
"$root/scripts/setup.sh"
jobs=${MKPOSE_JOBS:-$(nproc)}

# The three builds, the tests' cached sequences and runs take about 4 GB at
# their peak (fresh clones measured 3.7-3.9 GiB): say so before a full disk
# fails a link or a sequence half-way.
free_kb=$(df -Pk "$root" | awk 'NR == 2 { print $4 }')
if [ "${free_kb:-0}" -lt $((5 * 1024 * 1024)) ]; then
  echo "warning: $((free_kb / 1024)) MB free under $root; the tests need about 4 GB" >&2
fi

echo "== build (Release)"
"$root/scripts/build.sh"

echo "== tests"
ctest --test-dir "$root/build" --output-on-failure -j "$jobs" --timeout 900

echo "== io tests under ASan + UBSan"
asan="$root/build-asan"
if [ ! -f "$asan/build.ninja" ]; then
  cmake -S "$root" -B "$asan" -G Ninja -DCMAKE_BUILD_TYPE=RelWithDebInfo -DMKPOSE_SANITIZE=ON \
    -DMKPOSE_MODULES="util;geometry;io" -DMKPOSE_BUILD_BENCH=OFF >/dev/null
fi
cmake --build "$asan" -j "$jobs" --target mkpose_io_tests mkpose_geometry_tests
for t in mkpose_io_tests mkpose_geometry_tests; do
  ASAN_OPTIONS=detect_leaks=1:abort_on_error=1 UBSAN_OPTIONS=print_stacktrace=1:halt_on_error=1 \
    "$asan/tests/$t" --gtest_brief=1
done

if [ -x "$root/scripts/fuzz.sh" ]; then
  echo "== fuzz (a few seconds per reader)"
  # A fixed seed: CI repeats the mutations that were run here before landing
  # (new ones are for scripts/fuzz.sh without MKPOSE_FUZZ_SEED).
  MKPOSE_FUZZ_SEED=${MKPOSE_FUZZ_SEED:-1} "$root/scripts/fuzz.sh" "${MKPOSE_FUZZ_SECONDS:-5}"
fi

if [ -x "$root/scripts/regression.sh" ]; then
  echo "== regression gate against results/reference"
  "$root/scripts/regression.sh"
fi
echo "== all tests passed"
