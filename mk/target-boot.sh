#!/usr/bin/env bash
# target-boot.sh - boot smoke test of the drive images on a QEMU board (each
# target file's BOOT_MACHINE; netduinoplus2, an STM32F405, for both targets
# today): each image must print its banner on USART1, report
# the clock tree and its peripherals, reach the main loop and print a status
# line from it (which needs the tick and time-base timers running).
#
#   bash mk/target-boot.sh QEMU NAME=MACHINE=ELF...
#
# The stm32f205-q16 image (built for an STM32F205: same peripherals at the
# same addresses, Cortex-M3 code) runs on the F405 model's Cortex-M4, which
# executes the M3 instruction set; this checks start-up, vectors and the
# port, not M3-only behaviour. QEMU lacks RCC, bxCAN, IWDG and GPIO models,
# so the expected report shows the clock fallback and the CAN timeout
# (docs/mcu.md). Each run is stopped after the status line or 20 s.
set -u
qemu=$1; shift
fail=0
for spec in "$@"; do
    name=${spec%%=*}
    rest=${spec#*=}
    machine=${rest%%=*}
    elf=${rest#*=}
    log=$(mktemp "${TMPDIR:-/tmp}/haac-boot.XXXXXX")
    "$qemu" -M "$machine" -nographic -monitor none -serial "file:$log" -kernel "$elf" \
        </dev/null >/dev/null 2>&1 &
    pid=$!
    for _ in $(seq 1 200); do
        if grep -q '^status:' "$log" 2>/dev/null; then break; fi
        if ! kill -0 "$pid" 2>/dev/null; then break; fi
        sleep 0.1
    done
    kill "$pid" 2>/dev/null
    wait "$pid" 2>/dev/null
    tr -d '\r' <"$log" >"$log.txt"
    echo "---- $name on $machine (USART1):"
    sed -n '1,12p' "$log.txt"
    missing=()
    grep -q '^haac-drive STM32F[24]05 \(f32\|q16\) build' "$log.txt" || missing+=("banner")
    grep -q '^clock: ' "$log.txt" || missing+=("clock report")
    grep -q '^can: ' "$log.txt" || missing+=("CAN report")
    grep -q '^accel: ' "$log.txt" || missing+=("accelerometer report")
    grep -q '^app: OK' "$log.txt" || missing+=("application start")
    grep -q '^main loop' "$log.txt" || missing+=("main loop")
    grep -q '^status: ' "$log.txt" || missing+=("status line from the main loop")
    grep -q '^FAULT' "$log.txt" && missing+=("no fault")
    if [ ${#missing[@]} -eq 0 ]; then
        echo "boot $name: ok"
    else
        echo "boot $name: FAILED, missing: ${missing[*]}"
        fail=1
    fi
    rm -f "$log" "$log.txt"
done
exit $fail
