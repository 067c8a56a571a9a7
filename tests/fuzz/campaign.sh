#!/usr/bin/env bash
# Runs the libFuzzer targets of a QUADTUNE_FUZZ=ON build one after the other (one fuzzing process at a
# time), each for a time or a number of executions, and writes per target the executions, exec/s, edges
# covered (libFuzzer's cov:), features (ft:), corpus size, peak RSS and the inputs that failed
# (crash-*, leak-*, timeout-*, oom-* artifacts) to OUT/results.tsv (a table on stdout as well).
#
# Usage: tests/fuzz/campaign.sh BUILD OUT (--seconds S | --runs N) [TARGET…]
#   BUILD  a build configured with -DQUADTUNE_FUZZ=ON and clang (FUZZING.md), target quadtune_fuzz built
#   OUT    working folder: OUT/corpus/<target> (kept: a later campaign goes on from it), OUT/logs,
#          OUT/artifacts/<target>; the corpus is filled from the seeds (corpus.sh) when it is missing
#   --seconds S  fuzz each target S seconds (-max_total_time); --runs N  N executions (-runs), with
#          -seed=1 and the seed corpus this is deterministic (what CI runs)
# Caps on every input (the per-input size cap is in each target, fuzz_target.hpp): 10 s (-timeout),
# 1024 MB of RSS (-rss_limit_mb), 256 MB in one allocation (-malloc_limit_mb). Exit status 1 when any
# target failed.
set -euo pipefail
here=$(cd "$(dirname "$0")" && pwd)
build=${1:?usage: campaign.sh BUILD OUT (--seconds S | --runs N) [TARGET...]}
out=${2:?usage: campaign.sh BUILD OUT (--seconds S | --runs N) [TARGET...]}
shift 2
budget=()
case "${1:-}" in
  --seconds) budget=(-max_total_time="$2"); shift 2 ;;
  --runs) budget=(-runs="$2" -seed=1); shift 2 ;;
  *) echo "campaign.sh: expected --seconds S or --runs N, found '${1:-}'" >&2; exit 2 ;;
esac
targets=("$@")
if [ ${#targets[@]} -eq 0 ]; then
  mapfile -t targets < <(grep -E '^[a-z]' "$here/seed_sources.txt" | awk '{print $1}')
fi

# The targets that read a path write each input to a scratch file: on tmpfs where there is one.
if [ -z "${TMPDIR:-}" ] && [ -d /dev/shm ] && [ -w /dev/shm ]; then export TMPDIR=/dev/shm; fi
mkdir -p "$out/logs"
[ -d "$out/corpus" ] || "$here/corpus.sh" "$out/corpus"
results="$out/results.tsv"
printf 'target\tseconds\texecutions\texec_per_s\tedges\tfeatures\tcorpus\tpeak_rss_mb\tfailures\n' > "$results"
failed=0
for target in "${targets[@]}"; do
  binary="$build/tests/fuzz/fuzz_$target"
  [ -x "$binary" ] || { echo "campaign.sh: $binary: not built (cmake --build $build --target quadtune_fuzz)" >&2; exit 2; }
  mkdir -p "$out/corpus/$target" "$out/artifacts/$target"
  log="$out/logs/$target.log"
  start=$(date +%s.%N)
  status=0
  "$binary" "${budget[@]}" -timeout=10 -rss_limit_mb=1024 -malloc_limit_mb=256 -print_final_stats=1 \
    -dict="$here/dict/$target.dict" -artifact_prefix="$out/artifacts/$target/" \
    "$out/corpus/$target" > "$log" 2>&1 || status=$?
  seconds=$(awk -v a="$start" -v b="$(date +%s.%N)" 'BEGIN { print b - a }')
  executions=$(sed -n 's/^stat::number_of_executed_units: *//p' "$log" | tail -n1)
  peak_rss=$(sed -n 's/^stat::peak_rss_mb: *//p' "$log" | tail -n1)
  edges=$(grep -o 'cov: [0-9]*' "$log" | tail -n1 | awk '{print $2}')
  features=$(grep -o 'ft: [0-9]*' "$log" | tail -n1 | awk '{print $2}')
  corpus=$(find "$out/corpus/$target" -type f | wc -l)
  failures=$(find "$out/artifacts/$target" -type f \( -name 'crash-*' -o -name 'leak-*' -o -name 'timeout-*' -o -name 'oom-*' \) | wc -l)
  exec_per_s=$(awk -v n="${executions:-0}" -v s="$seconds" 'BEGIN { printf "%.0f", n / s }')
  printf '%s\t%.0f\t%s\t%s\t%s\t%s\t%s\t%s\t%s\n' "$target" "$seconds" "${executions:-?}" "$exec_per_s" \
    "${edges:-?}" "${features:-?}" "$corpus" "${peak_rss:-?}" "$failures" >> "$results"
  if [ "$status" -ne 0 ] || [ "$failures" -ne 0 ]; then
    failed=1
    echo "campaign.sh: $target: FAILED (exit $status; $log; inputs in $out/artifacts/$target)" >&2
    grep -m3 -E '^(==[0-9]+==ERROR|SUMMARY|.*runtime error)' "$log" >&2 || true
  fi
done
column -t -s $'\t' "$results" 2>/dev/null || cat "$results"
exit "$failed"
