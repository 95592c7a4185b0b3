#!/usr/bin/env python3
"""run_qemu_hardfault.py - the post-mortem record after a HardFault on the
emulated MCU (scenario trace-post-mortem-after-hardfault, docs/port-bench.md).

The image (mk/port.mk: the drive's image with tests/port/qemu_hardfault.c, an
in-image host, in place of bxcan.c) runs control steps in RUN on the target's
BOOT_MACHINE, then a control step takes a HardFault (an undefined instruction
with interrupts masked, escalated). The script checks QEMU's exception log
(exception 3 taken from the tick's interrupt), the console of both boots, and, through QEMU's
monitor, the record's bytes in no-init RAM: the header's, the reason's and
every slot's check (its own CRC-32), k stepping by 1 up to the period before
the fault, and each period's torque equal to the Torque frame the host got.

    run_qemu_hardfault.py --qemu QEMU --nm NM TARGET ELF   (writes $PORT_SCENARIOS_JSON)
"""
import argparse
import json
import os
import re
import socket
import struct
import subprocess
import sys
import tempfile
import time
import zlib

sys.path.insert(0, os.path.join(os.path.dirname(os.path.abspath(__file__)), "..", "..", "mk"))
import targets  # noqa: E402

ROOT = os.path.join(os.path.dirname(os.path.abspath(__file__)), "..", "..")
PM_MAGIC = 0x4D505254  # trace.h TRACE_PM_MAGIC
PM_CHANNELS = 9  # k, then q, qdot, torque, s of 2 joints (trace.h TRACE_PM_CHANNELS)
FAULT_HARD = 7  # drive.h DRIVE_FAULT_HARD
REQ_BOOT = 8  # drive_trace.c REQ_BOOT
HFSR_FORCED = 1 << 30
CFSR_UNDEFINSTR = 1 << 16
WALL_LIMIT_S = 120.0


def symbol(nm, elf, name):
    """(address, size) of `name` in elf."""
    out = subprocess.run([nm, "-S", elf], check=True, stdout=subprocess.PIPE, text=True).stdout
    for line in out.splitlines():
        f = line.split()
        if len(f) == 4 and f[3] == name:
            return int(f[0], 16), int(f[1], 16)
    raise SystemExit("run_qemu_hardfault: no symbol %s in %s" % (name, elf))


def function_at(nm, elf, pc):
    """The name of the function of elf whose code holds pc, or "?"."""
    out = subprocess.run([nm, "-S", elf], check=True, stdout=subprocess.PIPE, text=True).stdout
    for line in out.splitlines():
        f = line.split()
        if len(f) == 4 and f[2] in "tT" and int(f[0], 16) & ~1 <= pc < (int(f[0], 16) & ~1) + int(f[1], 16):
            return f[3]
    return "?"


def monitor(path, command):
    """Send one command to QEMU's human monitor on the unix socket path."""
    s = socket.socket(socket.AF_UNIX, socket.SOCK_STREAM)
    s.settimeout(10.0)
    s.connect(path)
    s.recv(4096)
    s.sendall((command + "\n").encode())
    time.sleep(0.5)
    try:
        s.recv(65536)
    except socket.timeout:
        pass
    s.close()


def run(qemu, machine, elf, d, addr, size):
    """Boot elf until the second boot's main loop; save the record's bytes."""
    uart, mon, log = (os.path.join(d, n) for n in ("uart", "mon", "trace"))
    open(uart, "w").close()
    p = subprocess.Popen([qemu, "-M", machine, "-nographic", "-serial", "file:" + uart,
                          "-monitor", "unix:%s,server=on,wait=off" % mon, "-icount", "shift=0,sleep=off",
                          "-d", "int", "-D", log, "-kernel", elf],
                         stdin=subprocess.DEVNULL, stdout=subprocess.PIPE, stderr=subprocess.STDOUT)
    t0 = time.monotonic()
    text = ""
    while time.monotonic() - t0 < WALL_LIMIT_S and p.poll() is None:
        text = open(uart, errors="replace").read().replace("\r", "")
        if len(re.findall(r"^main loop$", text, re.M)) >= 2:
            break
        time.sleep(0.1)
    wall = time.monotonic() - t0
    pm = b""
    if p.poll() is None:
        dump = os.path.join(d, "pm.bin")
        monitor(mon, "stop")
        monitor(mon, 'pmemsave 0x%x %d "%s"' % (addr, size, dump))
        if os.path.exists(dump):
            pm = open(dump, "rb").read()
        monitor(mon, "quit")  # a clean exit writes out the -d log
    try:
        out = p.communicate(timeout=20)[0].decode(errors="replace")
    except subprocess.TimeoutExpired:
        p.kill()
        out = p.communicate()[0].decode(errors="replace")
    text = open(uart, errors="replace").read().replace("\r", "")
    trace = open(log, errors="replace").read() if os.path.exists(log) else ""
    return text, trace, out, pm, wall


def check_record(pm, slots):
    """The record's words: (observations, header/reason ok, [(k, seq, tau1, tau2)] oldest first, crc ok)."""
    if len(pm) < 24:
        return "no record bytes", False, [], 0
    magic, layout, period_us, header_check, reason, reason_check = struct.unpack_from("<6I", pm, 0)
    head_ok = magic == PM_MAGIC and header_check == zlib.crc32(pm[0:12])
    reason_ok = reason == FAULT_HARD and reason_check == (~(reason ^ magic) & 0xFFFFFFFF)
    good = []
    crc_ok = 0
    sw = 4 * (2 + PM_CHANNELS)
    for i in range(slots):
        off = 24 + i * sw
        if off + sw > len(pm):
            break
        w = struct.unpack_from("<%dI" % (2 + PM_CHANNELS), pm, off)
        if w[-1] == zlib.crc32(pm[off:off + sw - 4]):
            crc_ok += 1
            tau1, tau2 = (struct.unpack("<i", struct.pack("<I", x))[0] for x in w[1 + 5:1 + 7])
            good.append((w[0], w[1], tau1, tau2))
    good.sort()
    recs = [(k, seq, t1, t2) for seq, k, t1, t2 in good]
    obs = "header CRC %s, reason %d %s, period %d us, %d of %d slot CRCs right" % (
        "right" if head_ok else "WRONG", reason, "latched" if reason_ok else "NOT LATCHED", period_us, crc_ok, slots)
    return obs, head_ok and reason_ok, recs, crc_ok


def main():
    ap = argparse.ArgumentParser()
    ap.add_argument("--qemu", required=True)
    ap.add_argument("--nm", required=True)
    ap.add_argument("target")
    ap.add_argument("elf")
    a = ap.parse_args()
    t = targets.load()[targets.resolve(a.target)]
    machine, chip, slots = t["BOOT_MACHINE"], t["CHIP"].upper(), int(t["TRACE_PM_SLOTS"])
    regs = open(os.path.join(ROOT, "firmware", "drivers", "stm32", "stm32f4_regs.h")).read()
    tick_exc = 16 + int(re.search(r"#define IRQ_TIM2 (\d+)u", regs).group(1))
    addr, size = symbol(a.nm, a.elf, "port_pm")
    with tempfile.TemporaryDirectory(prefix="haac-hf.") as d:
        uart, trace, qout, pm, wall = run(a.qemu, machine, a.elf, d, addr, size)

    boots = uart.split("\nhaac-drive " + chip)
    first = boots[1] if len(boots) > 1 else ""
    second = boots[2] if len(boots) > 2 else ""
    torque = {int(i): (int(s), int(t1), int(t2)) for i, s, t1, t2 in
              re.findall(r"^qemu-host: torque (\d+) seq (\d+) tau1 (-?\d+) tau2 (-?\d+)$", first, re.M)}
    fault_at = re.search(r"^qemu-host: Torque frame (\d+) in RUN: the control step executes an undefined instruction",
                         first, re.M)
    fault_line = re.search(r"^FAULT: (\S+) pc (0x[0-9a-f]+) cfsr (0x[0-9a-f]+) hfsr (0x[0-9a-f]+).*$", first, re.M)
    prev = re.search(r"^previous fault: exception (\d+) .*$", second, re.M)
    latched = re.search(r"^app: latched FAULT from the previous run \(HardFault\)", second, re.M)
    pm_line = re.search(r"^boot: post-mortem record of fault (\d+), (\d+) periods$", second, re.M)
    ack = re.search(r"^qemu-host: TraceAck request %d result 0 post-mortem (\d+) value (\d+)$" % REQ_BOOT,
                    second, re.M)
    lockup = "Lockup" in qout or "Lockup" in trace
    # QEMU's log: the undefined instruction, then exception 3 taken, from the tick's interrupt
    m = re.search(r"Taking exception 1 \[(Undefined Instruction)\].*\n\.\.\.taking pending \S+ exception (\d+)", trace)
    before = trace[:m.start()] if m else ""
    active = re.findall(r"\.\.\.taking pending \S+ exception (\d+)", before)
    exc_ok = bool(m and m.group(2) == "3" and active and int(active[-1]) == tick_exc)

    rec_obs, head_ok, recs, crc_ok = check_record(pm, slots)
    ks = [r[0] for r in recs]
    k_steps = len(ks) > 0 and all(b == a + 1 for a, b in zip(ks, ks[1:]))
    n_fault = int(fault_at.group(1)) if fault_at else -1
    last_ok = len(ks) > 0 and ks[-1] == n_fault - 1
    tau_ok = len(recs) > 0 and all(torque.get(k) == (k & 0xFF, t1, t2) for k, _, t1, t2 in recs)
    fault_fn = function_at(a.nm, a.elf, int(fault_line.group(2), 16)) if fault_line else "?"
    m_periods = int(pm_line.group(2)) if pm_line else 0

    observed = "; ".join([
        "%s, %d boots, %.1f s wall (QEMU %s, -icount)" % ("QEMU LOCKUP" if lockup else "no lockup", len(boots) - 1,
                                                         wall, machine),
        "boot 1: %d Torque frames in RUN" % len(torque),
        fault_at.group(0).replace("qemu-host: ", "host: ") if fault_at else "no fault injected",
        "QEMU: %s, exception %s taken from exception %s (the tick: %d)" % (
            m.group(1), m.group(2), active[-1] if active else "-", tick_exc) if m else "QEMU: no undefined instruction",
        (fault_line.group(0) + " (pc in %s)" % fault_fn) if fault_line else "no FAULT line",
        prev.group(0) if prev else "no fault record after the reset",
        "latched FAULT(HardFault)" if latched else "no latched fault",
        pm_line.group(0) if pm_line else "NO post-mortem line at boot",
        "TraceAck(Boot) post-mortem %s value %s" % (ack.group(1), ack.group(2)) if ack else "no TraceAck(Boot)",
        "no-init RAM at 0x%08x: %s" % (addr, rec_obs),
        "records k %s..%s (%d), k steps by 1: %s, last k = the faulting period %d - 1: %s, "
        "torque and Seq = those of period k's Torque frame: %s" % (
            ks[0] if ks else "-", ks[-1] if ks else "-", len(ks), "yes" if k_steps else "no", n_fault,
            "yes" if last_ok else "no", "yes" if tau_ok else "no"),
    ])
    ok = (not lockup and exc_ok and fault_at is not None and n_fault > slots and len(torque) == n_fault + 1
          and fault_line is not None
          and fault_line.group(1) == "HardFault" and int(fault_line.group(4), 16) & HFSR_FORCED != 0
          and int(fault_line.group(3), 16) & CFSR_UNDEFINSTR != 0
          and prev is not None and prev.group(1) == "3" and latched is not None
          and pm_line is not None and int(pm_line.group(1)) == FAULT_HARD and m_periods > 0 and m_periods == slots
          and ack is not None and int(ack.group(1)) == FAULT_HARD and int(ack.group(2)) == m_periods
          and head_ok and crc_ok == slots and len(recs) == m_periods and k_steps and last_ok and tau_ok)
    row = {"name": "trace-post-mortem-after-hardfault",
           "expected": "on the emulated %s (QEMU %s), control steps in RUN, then a HardFault in a control step: the "
                       "core resets through the fault entry, the next boot says \"boot: post-mortem record of fault 7, "
                       "%d periods\" and sends TraceAck(Boot); in no-init RAM the header's, the reason's and "
                       "every slot's check right, k stepping by 1 to the period before the fault, each period's torque that of its "
                       "Torque frame" % (chip, machine, slots),
           "observed": observed, "pass": bool(ok), "target": a.target + "-qemu"}
    print("scenario %-36s %s\n  expected: %s\n  observed: %s" % (row["name"], "PASS" if ok else "FAIL",
                                                               row["expected"], observed))
    out = os.environ.get("PORT_SCENARIOS_JSON")
    if out:
        with open(out, "w") as f:
            json.dump({"scenarios": [row]}, f, indent=1)
    return 0 if ok else 1


if __name__ == "__main__":
    sys.exit(main())
