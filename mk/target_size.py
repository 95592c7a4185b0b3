#!/usr/bin/env python3
"""target_size.py - flash and RAM use of the drive images against the budgets.

    target_size.py [--size arm-none-eabi-size] [--json out.json] NAME=ELF...

Flash = every allocated section stored in flash (.vectors, .text with
.rodata, .ARM.exidx, and .data's initial values). RAM = .data + .bss +
.stack + .fault_stack + .noinit (reserved sections: they count). Budgets: the
target file's FLASH_BUDGET_KIB and RAM_BUDGET_KIB (mk/targets/<name>.mk; 64 and
16 KiB when a name is no target); the exit status is 1 if an image exceeds one.
"""
import argparse
import json
import subprocess
import sys

import targets

FLASH_BUDGET = 64 * 1024
RAM_BUDGET = 16 * 1024
FLASH_SECTIONS = (".vectors", ".text", ".rodata", ".ARM.exidx", ".data")
RAM_SECTIONS = (".data", ".bss", ".stack", ".fault_stack", ".noinit")


def sections(size_tool, elf):
    out = subprocess.run([size_tool, "-A", elf], check=True, stdout=subprocess.PIPE,
                         text=True).stdout
    res = {}
    for line in out.splitlines():
        f = line.split()
        if len(f) == 3 and f[0].startswith(".") and f[1].isdigit():
            res[f[0]] = int(f[1])
    return res


def main():
    ap = argparse.ArgumentParser()
    ap.add_argument("--size", default="arm-none-eabi-size")
    ap.add_argument("--json")
    ap.add_argument("images", nargs="+")
    a = ap.parse_args()
    rows = []
    bad = False
    known = targets.load()
    print("%-16s %10s %10s %8s %8s %8s %10s" % ("target", "flash B", "of budget", ".data",
                                                  ".bss", ".stack", "RAM B"))
    for spec in a.images:
        name, elf = spec.split("=", 1)
        try:
            keys = known[targets.resolve(name, known)]
        except KeyError:
            keys = {}
        flash_budget = int(keys.get("FLASH_BUDGET_KIB", FLASH_BUDGET // 1024)) * 1024
        ram_budget = int(keys.get("RAM_BUDGET_KIB", RAM_BUDGET // 1024)) * 1024
        s = sections(a.size, elf)
        flash = sum(s.get(k, 0) for k in FLASH_SECTIONS)
        ram = sum(s.get(k, 0) for k in RAM_SECTIONS)
        ok = flash < flash_budget and ram < ram_budget
        bad |= not ok
        rows.append({"target": name, "flash": flash, "ram": ram, "data": s.get(".data", 0),
                     "bss": s.get(".bss", 0), "stack": s.get(".stack", 0),
                     "text": s.get(".text", 0), "flash_budget": flash_budget,
                     "ram_budget": ram_budget, "ok": ok})
        print("%-16s %10d %9.1f%% %8d %8d %8d %10d  (%.1f%% of %d KiB)%s"
              % (name, flash, 100.0 * flash / flash_budget, s.get(".data", 0), s.get(".bss", 0),
                 s.get(".stack", 0), ram, 100.0 * ram / ram_budget, ram_budget // 1024,
                 "" if ok else "  OVER BUDGET"))
    if a.json:
        with open(a.json, "w") as f:
            json.dump(rows, f, indent=1)
    sys.exit(1 if bad else 0)


if __name__ == "__main__":
    main()
