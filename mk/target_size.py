#!/usr/bin/env python3
"""target_size.py - flash and RAM use of the drive images against the budgets.

    target_size.py [--size arm-none-eabi-size] [--json out.json] NAME=ELF...

Flash = every allocated section stored in flash (.vectors, .text with
.rodata, .ARM.exidx, and .data's initial values). RAM = .data + .bss +
.stack + .fault_stack + .noinit (reserved sections: they count); apart from
it, .update_hold (the update's data during an erase, docs/update.md: the
F405's CCM, or SRAM beside the budget on the F205), as "hold B". Budgets: flash,
the slot's room for an image (FLASH_LAYOUT_IMAGE_BUDGET of
firmware/drivers/stm32/flash_layout.h), or the bootloader's sectors for a name
ending in -boot; RAM, the target file's RAM_BUDGET_KIB (16 KiB when a name is
no target); the exit status is 1 if an image exceeds one.
"""
import argparse
import json
import re
import subprocess
import sys
from pathlib import Path

import targets

LAYOUT_H = Path(__file__).resolve().parent.parent / "firmware/drivers/stm32/flash_layout.h"
RAM_BUDGET = 16 * 1024
FLASH_SECTIONS = (".vectors", ".text", ".rodata", ".ARM.exidx", ".data")
RAM_SECTIONS = (".data", ".bss", ".stack", ".fault_stack", ".noinit")


def layout():
    """The flash layout's numbers (flash_layout.h: #define NAME value or (expression of names))."""
    vals = {}
    for name, expr in re.findall(r"^#define (FLASH_LAYOUT_\w+) (.+?)(?:\s*/\*.*)?$", LAYOUT_H.read_text(), re.M):
        vals[name] = eval(re.sub(r"FLASH_LAYOUT_\w+", lambda m: str(vals[m.group(0)]), expr), {})
    return vals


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
    lay = layout()
    print("%-16s %10s %10s %8s %8s %8s %10s %8s" % ("target", "flash B", "of budget", ".data",
                                                       ".bss", ".stack", "RAM B", "hold B"))
    for spec in a.images:
        name, elf = spec.split("=", 1)
        boot = name.endswith("-boot")
        try:
            keys = known[targets.resolve(name[:-5] if boot else name, known)]
        except KeyError:
            keys = {}
        flash_budget = lay["FLASH_LAYOUT_BOOT_SIZE"] if boot else lay["FLASH_LAYOUT_IMAGE_BUDGET"]
        ram_budget = int(keys.get("RAM_BUDGET_KIB", RAM_BUDGET // 1024)) * 1024
        s = sections(a.size, elf)
        flash = sum(s.get(k, 0) for k in FLASH_SECTIONS)
        ram = sum(s.get(k, 0) for k in RAM_SECTIONS)
        ok = flash < flash_budget and ram < ram_budget
        bad |= not ok
        rows.append({"target": name, "flash": flash, "ram": ram, "data": s.get(".data", 0),
                     "bss": s.get(".bss", 0), "stack": s.get(".stack", 0),
                     "text": s.get(".text", 0), "flash_budget": flash_budget,
                     "ram_budget": ram_budget, "update_hold": s.get(".update_hold", 0), "ok": ok})
        print("%-16s %10d %9.1f%% %8d %8d %8d %10d %8d  (RAM %.1f%% of %d KiB)%s"
              % (name, flash, 100.0 * flash / flash_budget, s.get(".data", 0), s.get(".bss", 0),
                 s.get(".stack", 0), ram, s.get(".update_hold", 0), 100.0 * ram / ram_budget, ram_budget // 1024,
                 "" if ok else "  OVER BUDGET"))
    if a.json:
        with open(a.json, "w") as f:
            json.dump(rows, f, indent=1)
    sys.exit(1 if bad else 0)


if __name__ == "__main__":
    main()
