#!/usr/bin/env bash
# Long coverage-guided sessions, one target at a time (docs/reliability.md, "libFuzzer sessions"):
#
#   tools/fuzz/run-sessions.sh SECONDS [TARGET ...]     (default: every target built in build/fuzz)
#
# Each target runs SECONDS from its committed corpus with its dictionary (new inputs in a scratch folder),
# then the scratch folder is merged into tests/fuzz/corpus/<target> with -merge=1 (only inputs that add
# coverage are kept). Build first into build/fuzz (clang, -DSEGUE_FUZZ=ON: the commands in
# docs/reliability.md).
# The figures of each session are in build/fuzz/session-<target>.log; a crash leaves its input in
# build/fuzz/artifacts/.
set -euo pipefail
cd "$(dirname "$0")/../.."
seconds=$1
shift
build=build/fuzz
targets=("$@")
if [[ ${#targets[@]} -eq 0 ]]; then
  for t in "$build"/tests/segue_fuzz_*; do targets+=("${t##*/segue_fuzz_}"); done
fi
export ASAN_OPTIONS=detect_leaks=1:abort_on_error=1
export LSAN_OPTIONS=suppressions=$PWD/tests/fuzz/lsan.supp:print_suppressions=0
export UBSAN_OPTIONS=print_stacktrace=1:halt_on_error=1
mkdir -p "$build/artifacts"
for name in "${targets[@]}"; do
  bin="$build/tests/segue_fuzz_$name"
  scratch="$build/session-$name"
  rm -rf "$scratch" && mkdir -p "$scratch"
  dict=()
  [[ -f tests/fuzz/dict/$name.dict ]] && dict=(-dict="tests/fuzz/dict/$name.dict")
  echo "== $name: ${seconds} s"
  status=0
  "$bin" -max_total_time="$seconds" -timeout=10 -rss_limit_mb=2048 -print_final_stats=1 \
    -artifact_prefix="$build/artifacts/$name-" "${dict[@]}" "$scratch" "tests/fuzz/corpus/$name" \
    > "$build/session-$name.log" 2>&1 || status=$?
  grep -E '^#[0-9]+[[:space:]]+(INITED|DONE)|^stat::number_of_executed_units|^stat::peak_rss' "$build/session-$name.log" || true
  if [[ $status -ne 0 ]]; then
    echo "$name: exit $status (finding: see $build/session-$name.log and $build/artifacts/)"
    continue
  fi
  before=$(ls "tests/fuzz/corpus/$name" | wc -l)
  "$bin" -merge=1 "${dict[@]}" "tests/fuzz/corpus/$name" "$scratch" > "$build/merge-$name.log" 2>&1
  echo "$name: corpus $before -> $(ls "tests/fuzz/corpus/$name" | wc -l) inputs"
done
