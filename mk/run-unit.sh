#!/usr/bin/env bash
# Run cmocka unit-test binaries; print one summary line; fail if any failed.
set -u
cc="$1"; shift
pass=0; fail=0; failed=()
for t in "$@"; do
    if "$t"; then pass=$((pass + 1)); else fail=$((fail + 1)); failed+=("$t"); fi
done
echo "unit tests ($cc): $pass binaries passed, $fail failed"
if [ "$fail" -ne 0 ]; then
    printf '  failed: %s\n' "${failed[@]}"
    exit 1
fi
