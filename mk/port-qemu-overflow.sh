#!/usr/bin/env bash
# port-qemu-overflow.sh - the stack-overflow scenario on the emulated MCU:
# the target's BOOT_MACHINE (mk/targets/<name>.mk; it must model the very
# chip, BOOT_MACHINE_EXACT, as netduinoplus2 does the STM32F405) models the
# core's HardFault escalation and lockup (a fault inside the HardFault
# handler ends QEMU with "Lockup"). The image (mk/port.mk) overflows its main
# stack on its first boot. Expected: the fault entry switches EN_GATE off
# (seen as QEMU's log of the write of the board's reset bit to its port's
# BSRR, board.h's BOARD_EN_GATE_*_LIT, the first access to that port after
# the exception), its C part runs on the fault stack and records the fault,
# the core resets, and the image boots into a latched FAULT(HardFault).
#
#   bash mk/port-qemu-overflow.sh QEMU TARGET ELF     (writes $PORT_SCENARIOS_JSON)
set -u
qemu=$1
target=$2
elf=$3
out=${PORT_SCENARIOS_JSON:-/dev/null}
here=$(cd "$(dirname "$0")" && pwd)
machine=$(python3 "$here/targets.py" get "$target" BOOT_MACHINE)
board=$(python3 "$here/targets.py" get "$target" BOARD)
chip=$(python3 "$here/targets.py" get "$target" CHIP)
board_h="$here/../firmware/boards/$board/board.h"
if [ -z "$machine" ] || [ "$machine" = none ] || [ ! -f "$board_h" ]; then
    echo "port-qemu-overflow: target $target has no boot machine or no board.h ($board_h)" >&2
    exit 1
fi
dir=$(mktemp -d "${TMPDIR:-/tmp}/haac-ovf.XXXXXX")
: >"$dir/uart"
"$qemu" -M "$machine" -nographic -monitor none -serial "file:$dir/uart" -d unimp,int -D "$dir/trace" \
    -kernel "$elf" </dev/null >"$dir/qemu.out" 2>&1 &
pid=$!
for _ in $(seq 1 150); do
    if tr -d '\r' <"$dir/uart" 2>/dev/null | grep -q '^status: '; then break; fi
    if ! kill -0 "$pid" 2>/dev/null; then break; fi
    sleep 0.1
done
kill "$pid" 2>/dev/null
wait "$pid" 2>/dev/null
tr -d '\r' <"$dir/uart" >"$dir/uart.txt"
python3 - "$dir" "$out" "$board_h" "$chip" "$machine" <<'PY'
import json, os, re, sys
d, out, board_h, chip, machine = sys.argv[1:6]
# the board's EN_GATE: its port's BSRR and the pin's reset bit
lit = {k: int(v, 16) for k, v in re.findall(r"#define BOARD_EN_GATE_(BSRR|OFF)_LIT (0x[0-9a-fA-F]+)",
                                            open(board_h).read())}
port = "GPIO" + chr(ord("A") + (lit["BSRR"] - 0x40020000) // 0x400)
bsrr_off = lit["BSRR"] & 0x3FF
chip_name = chip.upper()
uart = open(os.path.join(d, "uart.txt"), errors="replace").read()
trace = open(os.path.join(d, "trace"), errors="replace").read() if os.path.exists(os.path.join(d, "trace")) else ""
qemu = open(os.path.join(d, "qemu.out"), errors="replace").read()
lockup = "Lockup" in qemu or "Lockup" in trace
# the first access to EN_GATE's port after the first exception the fault took
first_exc = trace.find("Taking exception")
after = trace[first_exc:] if first_exc >= 0 else ""
m = re.search(port + r": unimplemented device (write|read)\s*\(size 4, offset 0x([0-9a-f]+)(?:, value 0x([0-9a-f]+))?",
              after)
gate_first = bool(m and m.group(1) == "write" and int(m.group(2), 16) == bsrr_off and m.group(3) and
                  int(m.group(3), 16) == lit["OFF"])
fault_line = re.search(r"^FAULT: .*$", uart, re.M)
boots = len(re.findall(r"^haac-drive " + chip_name, uart, re.M))
prev = re.search(r"^previous fault: .*$", uart, re.M)
latched = re.search(r"^app: latched FAULT from the previous run \(HardFault\)", uart, re.M)
status = re.search(r"^status: state (\w+)", uart, re.M)
observed = ("%s; EN_GATE off in the first %s access after the exception: %s; %s; boots %d; %s; %s; status state %s" % (
    "QEMU LOCKUP (a fault inside the HardFault handler)" if lockup else "no lockup", port,
    "yes" if gate_first else "no", fault_line.group(0) if fault_line else "no fault report", boots,
    prev.group(0) if prev else "no fault record after the reset",
    "latched FAULT(HardFault)" if latched else "no latched fault", status.group(1) if status else "-"))
ok = (not lockup and gate_first and fault_line is not None and "stack overflow" in fault_line.group(0) and
      boots >= 2 and prev is not None and latched is not None and status is not None and status.group(1) == "FAULT")
row = {"name": "stack-overflow-safe-state",
       "expected": "main stack overflow on the emulated " + chip_name + " (QEMU " + machine + "): EN_GATE off before any C code, the "
                   "handler on its own stack records the fault and resets, the drive boots into a latched "
                   "FAULT(HardFault); no lockup",
       "observed": observed, "pass": ok}
print("scenario %-36s %s\n  expected: %s\n  observed: %s" % (row["name"], "PASS" if ok else "FAIL",
                                                           row["expected"], observed))
with open(out, "w") as f:
    json.dump({"scenarios": [row]}, f, indent=1)
sys.exit(0 if ok else 1)
PY
rc=$?
rm -rf "$dir"
exit $rc
