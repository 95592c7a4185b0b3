#!/usr/bin/env python3
"""check_fault_entry.py - the fault entry stub in the images' code: in
port_fault_entry (fault_entry.o), before the branch to C (port_fault_c) and
before any use of the stack, a store must write EN_GATE's reset bit to its
port's BSRR (the board's BOARD_EN_GATE_OFF_LIT and BOARD_EN_GATE_BSRR_LIT,
read from firmware/boards/<board>/board.h of the target NAME, mk/targets;
haac-servo: 0x10000000 to GPIOB_BSRR, 0x40020418), and MSP must be loaded
from the fault stack's top (__fault_stack_top). The QEMU scenario shows the
lockup is gone, but port_fault_c switches EN_GATE off too, so only the
machine code shows that the stub does it before any C.

    check_fault_entry.py --objdump OBJDUMP NAME=OBJECT...   (writes $PORT_SCENARIOS_JSON)
"""
import argparse
import json
import os
import re
import subprocess
import sys

sys.path.insert(0, os.path.join(os.path.dirname(os.path.abspath(__file__)), "..", "..", "mk"))
import targets  # noqa: E402

ROOT = os.path.join(os.path.dirname(os.path.abspath(__file__)), "..", "..")
INSN = re.compile(r"^\s*([0-9a-f]+):\s+(\S+)\s*(.*)$")
RELOC = re.compile(r"^\s*([0-9a-f]+):\s+R_ARM_\w+\s+(\S+)")


def en_gate(name):
    """(BSRR address, reset bit) of target `name`'s board."""
    board = targets.load()[targets.resolve(name)]["BOARD"]
    text = open(os.path.join(ROOT, "firmware", "boards", board, "board.h")).read()
    lit = {k: int(v, 16) for k, v in re.findall(r"#define BOARD_EN_GATE_(BSRR|OFF)_LIT (0x[0-9a-fA-F]+)", text)}
    return lit["BSRR"], lit["OFF"]


def check(objdump, obj, bsrr, off):
    out = subprocess.run([objdump, "-dr", "--no-show-raw-insn", obj], check=True, stdout=subprocess.PIPE,
                         text=True).stdout
    body = out.split("<port_fault_entry>:", 1)[1].split("\n\n", 1)[0].splitlines()
    words, relocs, insns = {}, {}, []
    for line in body:
        r = RELOC.match(line)
        if r:
            relocs[int(r.group(1), 16)] = r.group(2)
            continue
        m = INSN.match(line)
        if not m:
            continue
        addr, mnem, ops = int(m.group(1), 16), m.group(2), m.group(3)
        if mnem == ".word":
            words[addr] = int(ops.split()[0], 16)
        else:
            insns.append((addr, mnem, ops))
    regs = {}  # what each register holds: an int, or a symbol's address
    gate_off = msp_loaded = False
    before_c = []
    for addr, mnem, ops in insns:
        text = ops.split("@")[0].strip()
        lit = re.search(r"@ \(([0-9a-f]+) <", ops)
        if mnem.startswith("ldr") and "[pc" in text and lit:
            a = int(lit.group(1), 16)
            regs[text.split(",")[0].strip()] = relocs.get(a, words.get(a))
        elif re.match(r"movs?(\.w)?$|movw$", mnem) and "#" in text:
            imm = re.search(r"#(-?\d+)", text)
            regs[text.split(",")[0].strip()] = int(imm.group(1)) & 0xFFFFFFFF if imm else None
        elif mnem.startswith("str"):
            m = re.match(r"(\w+), \[(\w+)(?:, #(\d+))?\]$", text)
            if m and m.group(2) != "sp" and regs.get(m.group(2)) is not None and \
                    isinstance(regs.get(m.group(2)), int) and \
                    regs[m.group(2)] + int(m.group(3) or 0) == bsrr and regs.get(m.group(1)) == off:
                gate_off = True
            else:
                before_c.append("%s %s" % (mnem, text))
        elif mnem.startswith("msr") and text.upper().startswith("MSP"):
            msp_loaded = regs.get(text.split(",")[1].strip()) == "__fault_stack_top"
        elif mnem.startswith("push") or "sp" in re.split(r"[ ,\[\]{}!]+", text):
            before_c.append("%s %s" % (mnem, text))
        if re.match(r"b(l|lx|x|\.w|\.n)?$", mnem):
            return gate_off, msp_loaded, "port_fault_c" in ops, before_c
    return gate_off, msp_loaded, False, before_c


def main():
    ap = argparse.ArgumentParser()
    ap.add_argument("--objdump", default="arm-none-eabi-objdump")
    ap.add_argument("objects", nargs="+")
    a = ap.parse_args()
    rows = []
    for spec in a.objects:
        name, obj = spec.split("=", 1)
        bsrr, off = en_gate(name)
        gate_off, msp, to_c, other = check(a.objdump, obj, bsrr, off)
        ok = gate_off and msp and to_c and not other
        observed = ("%s: before the branch to %s: EN_GATE off (BSRR 0x%08x <- 0x%08x) %s, MSP <- "
                    "__fault_stack_top %s, other stores or stack use: %s" % (
                        name, "port_fault_c" if to_c else "C (not found)", bsrr, off, "yes" if gate_off else "no",
                        "yes" if msp else "no", "; ".join(other) if other else "none"))
        rows.append({"name": "fault-entry-before-c", "target": name,
                     "expected": "the fault entry switches EN_GATE off and loads MSP with the fault stack before "
                                 "any C code and any stack use (machine code)",
                     "observed": observed, "pass": ok})
        print("scenario %-36s %s\n  observed: %s" % ("fault-entry-before-c", "PASS" if ok else "FAIL", observed))
    out = os.environ.get("PORT_SCENARIOS_JSON")
    if out:
        with open(out, "w") as f:
            json.dump({"scenarios": rows}, f, indent=1)
    sys.exit(0 if all(r["pass"] for r in rows) else 1)


if __name__ == "__main__":
    main()
