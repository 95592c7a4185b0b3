#!/usr/bin/env bash
# target-boot.sh - boot smoke test of the bootloader and the drive images on a
# QEMU board (each target file's BOOT_MACHINE: netduinoplus2, an STM32F405,
# for stm32f405-f32; netduino2, an STM32F205 with its Cortex-M3, for
# stm32f205-q16): the bootloader (haac-boot.elf) in sectors 0-1 and the
# signed image (haac-drive.himg, `haac image slot`) in the slots, four ways:
#   slot-a          slot A alone, confirmed: the bootloader starts slot A
#   slot-b          slot B alone: it starts slot B
#   b-on-trial      A confirmed, B newer and not confirmed: B on trial
#   b-corrupt       A confirmed, B newer with a flipped bit: A, "does not verify"
# Then the image must print its banner on USART1, report the clock tree and
# its peripherals, its node, protocol and parameters' source (BootInfo), its
# slot, reach the main loop and print a status line from it (which needs the
# tick and time-base timers running).
#
#   bash mk/target-boot.sh QEMU HAAC NAME=MACHINE=DIR...
#
# QEMU lacks RCC, bxCAN, IWDG, GPIO and the flash interface on both boards,
# so the expected report shows the clock fallback and the CAN timeout
# (docs/mcu.md); a word the bootloader programs is not kept. Each run is
# stopped after the status line or 20 s.
set -u
qemu=$1; shift
haac=$1; shift
fail=0
tmp=$(mktemp -d "${TMPDIR:-/tmp}/haac-boot.XXXXXX")
trap 'rm -rf "$tmp"' EXIT
for spec in "$@"; do
    name=${spec%%=*}
    rest=${spec#*=}
    machine=${rest%%=*}
    dir=${rest#*=}
    himg=$dir/haac-drive.himg
    "$haac" image slot "$himg" --slot A --out "$tmp/a.bin" || fail=1
    "$haac" image slot "$himg" --slot B --out "$tmp/b.bin" || fail=1
    "$haac" image slot "$himg" --slot B --seq 2 --pending --out "$tmp/b-trial.bin" || fail=1
    "$haac" image slot "$himg" --slot B --seq 2 --corrupt --out "$tmp/b-bad.bin" || fail=1
    for case in slot-a slot-b b-on-trial b-corrupt; do
        A="-device loader,file=$tmp/a.bin,addr=0x08010000"
        case $case in
        slot-a) load="$A"; want_slot=A; want_why="confirmed" ;;
        slot-b) load="-device loader,file=$tmp/b.bin,addr=0x08080000"; want_slot=B; want_why="confirmed" ;;
        b-on-trial) load="$A -device loader,file=$tmp/b-trial.bin,addr=0x08080000"; want_slot=B; want_why="on trial" ;;
        b-corrupt) load="$A -device loader,file=$tmp/b-bad.bin,addr=0x08080000"; want_slot=A
                   want_why="reverted: the new image does not verify" ;;
        esac
        log=$tmp/log
        rm -f "$log"
        # shellcheck disable=SC2086
        "$qemu" -M "$machine" -nographic -monitor none -serial "file:$log" -kernel "$dir/haac-boot.elf" $load \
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
        echo "---- $name $case on $machine (USART1):"
        sed -n '1,6p' "$log.txt"
        missing=()
        grep -q '^haac-boot STM32F[24]05, board id ' "$log.txt" || missing+=("bootloader banner")
        grep -q "^boot: starting slot $want_slot, version [0-9.]*, $want_why\$" "$log.txt" ||
            missing+=("bootloader: slot $want_slot, $want_why")
        grep -q '^haac-drive STM32F[24]05 \(f32\|q16\) build' "$log.txt" || missing+=("banner")
        grep -q '^clock: ' "$log.txt" || missing+=("clock report")
        grep -q '^can: ' "$log.txt" || missing+=("CAN report")
        grep -q '^accel: ' "$log.txt" || missing+=("accelerometer report")
        grep -q '^app: OK' "$log.txt" || missing+=("application start")
        grep -q '^boot: node [0-9]*, \(DBC\|CANopen\), parameters: ' "$log.txt" || missing+=("boot info (node, protocol, parameters)")
        grep -q "^firmware: slot $want_slot, version " "$log.txt" || missing+=("the image's own slot report")
        grep -q '^main loop' "$log.txt" || missing+=("main loop")
        grep -q '^status: ' "$log.txt" || missing+=("status line from the main loop")
        grep -q '^FAULT' "$log.txt" && missing+=("no fault")
        if [ ${#missing[@]} -eq 0 ]; then
            echo "boot $name $case: ok"
        else
            echo "boot $name $case: FAILED, missing: ${missing[*]}"
            fail=1
        fi
    done
done
exit $fail
