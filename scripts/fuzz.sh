#!/usr/bin/env bash
# Builds the libFuzzer targets (clang, ASan + UBSan) in build-fuzz/ and runs
# each reader's fuzzer for SECONDS seconds (default 60), starting from the seed
# corpus in fuzz/corpus/<target>/ (new inputs go to build-fuzz/corpus/, never
# into the repository). Exit 1 when a target finds a crash; the reproducer is
# left in build-fuzz/findings/.
# MKPOSE_FUZZ_SEED fixes libFuzzer's random seed (scripts/test.sh sets 1, so a
# CI run repeats the mutations a local run made instead of drawing new ones);
# unset, every run draws its own.
# Usage: scripts/fuzz.sh [SECONDS] [TARGET...]   (targets: pnm yaml index vicon_csv pcd)
set -euo pipefail
root=$(cd "$(dirname "$0")/.." && pwd)
seconds=${1:-60}
shift || true
targets=("$@")
[ ${#targets[@]} -eq 0 ] && targets=(pnm yaml index vicon_csv pcd)
build=${MKPOSE_FUZZ_BUILD_DIR:-$root/build-fuzz}
if [ ! -f "$build/build.ninja" ]; then
  CC=clang CXX=clang++ cmake -S "$root" -B "$build" -G Ninja -DCMAKE_BUILD_TYPE=RelWithDebInfo \
    -DMKPOSE_FUZZ=ON -DMKPOSE_MODULES="util;geometry;io" -DMKPOSE_BUILD_BENCH=OFF >/dev/null
fi
cmake --build "$build" -j "${MKPOSE_JOBS:-2}" --target $(printf 'fuzz_%s ' "${targets[@]}")
mkdir -p "$build/findings"
status=0
seed=()
[ -n "${MKPOSE_FUZZ_SEED:-}" ] && seed=(-seed="$MKPOSE_FUZZ_SEED")
for t in "${targets[@]}"; do
  corpus="$build/corpus/$t"
  mkdir -p "$corpus"
  log="$build/fuzz_$t.log"
  # -rss_limit_mb bounds the memory a malformed size field could ask for;
  # -timeout reports an input that hangs a reader as a finding.
  if "$build/fuzz/fuzz_$t" "$corpus" "$root/fuzz/corpus/$t" -max_total_time="$seconds" \
      -rss_limit_mb=2048 -timeout=10 -max_len=65536 -print_final_stats=1 "${seed[@]}" \
      -artifact_prefix="$build/findings/${t}-" >"$log" 2>&1; then
    result="no findings"
  else
    result="FINDING (see $log and $build/findings/)"
    status=1
  fi
  runs=$(grep -o 'stat::number_of_executed_units: *[0-9]*' "$log" | grep -o '[0-9]*$' || echo "?")
  printf 'fuzz_%-10s %6ss  %10s inputs  %s\n' "$t" "$seconds" "$runs" "$result"
done
exit $status
