#!/usr/bin/env bash
# Speed-up of `orpose run` from --threads 1 to --threads 2 (README "Threads, reading and memory").
#
#   scripts/bench_threads.sh DATASET [REPEATS] [CONFIG:FRAMES ...]
#
# Runs each config with --threads 1 and 2 in turn, REPEATS times (default 3), alternating so
# that a change in the machine's load hits both, and prints a Markdown table: the median wall
# and user CPU seconds per thread count, the ratio of the median walls, and the median and
# range of the ratios of each adjacent pair (a pair shares the machine's state best). Defaults:
# the three configs of the issue (tc_orpsm:2000 tc_orpsm_refine:2000 ablation_orn_orpsm:400).
set -euo pipefail
cd "$(dirname "$0")/.."
[[ $# -ge 1 ]] || { sed -n 2,9p "$0"; exit 2; }
dataset=$1
repeats=${2:-3}
shift $(( $# >= 2 ? 2 : 1 ))
runs=("$@")
[[ ${#runs[@]} -gt 0 ]] || runs=(tc_orpsm:2000 tc_orpsm_refine:2000 ablation_orn_orpsm:400)
orpose=build/bin/orpose
[[ -x $orpose ]] || { echo "bench_threads.sh: $orpose missing: build first (scripts/build.sh)" >&2; exit 2; }
[[ -f $dataset ]] || { echo "bench_threads.sh: $dataset: no such dataset" >&2; exit 2; }
out=$(mktemp -d)
trap 'rm -rf "$out"' EXIT

median() { sort -g | awk '{v[NR] = $1} END {print (NR % 2) ? v[(NR + 1) / 2] : (v[NR / 2] + v[NR / 2 + 1]) / 2}'; }

echo "uptime before: $(uptime)"
echo
echo "| config | frames | runs | threads 1: wall / user s | threads 2: wall / user s | speed-up: median walls | per pair: median (min–max) |"
echo "|---|---|---|---|---|---|---|"
for run in "${runs[@]}"; do
  config=${run%%:*}
  frames=${run##*:}
  for ((r = 0; r < repeats; ++r)); do
    for threads in 1 2; do
      /usr/bin/time -f "%e %U" -o "$out/time" "$orpose" run --config "configs/experiments/$config.yaml" \
        --data "$dataset" --set "frames={start: 0, count: $frames}" --threads "$threads" \
        --out "$out/run" >/dev/null 2>"$out/stderr" ||
        { cat "$out/stderr" >&2; exit 1; }
      tail -1 "$out/time" >> "$out/times_$threads"
    done
  done
  wall1=$(cut -d' ' -f1 "$out/times_1" | median); user1=$(cut -d' ' -f2 "$out/times_1" | median)
  wall2=$(cut -d' ' -f1 "$out/times_2" | median); user2=$(cut -d' ' -f2 "$out/times_2" | median)
  ratio=$(awk -v a="$wall1" -v b="$wall2" 'BEGIN {printf "%.2f", a / b}')
  paste -d' ' "$out/times_1" "$out/times_2" | awk '{print $1 / $3}' > "$out/pairs"
  pair=$(median < "$out/pairs")
  range=$(sort -g "$out/pairs" | awk 'NR == 1 {lo = $1} {hi = $1} END {printf "%.2f–%.2f", lo, hi}')
  echo "| \`$config\` | $frames | $repeats × 2 | $wall1 / $user1 | $wall2 / $user2 | ${ratio}× | $(printf %.2f "$pair")× ($range) |"
  rm -f "$out/times_1" "$out/times_2"
done
echo
echo "uptime after: $(uptime)"
