#!/usr/bin/env bash
# A `segue bench` command in its quick form checks its own workload: exit status 0 and "all N checks
# passed" with at least MIN_CHECKS checks, and no failed check. Times are never asserted.
# With EXPECT_STATUS 3, the run must fail its checks loudly instead (a workload that measures nothing),
# with PATTERN in its output.
# Usage: bench_test.sh SEGUE MIN_CHECKS EXPECT_STATUS PATTERN -- bench ARGS...
set -u
segue="$1"; min_checks="$2"; want="$3"; pattern="$4"; shift 5
out=$("$segue" "$@" 2>&1); status=$?
printf '%s\n' "$out"
if [ "$status" -ne "$want" ]; then
  printf 'FAIL: segue %s: exit %s, wanted %s\n' "$*" "$status" "$want"; exit 1
fi
if ! grep -qE -- "$pattern" <<<"$out"; then
  printf 'FAIL: segue %s: no /%s/ in the output\n' "$*" "$pattern"; exit 1
fi
if [ "$want" -eq 0 ]; then
  if grep -q "check FAILED" <<<"$out"; then printf 'FAIL: a check failed\n'; exit 1; fi
  # Checks are "  check ok ..." lines, or (banks, music) "ok: ..." in a table's check column.
  n=$(grep -cE '^  check ok|   ok: ' <<<"$out")
  if [ "$n" -lt "$min_checks" ]; then
    printf 'FAIL: %s checks, expected at least %s\n' "$n" "$min_checks"; exit 1
  fi
  printf 'PASS: %s checks\n' "$n"
fi
exit 0
