#!/usr/bin/env python3
"""targets.py - the Cortex-M targets, one file each (mk/targets/<name>.mk),
for the scripts; mk/targets.mk reads the same files for the build.

    targets.py list [KEY...]     one line per target: the name, then the keys' values
    targets.py get NAME KEY      one value (NAME may be an old name, an alias)

From Python: ``load()`` -> {name: {KEY: value}}, ``resolve(name)`` -> the
target's name for a name or an alias. A file holds `KEY := value` lines and
comments; a value is the rest of the line (mk/targets.mk lists the keys).
"""
import os
import re
import sys

TARGET_DIR = os.path.join(os.path.dirname(os.path.abspath(__file__)), "targets")
LINE = re.compile(r"^([A-Z0-9_]+)\s*:=\s*(.*)$")


def load(directory=TARGET_DIR):
    """Every target file of `directory`: float targets first, then by name (as mk/targets.mk)."""
    res = {}
    for fn in sorted(os.listdir(directory)):
        if not fn.endswith(".mk"):
            continue
        keys = {}
        with open(os.path.join(directory, fn)) as f:
            for n, line in enumerate(f, 1):
                line = line.rstrip("\n")
                if not line.strip() or line.lstrip().startswith("#"):
                    continue
                m = LINE.match(line)
                if not m:
                    raise ValueError("%s:%d: not a `KEY := value` line" % (fn, n))
                keys[m.group(1)] = m.group(2).strip()
        res[fn[:-3]] = keys
    return dict(sorted(res.items(), key=lambda kv: (kv[1].get("BACKEND") != "f32", kv[0])))


def resolve(name, targets=None):
    """The target called `name`, or whose ALIASES list it."""
    targets = load() if targets is None else targets
    if name in targets:
        return name
    for t, keys in targets.items():
        if name in keys.get("ALIASES", "").split():
            return t
    raise KeyError("no target %r (mk/targets/*.mk: %s)" % (name, ", ".join(targets)))


def irq_levels(keys):
    """{handler: preemption level} from IRQ_PRIO and IRQ_HANDLERS."""
    prio = dict(p.split("=", 1) for p in keys.get("IRQ_PRIO", "").split())
    return {h: int(prio[lv]) for h, lv in (x.split("=", 1) for x in keys.get("IRQ_HANDLERS", "").split())}


def main(argv):
    targets = load()
    if len(argv) >= 1 and argv[0] == "list":
        for t, keys in targets.items():
            print(" ".join([t] + [keys.get(k, "") or "-" for k in argv[1:]]))
        return 0
    if len(argv) == 3 and argv[0] == "get":
        print(targets[resolve(argv[1], targets)].get(argv[2], ""))
        return 0
    sys.stderr.write(__doc__.split("\n\n")[1] + "\n")
    return 2


if __name__ == "__main__":
    sys.exit(main(sys.argv[1:]))
