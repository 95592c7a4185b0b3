#!/usr/bin/env bash
# target-boot.sh - boot smoke test of the drive images on a QEMU board (each
# target file's BOOT_MACHINE: netduinoplus2, an STM32F405, for stm32f405-f32;
# netduino2, an STM32F205 with its Cortex-M3, for stm32f205-q16): each image
# must print its banner on USART1, report
# the clock tree and its peripherals, its node, protocol and parameters' source
# (BootInfo), reach the main loop and print a status
# line from it (which needs the tick and time-base timers running).
#
#   bash mk/target-boot.sh QEMU NAME=MACHINE=ELF...
#
# QEMU lacks RCC, bxCAN, IWDG and GPIO models on both boards,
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
    grep -q '^boot: node [0-9]*, \(DBC\|CANopen\), parameters: ' "$log.txt" || missing+=("boot info (node, protocol, parameters)")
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
