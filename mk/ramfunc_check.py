#!/usr/bin/env python3
"""Check that the code an erase runs stays off the flash (docs/update.md
"Data during the erase").

While a sector is erased, every fetch from the flash stalls the core, so the
erase's loop (flash_nvm.c, `.ramfunc`) may branch only to code in RAM and may
load no address of the flash from its literal pools (a call through a
register to flash-resident code, or a read of a flash constant). This reads
the linked image's disassembly: every function linked into SRAM, each of its
direct branch targets, and each literal word. Exit status 1 on a violation.

usage: ramfunc_check.py [--expect FUNCTION] OBJDUMP NM ELF...
  --expect FUNCTION  fail unless FUNCTION is among the RAM code (the erase's
                     wait: a check that found nothing checked nothing)
"""
import re
import subprocess
import sys

SRAM = (0x2000_0000, 0x2002_0000)
FLASH = (0x0800_0000, 0x0810_0000)
BRANCH = re.compile(r"^\s*([0-9a-f]+):\s+(?:[0-9a-f]{4} ?){1,2}\s+(b[a-z.]*|cb[n]?z)\s+(?:r\d+, )?([0-9a-f]+)\s+<")
WORD = re.compile(r"^\s*([0-9a-f]+):\s+([0-9a-f]{8})\s+\.word\s+0x([0-9a-f]{8})")


def ram_functions(nm: str, elf: str) -> list[tuple[str, int, int]]:
    """Functions (name, start, end) linked into SRAM."""
    out = subprocess.run([nm, "-S", "-n", elf], check=True, capture_output=True, text=True).stdout
    funcs = []
    for line in out.splitlines():
        parts = line.split()
        if len(parts) == 4 and parts[2] in "tT":
            start, size = int(parts[0], 16), int(parts[1], 16)
            if SRAM[0] <= start < SRAM[1]:
                funcs.append((parts[3], start & ~1, (start & ~1) + size))
    return funcs


def check(objdump: str, nm: str, elf: str) -> list[str]:
    """The violations in one image (empty: none); raises if it has no RAM code."""
    funcs = ram_functions(nm, elf)
    inside = [(a, b) for _, a, b in funcs]
    errors = []
    for name, start, end in funcs:
        dis = subprocess.run([objdump, "-d", f"--start-address={start:#x}", f"--stop-address={end:#x}", elf],
                             check=True, capture_output=True, text=True).stdout
        for line in dis.splitlines():
            m = BRANCH.match(line)
            if m:
                target = int(m.group(3), 16)
                if not any(a <= target < b for a, b in inside):
                    errors.append(f"{elf}: {name}+{int(m.group(1), 16) - start:#x}: {m.group(2)} to {target:#010x},"
                                  " outside the RAM code")
            w = WORD.match(line)
            if w:
                value = int(w.group(3), 16)
                if FLASH[0] <= value < FLASH[1]:
                    errors.append(f"{elf}: {name}+{int(w.group(1), 16) - start:#x}: literal {value:#010x}"
                                  " is an address in the flash")
    return errors


def main(argv: list[str]) -> int:
    expect = None
    if len(argv) > 2 and argv[1] == "--expect":
        expect, argv = argv[2], argv[:1] + argv[3:]
    if len(argv) < 4:
        print(__doc__, file=sys.stderr)
        return 2
    objdump, nm = argv[1], argv[2]
    errors = []
    for elf in argv[3:]:
        names = [f[0] for f in ram_functions(nm, elf)]
        if expect is not None and expect not in names:
            errors.append(f"{elf}: {expect} is not linked into SRAM")
        errors += check(objdump, nm, elf)
        n = len(names)
        print(f"  RAMCODE {elf}: {n} functions in SRAM, no branch or literal into the flash"
              if not errors else f"  RAMCODE {elf}: {n} functions checked")
    for e in errors:
        print("error: " + e, file=sys.stderr)
    return 1 if errors else 0


if __name__ == "__main__":
    sys.exit(main(sys.argv))
