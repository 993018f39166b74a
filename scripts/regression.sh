#!/usr/bin/env bash
# The regression gate (called by scripts/test.sh): runs the pipeline on the
# short default scenario, generated exactly as scripts/update_reference.sh
# does, and fails when `mkpose compare results/reference/<scenario> <new run>`
# finds a figure worse beyond its tolerance (exit 1).
# Extra arguments go to mkpose compare (e.g. --tolerance errors=0.01).
# Usage: scripts/regression.sh [compare options]
set -euo pipefail
root=$(cd "$(dirname "$0")/.." && pwd)
# shellcheck source=reference.conf
. "$root/scripts/reference.conf"
build=${MKPOSE_BUILD_DIR:-$root/build}
mkpose="$build/bin/mkpose"
scenario=$MKPOSE_REGRESSION_SCENARIO
ref="$MKPOSE_REFERENCE_DIR/$scenario"
if [ ! -f "$ref/summary.json" ]; then
  echo "regression gate SKIPPED: no reference results/reference/$scenario yet" \
       "(create it with scripts/update_reference.sh $scenario and commit it)" >&2
  exit 0
fi
if [ ! -x "$mkpose" ]; then
  echo "regression gate: $mkpose is not built (scripts/build.sh mkpose)" >&2
  exit 1
fi
work="$MKPOSE_REFERENCE_WORK/regression"
seq="$work/$scenario"
run="$work/$scenario-run"
mkdir -p "$work"
# The sequence is made anew each time (~3 s): a sequence left from an older
# generator would be compared with a reference made by the current one.
rm -rf "$seq"
"$mkpose" synth --scenario "$scenario" --seconds "$MKPOSE_REFERENCE_SECONDS" \
  --seed "$MKPOSE_REFERENCE_SEED" --out "$seq" >/dev/null
rm -rf "$run"
# shellcheck disable=SC2086
"$mkpose" run "$seq" --out "$run" --quiet $MKPOSE_REFERENCE_RUN_ARGS >/dev/null
if "$mkpose" compare "$ref" "$run" "$@"; then
  echo "regression gate passed: $scenario matches $ref"
else
  status=$?
  echo "regression gate FAILED (mkpose compare exit $status): $scenario is worse than" \
       "$ref; fix it, or update the reference deliberately" \
       "(results/README.md)" >&2
  exit "$status"
fi
