#!/usr/bin/env bash
# CI: a short coverage-guided libFuzzer session per fuzz target (docs/reliability.md, "libFuzzer sessions"):
# clang with -fsanitize=fuzzer,address,undefined (-DSEGUE_FUZZ=ON), only the fuzz targets built, each
# target run for SEGUE_FUZZ_SECONDS (default 10: CI stays under 40 minutes) from its committed corpus with its dictionary, one
# process at a time. New inputs go to a scratch folder (the tree is not touched); a crash, a sanitizer
# report, a leak or a timeout fails the run and leaves the input in build/fuzz-ci/artifacts/.
set -euo pipefail
cd "$(dirname "$0")/../.."

seconds=${SEGUE_FUZZ_SECONDS:-10}
build=build/fuzz-ci # (build/fuzz is the long sessions' build: tools/fuzz/run-sessions.sh)
if ! command -v clang++ > /dev/null; then
  echo "fuzz: clang++ not found (tools/bootstrap.sh installs clang and libclang-rt-14-dev)" >&2
  exit 1
fi
# -O1 with line tables: quicker to build than RelWithDebInfo, and stack traces still name the lines.
CC=clang CXX=clang++ cmake -S . -B "$build" -DSEGUE_FUZZ=ON -DCMAKE_BUILD_TYPE=RelWithDebInfo \
  -DCMAKE_C_FLAGS_RELWITHDEBINFO="-O1 -gline-tables-only" -DCMAKE_CXX_FLAGS_RELWITHDEBINFO="-O1 -gline-tables-only" \
  > /dev/null
targets=$(cmake --build "$build" --target help) # (kept: grep -q in a pipe would SIGPIPE it)
fuzz_targets=$(sed -n 's/^\.\.\. \(segue_fuzz_[a-z-]*\).*/\1/p' <<< "$targets" | sort -u)
cmake --build "$build" -j2 --target $fuzz_targets > "$build/fuzz-build.log" 2>&1 || { tail -40 "$build/fuzz-build.log"; exit 1; }

export ASAN_OPTIONS=detect_leaks=1:abort_on_error=1
export LSAN_OPTIONS=suppressions=$PWD/tests/fuzz/lsan.supp:print_suppressions=0
export UBSAN_OPTIONS=print_stacktrace=1:halt_on_error=1
mkdir -p "$build/artifacts"
for t in $fuzz_targets; do
  name=${t#segue_fuzz_}
  scratch="$build/corpus-$name"
  rm -rf "$scratch" && mkdir -p "$scratch"
  dict=()
  [[ -f tests/fuzz/dict/$name.dict ]] && dict=(-dict="tests/fuzz/dict/$name.dict")
  echo "== fuzz: $name (${seconds} s)"
  "$build/tests/$t" -max_total_time="$seconds" -timeout=10 -rss_limit_mb=2048 -print_final_stats=1 \
    -artifact_prefix="$build/artifacts/$name-" "${dict[@]}" "$scratch" "tests/fuzz/corpus/$name" \
    > "$build/fuzz-$name.log" 2>&1 || { tail -60 "$build/fuzz-$name.log"; exit 1; }
  grep -E '^#[0-9]+[[:space:]]+DONE' "$build/fuzz-$name.log" || true
done
echo "fuzz: all passed"
