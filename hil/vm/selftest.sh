#!/usr/bin/env bash
# hil/vm/selftest.sh - prove hil/run-with-vcan: vcan up, cansend/candump,
# python-can and raw AF_CAN round trips inside; the exit status, a timeout,
# output streams and files written under build/ outside. Measures the boot
# time to the command and the round-trip times (docs/hil-vm.md).
#
# usage: hil/vm/selftest.sh [--mode auto|native|vm] [-n FRAMES] [--no-timeout-test]
# Ends with "selftest: N passed, N failed"; exit 0 only if none failed.
# Results: build/vm/selftest/ (summary.txt, roundtrip-<mode>.json, logs).
set -euo pipefail

here=$(cd "$(dirname "${BASH_SOURCE[0]}")" && pwd)
repo=$(cd "$here/../.." && pwd)
runner=$repo/hil/run-with-vcan
mode=auto
frames=1000
timeout_test=1
while [ $# -gt 0 ]; do
    case $1 in
        --mode) [ $# -ge 2 ] || { echo "selftest: --mode needs a value" >&2; exit 2; }; mode=$2; shift 2 ;;
        -n) [ $# -ge 2 ] || { echo "selftest: -n needs a value" >&2; exit 2; }; frames=$2; shift 2 ;;
        --no-timeout-test) timeout_test=0; shift ;;
        -h|--help) sed -n '2,9p' "${BASH_SOURCE[0]}" | sed 's/^# \{0,1\}//'; exit 0 ;;
        *) echo "selftest: unknown argument $1 (see --help)" >&2; exit 2 ;;
    esac
done

cd "$repo"
out=$repo/build/vm/selftest
rm -rf "$out"
mkdir -p "$out"
passed=0
failed=0
pass() { echo "selftest: ok   $1"; passed=$((passed + 1)); }
fail() { echo "selftest: FAIL $1${2:+: $2}"; failed=$((failed + 1)); }
now() { date +%s.%N; }
secs() { awk -v a="$1" -v b="$2" 'BEGIN { printf "%.1f", b - a }'; }

# Which way auto goes here (the runner's first line tells).
echo "selftest: runner $runner, --mode $mode"

# ---- 1. everything inside one run ----
# A C raw-socket timer, built here on the host (gcc), run inside.
if command -v "${CC:-gcc}" >/dev/null 2>&1; then
    "${CC:-gcc}" -O2 -Wall -Wextra -o "$out/can_rtt" "$here/can_rtt.c" \
        || fail "building hil/vm/can_rtt.c"
fi
export HAAC_SELFTEST_TOKEN="x y 'z' \"w\" \$v"
t0=$(now)
set +e
"$runner" --mode "$mode" --ifaces vcan0,vcan1 --verbose -- \
    bash hil/vm/selftest_inner.sh "$out" "$repo" "a b 'c' \"d\" \$e \\f" "$frames" \
    > "$out/inner.stdout" 2> "$out/inner.stderr"
rc=$?
set -e
t1=$(now)
sed 's/^/    /' "$out/inner.stdout"
path_line=$(grep -m1 -E '^vcan: (native|QEMU guest)' "$out/inner.stderr" || true)
echo "selftest: $path_line"
ran=$( case $path_line in *native*) echo native ;; *QEMU*) echo vm ;; *) echo unknown ;; esac )
if [ $rc -eq 0 ]; then
    pass "inside checks ($(grep -c '^ok ' "$out/inner.stdout") passed in $ran mode, $(secs "$t0" "$t1") s)"
else
    fail "inside checks (exit $rc)" "$(grep '^FAIL' "$out/inner.stdout" | tr '\n' ';')"
    grep -v -e '^vcan: qemu:' "$out/inner.stderr" | tail -n 30 | sed 's/^/    stderr: /'
fi
[ -n "$path_line" ] && pass "runner names its path" || fail "runner names its path" "no 'vcan: native|QEMU guest' line on stderr"
grep -qx selftest-stdout-marker "$out/inner.stdout" && ! grep -q selftest-stdout-marker "$out/inner.stderr" \
    && pass "CMD's stdout arrives on stdout" || fail "CMD's stdout arrives on stdout"
grep -qx selftest-stderr-marker "$out/inner.stderr" && ! grep -q selftest-stderr-marker "$out/inner.stdout" \
    && pass "CMD's stderr arrives on stderr" || fail "CMD's stderr arrives on stderr"
[ "$(cat "$out/written-inside" 2>/dev/null)" = "$ran" ] \
    && pass "file written inside is on the host" || fail "file written inside is on the host"

boot=$(sed -n 's/^vcan: timings: boot to command \([0-9.]*\) s.*/\1/p' "$out/inner.stderr")

# ---- 2. exit status through the runner; all output arrives ----
# 2.1 MB on stdout just before a failing exit: nothing may be lost at power-off.
set +e
"$runner" --mode "$mode" -- sh -c 'seq 1 300000; exit 7' > "$out/exit7.stdout" 2> "$out/exit7.stderr"; rc=$?
set -e
[ $rc -eq 7 ] && pass "failing command: exit 7 comes back" || fail "failing command: exit 7 comes back" "got $rc"
if [ "$(sha256sum < "$out/exit7.stdout")" = "$(seq 1 300000 | sha256sum)" ]; then
    pass "2.1 MB of stdout arrives complete"
else
    fail "2.1 MB of stdout arrives complete" "got $(wc -c < "$out/exit7.stdout") bytes, last line '$(tail -n 1 "$out/exit7.stdout")'"
fi
set +e
"$runner" --mode "$mode" -- /nonexistent/haac-command > "$out/exit127.log" 2>&1; rc=$?
set -e
[ $rc -eq 127 ] && pass "missing command: exit 127" || fail "missing command: exit 127" "got $rc"

# ---- 2b. the repository as the writable export (as make hil does) ----
if [ "$ran" = vm ]; then
    set +e
    HAAC_VM_RW=$repo "$runner" --mode vm -- sh -c \
        'touch build/vm/selftest/rw-repo && rm -f build/vm/selftest/rw-repo && ! touch .venv/.haac-probe 2>/dev/null' \
        > "$out/rw-repo.log" 2>&1; rc=$?
    set -e
    [ $rc -eq 0 ] && pass "HAAC_VM_RW=<repo>: repository writable, .venv read-only (cached)" \
        || fail "HAAC_VM_RW=<repo>" "exit $rc: $(tail -n 3 "$out/rw-repo.log" | tr '\n' ' ')"
fi

# ---- 3. a hanging command is killed by --timeout ----
if [ "$timeout_test" = 1 ]; then
    t0=$(now)
    set +e
    "$runner" --mode "$mode" --timeout 20 -- sleep 3600 > "$out/timeout.log" 2>&1; rc=$?
    set -e
    t1=$(now)
    el=$(secs "$t0" "$t1")
    if [ $rc -eq 124 ] && grep -q 'timeout' "$out/timeout.log" && awk -v e="$el" 'BEGIN { exit !(e < 60) }'; then
        pass "--timeout 20 on a hanging command: exit 124 after $el s"
    else
        fail "--timeout 20 on a hanging command" "exit $rc after $el s; $(tail -n 3 "$out/timeout.log" | tr '\n' ' ')"
    fi
fi

# ---- 4. usage errors; native refused where the kernel has no vcan ----
set +e
"$runner" --mode bogus -- true > "$out/usage.log" 2>&1; rc=$?
set -e
[ $rc -eq 2 ] && pass "bad --mode: exit 2" || fail "bad --mode: exit 2" "got $rc"
if [ "$ran" = vm ] && [ "$mode" != vm ]; then
    set +e
    "$runner" --mode native -- true > "$out/native.log" 2>&1; rc=$?
    set -e
    [ $rc -eq 2 ] && grep -q 'not available natively' "$out/native.log" \
        && pass "--mode native without kernel vcan: exit 2, says why" \
        || fail "--mode native without kernel vcan" "exit $rc: $(cat "$out/native.log")"
fi

# ---- measurements ----
{
    echo "path: $path_line"
    [ -n "$boot" ] && echo "boot to command: $boot s"
    if [ -f "$out/roundtrip-$ran.json" ]; then
        python3 - "$out/roundtrip-$ran.json" <<'EOF'
import json, sys
r = json.load(open(sys.argv[1]))
for key, label in (("python-can", "python-can send+receive"), ("raw", "raw AF_CAN send+receive (Python)")):
    v = r.get(key, {})
    if "median_us" in v:
        print(f"{label}: median {v['median_us']} us, p90 {v['p90_us']} us, max {v['max_us']} us ({v['n']} frames)")
c = r.get("clocks", {})
print(f"time.monotonic(): ok={c.get('ok')}, sleep(0.2) measured {c.get('sleep_0.2_monotonic_s')} s, "
      f"{c.get('monotonic_call_us')} us per call")
EOF
    fi
    if [ -f "$out/rtt-c-$ran.json" ]; then
        python3 - "$out/rtt-c-$ran.json" <<'EOF'
import json, sys
v = json.load(open(sys.argv[1]))
print(f"raw AF_CAN send+receive (C): median {v['median_us']} us, p90 {v['p90_us']} us, max {v['max_us']} us ({v['n']} frames)")
EOF
    fi
    echo "host load average: $(cut -d' ' -f1-3 /proc/loadavg) ($(nproc) cores)"
} | tee "$out/summary.txt" | sed 's/^/selftest: /'

echo "selftest: $passed passed, $failed failed"
[ "$failed" -eq 0 ]
