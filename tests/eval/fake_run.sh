#!/usr/bin/env bash
# Stands in for `mkpose run SEQUENCE --out DIR --set key=value ... --threads N`
# in the sweep tests: writes a complete results folder (docs/RESULTS.md) whose
# median error is 0.1 + 10 * sum((value - 0.05)^2) over the --set values, so
# the best point of a grid is known (plus the sequence's offset, below). Keys other than a, b, c are unknown
# options; a negative value fails the options check - both like mkpose run.
set -euo pipefail
if [ "${1:-}" != run ]; then echo "fake_run: the first argument must be 'run'" >&2; exit 2; fi
shift
sequence=$1
shift
out="" threads="" sets=()
while [ $# -gt 0 ]; do
  case $1 in
    --out) out=$2; shift 2 ;;
    --set) sets+=("$2"); shift 2 ;;
    --threads) threads=$2; shift 2 ;;
    --until) shift 2 ;;
    *) echo "fake_run: unknown argument $1" >&2; exit 2 ;;
  esac
done
[ -n "$out" ] || { echo "fake_run: no --out" >&2; exit 2; }
[ -d "$sequence" ] || { echo "mkpose run: error: $sequence: no such sequence folder" >&2; exit 1; }
# A sequence folder may hold a file "offset": its number is added to the
# score (sequences of different difficulty, for multi-sequence sweeps).
score=0.1
if [ -f "$sequence/offset" ]; then score=$(cat "$sequence/offset"); score=$(awk -v o="$score" 'BEGIN { printf "%.6f", 0.1 + o }'); fi
options=""
for kv in ${sets[@]+"${sets[@]}"}; do
  key=${kv%%=*} value=${kv#*=}
  case $key in
    a|b|c) ;;
    *) echo "mkpose run: error: unknown option '$key'; valid options are:" >&2
       printf '  a (double): first\n  b (double): second\n  c (double): third\n' >&2
       exit 1 ;;
  esac
  if awk -v v="$value" 'BEGIN { exit !(v < 0) }'; then
    echo "mkpose run: error: $key = $value must be >= 0" >&2
    exit 1
  fi
  score=$(awk -v s="$score" -v v="$value" 'BEGIN { printf "%.6f", s + 10 * (v - 0.05) * (v - 0.05) }')
  options+="  $key: $value"$'\n'
done
tmp="$out.partial"
rm -rf "$tmp"
mkdir -p "$tmp"
printf 'mkpose_version: 0.1.0\nsequence: %s\nsequence_name: fake\nthreads: %s\nuntil: all\noptions:\n%s' \
  "$sequence" "$threads" "$options" > "$tmp/config.yml"
p90=$(awk -v s="$score" 'BEGIN { printf "%.6f", s + 0.03 }')
fps=$(awk -v s="$score" 'BEGIN { printf "%.6f", 1 / s }')
cat > "$tmp/joints.csv" <<CSV
subject,joint,median_m,mean_m,std_m,p90_m,frames,truth_median_m,truth_mean_m,truth_std_m,truth_p90_m,truth_frames
Worker1,All,$score,$score,0.010000,$p90,200,,,,,
CSV
printf 'frame_set,subject,status\n0,Worker1,initialised\n' > "$tmp/frames.csv"
sleep 0.1
cat > "$tmp/summary.json" <<JSON
{
  "sequence": "fake",
  "frame_sets": 11,
  "frame_sets_with_posture": 10,
  "error_vicon_m": {"median": $score, "mean": $score, "std": 0.01, "p90": $p90},
  "error_truth_m": null,
  "fps": $fps,
  "latency_ms": {"median": 100, "p90": 120},
  "graph": {"fewer_edges_pct": 24.5, "invalid_refined_pct": 3.25},
  "labels": {"unambiguous_pct": 61}
}
JSON
mv "$tmp" "$out"
