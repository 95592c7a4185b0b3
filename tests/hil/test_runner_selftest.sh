#!/usr/bin/env bash
# tests/hil/test_runner_selftest.sh - the selftest of hil/run-with-vcan as a
# test entry point (for make / CI). Everything is in hil/vm/selftest.sh; it
# ends with "selftest: N passed, N failed" and exits non-zero on a failure.
# Takes ~2 min where the kernel has no vcan (five QEMU boots), seconds where
# it has. Arguments go through (e.g. --mode vm, -n 200, --no-timeout-test).
set -euo pipefail
cd "$(dirname "${BASH_SOURCE[0]}")/../.."
exec bash hil/vm/selftest.sh "$@"
