#!/usr/bin/env python3
"""qemu_profile.py - where the instructions of one control step go, on the
emulated Cortex-M, by function.

    qemu_profile.py --qemu Q --machine M --elf bench_prof.elf --entry ctrl_step_f32
                    [--caller main,run_kind,backend_step] [--skip 4] [--json out.json]

Runs the profiling build of the benchmark (HAAC only, a few steps) under
QEMU with `-d in_asm,exec,nochain`: in_asm gives every translation block's
instructions once, exec logs every block executed with its guest PC and
symbol. A step is the run of blocks from the first block of --entry up to
the next block of --caller (the benchmark loop): everything in between
belongs to that step, callees included. Instructions per block x executions,
summed per function and averaged over the steps after the first --skip
(start-up transient), give the profile. Without -icount, TCG executes the
same instructions; only block boundaries differ, which does not change the
sums.
"""
import argparse
import collections
import json
import os
import re
import subprocess
import sys
import tempfile

TRACE = re.compile(r"^Trace \d+: \S+ \[[0-9a-f]+/([0-9a-f]+)/[0-9a-f]+/[0-9a-f]+\] (\S*)")
INSN = re.compile(r"^0x([0-9a-f]+):\s")


def main():
    ap = argparse.ArgumentParser()
    ap.add_argument("--qemu", default="qemu-system-arm")
    ap.add_argument("--machine", required=True)
    ap.add_argument("--elf", required=True)
    ap.add_argument("--entry", required=True)
    ap.add_argument("--caller", default="main,run_kind,backend_step",
                    help="comma-separated functions that end a step when reached")
    ap.add_argument("--skip", type=int, default=4)
    ap.add_argument("--json")
    a = ap.parse_args()

    with tempfile.TemporaryDirectory() as td:
        log = os.path.join(td, "qemu.log")
        subprocess.run([a.qemu, "-M", a.machine, "-nographic", "-monitor", "none", "-serial", "none",
                        "-semihosting-config", "enable=on,target=native",
                        "-d", "in_asm,exec,nochain", "-D", log, "-kernel", a.elf],
                       check=True, stdout=subprocess.DEVNULL, timeout=300)
        tb_len = {}
        steps = []
        cur = None
        in_tb = None
        callers = set(a.caller.split(","))
        with open(log, errors="replace") as f:
            for line in f:
                if line.startswith("IN:"):
                    in_tb = []
                    continue
                if in_tb is not None:
                    m = INSN.match(line)
                    if m:
                        in_tb.append(int(m.group(1), 16))
                        continue
                    if in_tb:
                        tb_len[in_tb[0]] = len(in_tb)
                    in_tb = None
                m = TRACE.match(line)
                if not m:
                    continue
                pc = int(m.group(1), 16)
                sym = m.group(2) or "?"
                if cur is None:
                    if sym == a.entry:
                        cur = collections.Counter()
                    else:
                        continue
                elif sym.split(".")[0] in callers:
                    steps.append(cur)
                    cur = None
                    continue
                cur[(sym, pc)] += 1
    if len(steps) <= a.skip:
        sys.exit("qemu_profile: only %d steps traced" % len(steps))
    used = steps[a.skip:]
    per_fn = collections.Counter()
    for st in used:
        for (sym, pc), n in st.items():
            if pc not in tb_len:
                sys.exit("qemu_profile: block 0x%x has no in_asm record" % pc)
            per_fn[sym] += n * tb_len[pc]
    total = sum(per_fn.values()) / len(used)
    rows = [(fn, c / len(used)) for fn, c in per_fn.most_common()]
    out = {"machine": a.machine, "entry": a.entry, "steps": len(used), "total": total,
           "functions": [{"function": fn, "instructions": round(c, 1),
                          "share": round(c / total, 4)} for fn, c in rows]}
    print("PROFILE machine=%s entry=%s steps=%d instructions/step=%.1f"
          % (a.machine, a.entry, len(used), total))
    for fn, c in rows:
        print("  %-36s %8.1f  %5.1f %%" % (fn, c, 100.0 * c / total))
    if a.json:
        with open(a.json, "w") as f:
            json.dump(out, f, indent=1)


if __name__ == "__main__":
    main()
