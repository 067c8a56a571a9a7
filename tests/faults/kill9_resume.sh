#!/usr/bin/env bash
# kill -9 at random moments of a tune, then --resume: the result must be the uninterrupted run's, bit for
# bit, and no temporary file may be left after the resumed run (issue 13, "Faults").
# Usage: tests/faults/kill9_resume.sh [TRIALS=100] [SEED=1] [QUADTUNE=build/quadtune]
# Deterministic for the seed: the kill moments are drawn from bash's RANDOM seeded with it.
set -euo pipefail
trials=${1:-100}
RANDOM=${2:-1}
quadtune=${3:-build/quadtune}
work=$(mktemp -d)
trap 'rm -rf "$work"' EXIT
args=(--budget 60 --quiet)  # the default problem, about two seconds

"$quadtune" tune "${args[@]}" --out "$work/reference" > /dev/null
start=$(date +%s%N)
"$quadtune" tune "${args[@]}" --out "$work/timed" > /dev/null
run_ms=$(( ($(date +%s%N) - start) / 1000000 ))

same=0 before_checkpoint=0 differed=0 leftovers=0
for ((trial = 1; trial <= trials; ++trial)); do
  out="$work/trial"
  rm -rf "$out"
  delay_ms=$(( RANDOM % (run_ms + 1) ))
  "$quadtune" tune "${args[@]}" --out "$out" > /dev/null 2>&1 &
  pid=$!
  sleep "$(printf '%d.%03d' $((delay_ms / 1000)) $((delay_ms % 1000)))"
  kill -9 "$pid" 2> /dev/null || true
  wait "$pid" 2> /dev/null || true
  if [ -f "$out/checkpoint.csv" ]; then
    "$quadtune" tune "${args[@]}" --out "$out" --resume > /dev/null
  else  # killed before the checkpoint was created: nothing to resume, the run starts again
    before_checkpoint=$((before_checkpoint + 1))
    "$quadtune" tune "${args[@]}" --out "$out" --force > /dev/null
  fi
  if cmp -s "$out/gains.yaml" "$work/reference/gains.yaml"; then
    same=$((same + 1))
  else
    differed=$((differed + 1))
    echo "trial $trial (killed at ${delay_ms} ms): gains differ from the uninterrupted run" >&2
  fi
  if compgen -G "$out/.*.tmp-*" > /dev/null; then
    leftovers=$((leftovers + 1))
    echo "trial $trial (killed at ${delay_ms} ms): temporary files left: $(ls -a "$out" | grep tmp | tr '\n' ' ')" >&2
  fi
done
echo "kill9_resume: $trials trials over a ${run_ms} ms run: $same gave the uninterrupted gains, $differed differed," \
     "$before_checkpoint were killed before the checkpoint existed, $leftovers left temporary files"
[ "$differed" -eq 0 ] && [ "$leftovers" -eq 0 ]
