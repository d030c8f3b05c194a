#!/usr/bin/env bash
# CI: the unit, stress and fuzz binaries built with AddressSanitizer + UndefinedBehaviorSanitizer
# (the `sanitize` preset) and run directly. The rt binary interposes malloc, which does not mix with
# ASan's allocator, so it runs in the release build only (docs/reliability.md).
set -euo pipefail
cd "$(dirname "$0")/../.."

cmake --preset sanitize > /dev/null
# The fuzz targets that exist in this configuration (segue_fuzz_<name>), from the generated build files.
targets=$(cmake --build --preset sanitize --target help) # (kept: grep -q in a pipe would SIGPIPE it)
fuzz_targets=$(sed -n 's/^\.\.\. \(segue_fuzz_[a-z-]*\).*/\1/p' <<< "$targets" | sort -u)
# The core unit tests and the stress tests; the music and plug-in code runs here through the fuzz
# targets. The music and plug-in test binaries add ~5 minutes to CI: run them with SEGUE_SANITIZE_ALL=1
# (docs/reliability.md).
test_targets="segue_core_tests segue_stress_tests"
if [[ "${SEGUE_SANITIZE_ALL:-0}" == 1 ]]; then
  for t in segue_music_tests segue_plugins_tests; do
    if grep -qx "\.\.\. $t" <<< "$targets"; then test_targets="$test_targets $t"; fi
  done
fi
cmake --build --preset sanitize --target $test_targets $fuzz_targets

export ASAN_OPTIONS=detect_leaks=1:abort_on_error=1:strict_string_checks=1
# Leaks inside third-party decoders on malformed input (libvorbis), not in Segue: docs/reliability.md.
export LSAN_OPTIONS=suppressions=$PWD/tests/fuzz/lsan.supp:print_suppressions=0
export UBSAN_OPTIONS=print_stacktrace=1:halt_on_error=1
bin=build/sanitize/tests
for t in $test_targets; do
  echo "== sanitize: $t"
  "$bin/$t" --order rand --rng-seed 1 > "build/sanitize/$t.log" 2>&1 || { tail -60 "build/sanitize/$t.log"; exit 1; }
  tail -2 "build/sanitize/$t.log"
done
for t in $fuzz_targets; do
  name=${t#segue_fuzz_}
  echo "== sanitize: $t (corpus and ${SEGUE_SANITIZE_MUTATIONS:-1500} mutations)"
  (cd build/sanitize && "tests/$t" --mutate "${SEGUE_SANITIZE_MUTATIONS:-1500}" --seed 1 "../../tests/fuzz/corpus/$name")
done
echo "sanitize: all passed"
