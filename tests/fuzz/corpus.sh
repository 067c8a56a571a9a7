#!/usr/bin/env bash
# Fills OUT/<target>/ with each fuzz target's seeds (seed_sources.txt, every file under a listed folder)
# and its committed regression inputs, each seed cut to MAX_SEED_BYTES (default 65536: the readers take a
# cut file as a log up to its last complete message, and small inputs keep the fuzzers fast). The seeds
# from ../shared are read from there, never copied into the repository.
# Usage: tests/fuzz/corpus.sh OUT [MAX_SEED_BYTES]
set -euo pipefail
here=$(cd "$(dirname "$0")" && pwd)
source_dir=$(cd "$here/../.." && pwd)
out=${1:?usage: corpus.sh OUT [MAX_SEED_BYTES]}
max_seed_bytes=${2:-65536}

grep -E '^[a-z]' "$here/seed_sources.txt" | while read -r target paths; do
  mkdir -p "$out/$target"
  for relative in $paths "tests/fuzz/regressions/$target"; do
    path="$source_dir/$relative"
    [ -e "$path" ] || continue
    find "$path" -type f | sort | while read -r file; do
      # one name per seed, stable across runs: the path below the source tree's parent, / as _
      name=$(realpath --relative-to="$source_dir/.." "$file" | tr '/' '_')
      head -c "$max_seed_bytes" "$file" > "$out/$target/$name"
    done
  done
  echo "corpus.sh: $target: $(find "$out/$target" -type f | wc -l) seeds" >&2
done
