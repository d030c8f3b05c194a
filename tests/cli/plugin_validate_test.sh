#!/usr/bin/env bash
# `segue plugin validate` and `segue plugin list` on the command line: one row per test, exit status 0 only
# when every test passes (1 when one fails, 2 for bad options, 3 for a library that cannot be loaded).
# Usage: plugin_validate_test.sh SEGUE BUILTIN_PLUGIN_DIR TEST_PLUGIN_DIR
set -u
segue="$1"; builtins="$2"; fixtures="$3"
failures=0; checks=0

# expect STATUS PATTERN -- command...: the exit status must be STATUS and stdout+stderr must match PATTERN.
expect() {
  local want="$1" pattern="$2"; shift 3
  local out status
  out=$("$@" 2>&1); status=$?
  checks=$((checks + 1))
  if [ "$status" -ne "$want" ] || ! grep -qE -- "$pattern" <<<"$out"; then
    failures=$((failures + 1))
    printf 'FAIL: %s\n  wanted exit %s and /%s/, got exit %s:\n%s\n' "$*" "$want" "$pattern" "$status" "$out"
  fi
}

# A good built-in: every row passes, 15 rows (3 library tests + 12 for its one plug-in).
expect 0 "15 of 15 tests passed"                                 -- "$segue" plugin validate "$builtins/segue-filter.so" --strictness 2
expect 0 "^pass +org.segue.filter +latency"                      -- "$segue" plugin validate "$builtins/segue-filter.so" --strictness 2
# The NaN test plug-in: only `process` fails, with the reason, and the exit status says so.
expect 1 "^FAIL +org.segue.test.nan +process .*NaN or Inf output" -- "$segue" plugin validate "$fixtures/segue-test-nan.so" --strictness 2
expect 1 "14 of 15 tests passed"                                 -- "$segue" plugin validate "$fixtures/segue-test-nan.so" --strictness 2
expect 0 "1 of 1 tests passed"                                   -- "$segue" plugin validate "$fixtures/segue-test-nan.so" --test params
# A crash does not take the tool down: the row says which signal.
expect 1 "^FAIL +org.segue.test.crash +process .*signal 11"     -- "$segue" plugin validate "$fixtures/segue-test-crash.so" --strictness 1 --test process --test params
# The allocation is seen by the tool's interposer.
expect 1 "^FAIL +org.segue.test.alloc +realtime .*allocations"  -- "$segue" plugin validate "$fixtures/segue-test-alloc.so" --test realtime
# Bad options and paths.
expect 2 "strictness"                                            -- "$segue" plugin validate "$fixtures/segue-test-nan.so" --strictness 11
expect 2 "unknown test 'nope'"                                   -- "$segue" plugin validate "$fixtures/segue-test-nan.so" --test nope
expect 3 "no-such.so"                                            -- "$segue" plugin validate "$fixtures/no-such.so"
expect 1 "no plug-in with id 'org.segue.nope'"                   -- "$segue" plugin validate "$fixtures/segue-test-nan.so" --id org.segue.nope
# list: the test plug-ins appear from SEGUE_PLUGIN_PATH.
expect 0 "org.segue.test.probe +instrument"                      -- env SEGUE_PLUGIN_PATH="$fixtures" "$segue" plugin list

echo "$((checks - failures)) of $checks checks passed"
[ "$failures" -eq 0 ]
