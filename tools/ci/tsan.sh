#!/usr/bin/env bash
# CI: the threaded tests under ThreadSanitizer (the `tsan` preset): the engine's tests (control and
# audio threads meet in SPSC queues, the plan exchange and the loader's streams), the C API with its
# null-output engines and the game-session soak (short form), and the stress tests. The rt binary
# interposes malloc and locks, which does not mix with TSan's runtime: it stays in the release build.
set -euo pipefail
cd "$(dirname "$0")/../.."

cmake --preset tsan > /dev/null
cmake --build --preset tsan
# gcc 12's TSan needs a fixed address layout on kernels with high mmap entropy.
run() { setarch "$(uname -m)" -R "$@"; }
export TSAN_OPTIONS="halt_on_error=1:second_deadlock_stack=1:suppressions=$PWD/tests/tsan.supp"
bin=build/tsan/tests
for t in "segue_core_tests [engine]" "segue_capi_tests" "segue_stress_tests"; do
  set -- $t
  echo "== tsan: $*"
  run "$bin/$1" "${@:2}" > "build/tsan/$1.log" 2>&1 || { tail -80 "build/tsan/$1.log"; exit 1; }
  tail -2 "build/tsan/$1.log"
done
echo "tsan: all passed"
