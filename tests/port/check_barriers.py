#!/usr/bin/env python3
"""check_barriers.py - the receive ring's consumer in the images' code: in
hal_can_recv (can_bxcan.o), a memory barrier (dmb) must come after the loads
of the ring's indices and before the first load from the slot, and another
before the slot is given back. A compiler may move a plain load of the slot
above the volatile load of head; only a barrier (an asm with a memory
clobber) forbids it, so the check reads the machine code, not the source.

    check_barriers.py --objdump OBJDUMP NAME=OBJECT...   (writes $PORT_SCENARIOS_JSON)

Criterion: every load before the first dmb uses the function's argument
registers as its base (the indices: [r0, #off]); the slot is addressed
through a computed register, so a load from it before the first dmb fails
the check; and there are at least two dmb.
"""
import argparse
import json
import os
import re
import subprocess
import sys

INSN = re.compile(r"^\s*[0-9a-f]+:\s+(\S+)\s*(.*)$")
LOAD = re.compile(r"^(ldr|ldm|ldrd|ldrb|ldrh|ldrsb|ldrsh)")


def check(objdump, obj):
    out = subprocess.run([objdump, "-d", "--no-show-raw-insn", obj], check=True, stdout=subprocess.PIPE,
                         text=True).stdout
    body = out.split("<hal_can_recv>:", 1)[1].split("\n\n", 1)[0].splitlines()
    insns = [m.groups() for m in map(INSN.match, body) if m]
    bases = {"r0", "r1"}  # the arguments, and registers copied from them
    dmbs = 0
    bad = []
    for mnem, ops in insns:
        if mnem.startswith("mov") and re.match(r"(r\d+|ip), (r0|r1)$", ops.split("@")[0].strip()):
            bases.add(ops.split(",")[0].strip())
        if mnem.startswith("dmb"):
            dmbs += 1
        elif LOAD.match(mnem) and dmbs == 0:
            base = re.search(r"\[(\w+)", ops) or re.match(r"(\w+)!?,", ops)
            reg = base.group(1) if base else "?"
            if reg not in bases and reg != "pc":
                bad.append("%s %s" % (mnem, ops.split("@")[0].strip()))
    return dmbs, bad


def main():
    ap = argparse.ArgumentParser()
    ap.add_argument("--objdump", default="arm-none-eabi-objdump")
    ap.add_argument("objects", nargs="+")
    a = ap.parse_args()
    rows = []
    for spec in a.objects:
        name, obj = spec.split("=", 1)
        dmbs, bad = check(a.objdump, obj)
        ok = dmbs >= 2 and not bad
        observed = "%s: %d dmb in hal_can_recv; loads from the slot before the first dmb: %s" % (
            name, dmbs, "; ".join(bad) if bad else "none")
        rows.append({"name": "can-rx-barrier", "target": name,
                     "expected": "the consumer of the receive ring reads the slot only after a barrier that "
                                 "follows its read of head, and gives it back after another (machine code)",
                     "observed": observed, "pass": ok})
        print("scenario %-36s %s\n  observed: %s" % ("can-rx-barrier", "PASS" if ok else "FAIL", observed))
    out = os.environ.get("PORT_SCENARIOS_JSON")
    if out:
        with open(out, "w") as f:
            json.dump({"scenarios": rows}, f, indent=1)
    sys.exit(0 if all(r["pass"] for r in rows) else 1)


if __name__ == "__main__":
    main()
