#!/usr/bin/env bash
# A full disk during a tune (a file-size limit on the process, ulimit -f): a clear one-line error and a
# non-zero exit, none of the named outputs written, and a checkpoint that --resume continues to the
# uninterrupted result (issue 13, "Faults").
# Usage: tests/faults/disk_full.sh [QUADTUNE=build/quadtune]
set -euo pipefail
quadtune=${1:-build/quadtune}
work=$(mktemp -d)
trap 'rm -rf "$work"' EXIT
args=(--budget 60 --quiet)

"$quadtune" tune "${args[@]}" --out "$work/reference" > /dev/null
set +e
(ulimit -f 4; exec "$quadtune" tune "${args[@]}" --out "$work/full") 2> "$work/err.txt"
code=$?
set -e
fail() { echo "disk_full: $*" >&2; exit 1; }
[ "$code" -eq 1 ] || fail "expected exit 1 at the 4 KiB limit, found $code: $(cat "$work/err.txt")"
[ "$(wc -l < "$work/err.txt")" -eq 1 ] || fail "expected one line on stderr, found: $(cat "$work/err.txt")"
grep -q "checkpoint.csv: expected a complete write of the checkpoint, found a write error" "$work/err.txt" ||
  fail "unexpected message: $(cat "$work/err.txt")"
for output in gains.yaml summary.json manifest.yaml before_after.csv; do
  [ ! -e "$work/full/$output" ] || fail "$output was written although the run failed"
done
"$quadtune" tune "${args[@]}" --out "$work/full" --resume > /dev/null
cmp -s "$work/full/gains.yaml" "$work/reference/gains.yaml" || fail "the resumed gains differ from the uninterrupted run's"
echo "disk_full: at the 4 KiB limit: exit 1 with '$(cat "$work/err.txt")'; no output written; --resume gave the uninterrupted gains"
