#!/usr/bin/env bash
# Minimises committed corpora (tests/fuzz/corpus/<target>) with libFuzzer's -merge=1, keeping them small:
# the named inputs (seed-* from tools/fuzz/seed-corpora.py, finding-* reproducers, the hand-made files)
# are always kept; of the inputs the sessions found (named by their SHA-1), only those that add coverage
# edges to them are kept (-use_counters=0: edges, not hit counts, or every loop count would stay).
#
#   tools/fuzz/minimise-corpus.sh [TARGET ...]      (default: every target built in build/fuzz)
set -euo pipefail
cd "$(dirname "$0")/../.."
build=build/fuzz
targets=("$@")
if [[ ${#targets[@]} -eq 0 ]]; then
  for t in "$build"/tests/segue_fuzz_*; do targets+=("${t##*/segue_fuzz_}"); done
fi
export LSAN_OPTIONS=suppressions=$PWD/tests/fuzz/lsan.supp:print_suppressions=0
for name in "${targets[@]}"; do
  corpus="tests/fuzz/corpus/$name"
  kept="$build/minimise-$name-kept"
  found="$build/minimise-$name-found"
  rm -rf "$kept" "$found" && mkdir -p "$kept" "$found"
  for f in "$corpus"/*; do
    if [[ $(basename "$f") =~ ^[0-9a-f]{40}$ ]]; then cp "$f" "$found/"; else cp "$f" "$kept/"; fi
  done
  before=$(ls "$corpus" | wc -l)
  "$build/tests/segue_fuzz_$name" -merge=1 -use_counters=0 "$kept" "$found" > "$build/minimise-$name.log" 2>&1
  rm -rf "$corpus" && mkdir -p "$corpus" && cp "$kept"/* "$corpus/"
  echo "$name: $before -> $(ls "$corpus" | wc -l) inputs, $(cat "$corpus"/* | wc -c) bytes"
done
