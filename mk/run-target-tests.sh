#!/usr/bin/env bash
# run-target-tests.sh - run cross-built cmocka test programs on QEMU's
# emulated Cortex-M boards through semihosting, two at a time (the machine
# has two cores), and fail if any test program fails, faults or hangs.
#
#   bash mk/run-target-tests.sh QEMU MACHINE:ELF...
#
# Each program's exit status comes from SYS_EXIT_EXTENDED (mps2_start.c):
# cmocka's failure count, or 3 for a fault. A program still running after
# TARGET_TEST_TIMEOUT seconds (default 900: the closed-loop test takes 40 s
# on an idle core, 370 s on a loaded one; the limit catches hangs) counts as failed. The output of
# each program is printed whole, in the order given, then one summary line.
set -u
qemu=$1; shift
timeout_s=${TARGET_TEST_TIMEOUT:-900}
jobs=${TARGET_TEST_JOBS:-2}
logdir=$(mktemp -d "${TMPDIR:-/tmp}/haac-target-test.XXXXXX")
trap 'rm -rf "$logdir"' EXIT

run_one() { # index machine elf
    local i=$1 machine=$2 elf=$3 rc start end
    start=$(date +%s.%N)
    timeout --foreground "$timeout_s" "$qemu" -M "$machine" -nographic -monitor none \
        -serial none -semihosting-config enable=on,target=native -kernel "$elf" \
        >"$logdir/$i.log" 2>&1 </dev/null
    rc=$?
    end=$(date +%s.%N)
    echo "$rc $(awk -v a="$start" -v b="$end" 'BEGIN{printf "%.1f", b-a}')" >"$logdir/$i.rc"
}

# the long closed-loop runs (TARGET_TEST_SLOW, a pattern) start first, so
# that they overlap each other instead of ending the run alone
slow=${TARGET_TEST_SLOW:-fixed_vs_float}
args=("$@")
order=()
for i in "${!args[@]}"; do case ${args[$i]} in *$slow*) order+=("$i");; esac; done
for i in "${!args[@]}"; do case ${args[$i]} in *$slow*) ;; *) order+=("$i");; esac; done
for i in "${order[@]}"; do
    arg=${args[$i]}
    run_one "$i" "${arg%%:*}" "${arg#*:}" &
    while [ "$(jobs -rp | wc -l)" -ge "$jobs" ]; do
        wait -n 2>/dev/null || true
    done
done
wait

pass=0; fail=0; failed=()
i=0
for arg in "$@"; do
    machine=${arg%%:*}
    elf=${arg#*:}
    read -r rc secs <"$logdir/$i.rc"
    echo "---- $machine: $(basename "$elf") (${secs} s, exit $rc)"
    cat "$logdir/$i.log"
    if [ "$rc" -eq 0 ]; then
        pass=$((pass + 1))
    else
        fail=$((fail + 1))
        case $rc in
            124) why="timeout after ${timeout_s} s";;
            3) why="fault";;
            *) why="exit $rc";;
        esac
        failed+=("$machine $(basename "$elf"): $why")
    fi
    i=$((i + 1))
done
echo "target tests (qemu): $pass binaries passed, $fail failed"
if [ "$fail" -ne 0 ]; then
    printf '  failed: %s\n' "${failed[@]}"
    exit 1
fi
