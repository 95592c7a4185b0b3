#!/usr/bin/env python3
"""stack_usage.py - worst-case stack of every interrupt handler of the drive
images, and of the whole main stack, from GCC's -fstack-usage files and the
image's call graph.

    stack_usage.py [--objdump X] [--nm X] [--hints FILE]... [--json out.json]
                   [--budget-isr TIM2_IRQHandler=1024] --target NAME=ELF:OBJDIR ...

Frames: each function's .su entry (exact, from the compiler; a "dynamic"
entry is an error). Functions without one (newlib, libgcc, assembly) get
their frame from the prologue in the disassembly (push/vpush/sub sp).
Edges: direct calls and tail branches (bl/b.w to another function's start)
from the disassembly of the linked image. Indirect calls (blx/bx rN): the
targets listed in the hints files for that caller (checked to be
address-taken functions), else every function whose address appears in a
literal pool or table of the image (conservative). Recursion is an error.

The worst case of an interrupt handler is its deepest call chain plus the
exception frame the core pushes on entry: 32 bytes (+4 alignment), or 104
(+4) on a core with an FPU, whose lazily-stacked floating-point context is
reserved on every entry from a context that used the FPU. The main-stack
total adds the deepest chain of Reset_Handler (start-up and main) and one
handler per preemption level (the levels of the target file,
mk/targets/<name>.mk: IRQ_PRIO and IRQ_HANDLERS, which the firmware's
priorities come from too; plus the fault's exception frame: the fault entry moves to a stack of its
own, .fault_stack, whose size is checked against the fault chain).
"""
import argparse
import collections
import glob
import json
import os
import re
import subprocess
import sys

import targets

FUNC = re.compile(r"^([0-9a-f]{8}) <([^>]+)>:$")
INSN = re.compile(r"^\s*([0-9a-f]+):\s+(\S+)(?:\s+(.*))?$")
BRANCH = re.compile(r"^b(eq|ne|cs|cc|mi|pl|vs|vc|hi|ls|ge|lt|gt|le|al|hs|lo)?(\.[nw])?$")
SYM_REF = re.compile(r"\b([0-9a-f]+) <([^>+]+)(?:\+0x[0-9a-f]+)?>")

FAULT_HANDLER = "port_fault_entry"


def run(cmd):
    return subprocess.run(cmd, check=True, stdout=subprocess.PIPE, text=True).stdout


def read_su(objdir):
    frames = {}
    for path in glob.glob(os.path.join(objdir, "**", "*.su"), recursive=True):
        with open(path) as f:
            for line in f:
                parts = line.rstrip("\n").split("\t")
                if len(parts) != 3:
                    continue
                name = parts[0].rsplit(":", 1)[-1]
                size = int(parts[1])
                kind = parts[2]
                # a name in several objects (both backends' builds, static
                # functions of the same name): keep the largest
                prev = frames.get(name)
                if prev is None or size > prev[0]:
                    frames[name] = (size, kind)
    return frames


def prologue_frame(insns):
    """Bytes pushed by a function's prologue: push/stmdb sp!, vpush, sub sp."""
    total = 0
    for mnem, ops in insns[:8]:
        if mnem.startswith("push") or (mnem.startswith("stmdb") and ops.startswith("sp!")):
            regs = re.search(r"\{([^}]*)\}", ops)
            if regs:
                total += 4 * count_regs(regs.group(1))
        elif mnem.startswith("vpush"):
            regs = re.search(r"\{([^}]*)\}", ops)
            if regs:
                n = count_regs(regs.group(1))
                total += (8 if "d" in regs.group(1) else 4) * n
        elif mnem.startswith("sub") and ops.replace(" ", "").startswith("sp,"):
            m = re.search(r"#(\d+)", ops)
            if m:
                total += int(m.group(1))
    return total


def count_regs(s):
    n = 0
    for part in s.split(","):
        part = part.strip()
        if "-" in part:
            a, b = part.split("-")
            n += int(re.sub(r"\D", "", b)) - int(re.sub(r"\D", "", a)) + 1
        elif part:
            n += 1
    return n


def disassemble(objdump, elf):
    funcs = collections.OrderedDict()
    cur = None
    for line in run([objdump, "-d", "--no-show-raw-insn", elf]).splitlines():
        m = FUNC.match(line)
        if m:
            cur = m.group(2)
            funcs[cur] = {"addr": int(m.group(1), 16), "insns": []}
            continue
        if cur is None:
            continue
        m = INSN.match(line)
        if m:
            funcs[cur]["insns"].append((m.group(2), m.group(3) or ""))
    return funcs


def literal_words(objdump, elf):
    """Every aligned 32-bit word of the loaded sections except the vectors."""
    words = set()
    out = run([objdump, "-s", "-j", ".text", "-j", ".data", elf])
    for line in out.splitlines():
        m = re.match(r"^ ([0-9a-f]+) ((?:[0-9a-f]{1,8} ?){1,4})", line)
        if not m:
            continue
        for w in m.group(2).split():
            if len(w) == 8:
                words.add(int.from_bytes(bytes.fromhex(w), "little"))
    return words


def vector_handlers(objdump, elf, addr_to_name):
    out = run([objdump, "-s", "-j", ".vectors", elf])
    words = []
    for line in out.splitlines():
        m = re.match(r"^ ([0-9a-f]+) ((?:[0-9a-f]{1,8} ?){1,4})", line)
        if m:
            words += [int.from_bytes(bytes.fromhex(w), "little") for w in m.group(2).split()
                      if len(w) == 8]
    handlers = {}
    for i, w in enumerate(words[1:], start=1):
        name = addr_to_name.get(w & ~1)
        if name:
            handlers.setdefault(name, []).append(i)
    return handlers


def read_hints(paths):
    """-> ({caller: [callees]}, {function: re-entries allowed}) of every hints file (a caller
    named twice is an error)"""
    hints = {}
    reentry = {}
    for path in paths or []:
        if os.path.exists(path):
            _read_hints(path, hints, reentry)
    return hints, reentry


def _read_hints(path, hints, reentry):
    with open(path) as f:
        for line in f:
            line = line.split("#", 1)[0].strip()
            if not line:
                continue
            if line.startswith("@recursion"):
                _, fn, n = line.split()
                reentry[fn] = int(n)
                continue
            caller, callees = line.split(":", 1)
            if caller.strip() in hints:
                raise SystemExit("%s: the hint of %s is given twice" % (path, caller.strip()))
            hints[caller.strip()] = callees.split()


def analyse(name, elf, objdir, objdump, hints, reentry, has_fpu, priority):
    """priority: interrupt handler -> preemption level; handlers not listed are faults."""
    su = read_su(objdir)
    funcs = disassemble(objdump, elf)
    addr_to_name = {f["addr"]: n for n, f in funcs.items()}
    lits = literal_words(objdump, elf)
    taken = sorted(n for n, f in funcs.items() if (f["addr"] | 1) in lits)
    problems = []
    graph = {}
    frame = {}
    source = {}
    for fn, f in funcs.items():
        base = fn
        if fn in su:
            size, kind = su[fn]
            if kind.startswith("dynamic") and "bounded" not in kind:
                problems.append("%s: dynamic stack (%s)" % (fn, kind))
            frame[fn] = size
            source[fn] = "su"
        else:
            frame[fn] = prologue_frame(f["insns"])
            source[fn] = "prologue"
        callees = set()
        indirect = False
        for mnem, ops in f["insns"]:
            m = SYM_REF.search(ops)
            if mnem in ("bl", "bl.w") and m:
                callees.add(addr_to_name.get(int(m.group(1), 16), m.group(2)))
            elif BRANCH.match(mnem) and m:
                tgt = int(m.group(1), 16)
                if tgt in addr_to_name and addr_to_name[tgt] != base:
                    callees.add(addr_to_name[tgt])  # tail call
            elif mnem == "blx" or (mnem == "bx" and ops.strip() != "lr"):
                indirect = True
            elif mnem.startswith("ldr") and ops.split(",")[0].strip() == "pc" and "[sp]" not in ops:
                indirect = True  # a jump through a loaded address (not a return)
        if indirect:
            if fn in hints:
                for c in hints[fn]:
                    if c not in funcs:
                        problems.append("hint %s -> %s: no such function" % (fn, c))
                    elif c not in taken:
                        problems.append("hint %s -> %s: not address-taken" % (fn, c))
                    callees.add(c)
            else:
                callees.update(taken)
                problems.append("%s: indirect call without a hint, assumed any of %d "
                                "address-taken functions" % (fn, len(taken)))
        graph[fn] = sorted(c for c in callees if c in funcs)

    memo = {}
    for fn in reentry:
        if fn not in funcs:
            problems.append("@recursion %s: no such function" % fn)

    def worst(fn, stack):
        # bounded recursion (hints "@recursion fn N"): the instance of fn
        # nested N levels deep returns at once - it is a leaf (its frame only)
        depth = stack.count(fn)
        leaf = fn in reentry and depth >= reentry[fn]
        key = (fn, leaf, tuple(sorted((r, stack.count(r)) for r in reentry if r in stack)))
        if key in memo:
            return memo[key]
        if depth > 0 and fn not in reentry:
            raise RuntimeError("recursion: " + " -> ".join(stack + [fn]))
        best = (0, [])
        if not leaf:
            for c in graph.get(fn, []):
                d, chain = worst(c, stack + [fn])
                if d > best[0]:
                    best = (d, chain)
        res = (frame[fn] + best[0], [fn] + best[1])
        memo[key] = res
        return res

    exc_frame = (104 if has_fpu else 32) + 4
    handlers = vector_handlers(objdump, elf, addr_to_name)
    isr = []
    for h, vecs in sorted(handlers.items(), key=lambda kv: kv[1][0]):
        if h == "Reset_Handler":
            continue
        d, chain = worst(h, [])
        isr.append({"handler": h, "vectors": vecs, "chain_bytes": d,
                    "exception_frame": exc_frame, "total": d + exc_frame,
                    "priority": priority.get(h), "chain": [(c, frame[c], source[c]) for c in chain]})
    main_d, main_chain = worst("Reset_Handler", [])
    levels = collections.defaultdict(int)
    for r in isr:
        if r["handler"] == FAULT_HANDLER:
            # the entry stub moves MSP to the fault stack before any call: only
            # the hardware's exception frame lands on the main stack
            levels["fault"] = max(levels["fault"], r["exception_frame"])
            continue
        if r["priority"] is not None:
            levels[r["priority"]] = max(levels[r["priority"]], r["total"])
    total = main_d + sum(levels.values())
    return {"target": name, "isr": isr,
            "main": {"bytes": main_d, "chain": [(c, frame[c], source[c]) for c in main_chain]},
            "levels": {str(k): v for k, v in levels.items()}, "main_stack_total": total,
            "address_taken": taken, "problems": problems}


def stack_reserved(nm, elf, name="__stack"):
    out = run([nm, elf])
    syms = {}
    for line in out.splitlines():
        f = line.split()
        if len(f) == 3:
            syms[f[2]] = int(f[0], 16)
    if name + "_top" in syms and name + "_bottom" in syms:
        return syms[name + "_top"] - syms[name + "_bottom"]
    return None


def main():
    ap = argparse.ArgumentParser()
    ap.add_argument("--objdump", default="arm-none-eabi-objdump")
    ap.add_argument("--nm", default="arm-none-eabi-nm")
    ap.add_argument("--hints", action="append")
    ap.add_argument("--json")
    ap.add_argument("--budget-isr", default="TIM2_IRQHandler=1024")
    ap.add_argument("--target", action="append", required=True)
    a = ap.parse_args()
    hints, reentry = read_hints(a.hints)
    budget_fn, budget = a.budget_isr.split("=")
    budget = int(budget)
    results = []
    failed = False
    known = targets.load()
    for spec in a.target:
        name, rest = spec.split("=", 1)
        elf, objdir = rest.split(":", 1)
        # the build attributes say whether the image uses the FPU
        readelf = a.objdump.replace("objdump", "readelf")
        has_fpu = "Tag_FP_arch" in run([readelf, "-A", elf])
        try:
            priority = targets.irq_levels(known[targets.resolve(name, known)])
            r = analyse(name, elf, objdir, a.objdump, hints, reentry, has_fpu, priority)
        except RuntimeError as e:
            print("%s: %s" % (name, e))
            failed = True
            continue
        r["stack_reserved"] = stack_reserved(a.nm, elf)
        r["fault_stack_reserved"] = stack_reserved(a.nm, elf, "__fault_stack")
        results.append(r)
        print("== %s: worst-case stack per exception entry (bytes; frame %d = hardware "
              "exception frame%s)" % (name, r["isr"][0]["exception_frame"] if r["isr"] else 0,
                                       " with FP context" if has_fpu else ""))
        for i in r["isr"]:
            mark = ""
            if i["handler"] == budget_fn:
                ok = i["total"] <= budget
                failed |= not ok
                mark = "  <= %d: %s" % (budget, "ok" if ok else "OVER BUDGET")
            print("  %-22s prio %-5s %5d = chain %4d + frame %3d%s"
                  % (i["handler"], "-" if i["priority"] is None else i["priority"], i["total"],
                     i["chain_bytes"], i["exception_frame"], mark))
        ctl = [i for i in r["isr"] if i["handler"] == budget_fn]
        if ctl:
            print("  worst chain of %s:" % budget_fn)
            for fn, fr, src in ctl[0]["chain"]:
                print("    %-40s %5d  (%s)" % (fn, fr, src))
        print("  main (Reset_Handler) chain %d bytes; main stack worst case = main + one "
              "handler per level %s = %d of %s reserved"
              % (r["main"]["bytes"], dict(r["levels"]), r["main_stack_total"],
                 r["stack_reserved"]))
        if r["stack_reserved"] is not None and r["main_stack_total"] > r["stack_reserved"]:
            print("  OVER: the reserved stack is too small")
            failed = True
        fault = [i for i in r["isr"] if i["handler"] == FAULT_HANDLER]
        if fault:
            need = fault[0]["chain_bytes"]
            have = r["fault_stack_reserved"]
            print("  fault handler on its own stack: chain %d bytes of %s reserved%s"
                  % (need, have, "" if have is not None and need <= have else "  OVER"))
            failed |= have is None or need > have
        for p in r["problems"]:
            print("  note: " + p)
    if a.json:
        with open(a.json, "w") as f:
            json.dump(results, f, indent=1)
    sys.exit(1 if failed else 0)


if __name__ == "__main__":
    main()
