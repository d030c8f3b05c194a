#!/bin/bash
# Every Catch test name must be one ctest entry: catch_discover_tests builds a CMake list of the names, in
# which ';' separates and '[' ... ']' groups, so a name holding either would hide or split tests (it once
# folded about a hundred tests into one entry that ran nothing). Usage: check_test_names.sh BINARY...
status=0
for binary in "$@"; do
    bad=$("$binary" --list-test-names-only | grep -n '[][;]')
    if [ -n "$bad" ]; then
        echo "$(basename "$binary"): test names with '[', ']' or ';' (ctest cannot list them):"
        echo "$bad"
        status=1
    fi
    count=$("$binary" --list-test-names-only | grep -c .)
    echo "$(basename "$binary"): $count test names"
    [ "$count" -gt 0 ] || status=1
done
exit $status
