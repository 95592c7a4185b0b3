#!/usr/bin/env python3
"""bench_callgrind.py - instructions per control step of the host build of
tests/bench/bench.c, counted by valgrind's callgrind.

    bench_callgrind.py [--valgrind valgrind] [--json out.json] BENCH_BINARY...

The benchmark brackets each measured region with CALLGRIND_ZERO_STATS and
CALLGRIND_DUMP_STATS_AT("<region> <controller>"); with --combine-dumps=yes
all dumps land in one file, one part per region. Each part's summary is the
region's instruction count (x86-64 instructions: the host ISA, for
comparison only); the cost of the client requests themselves (the part
labelled "empty") is subtracted. Self costs per function are summed per
region for the profile. Prints the same BENCH lines as the emulated runs.
"""
import argparse
import collections
import json
import os
import re
import statistics
import subprocess
import sys
import tempfile

DESC = re.compile(r"^desc: Trigger: Client Request: (.*)$")


def parse(path):
    """-> list of (label, total, {function: self cost})"""
    parts = []
    names = {}
    label = None
    total = None
    fns = None
    fn = None
    after_calls = False
    with open(path, errors="replace") as f:
        for line in f:
            line = line.rstrip("\n")
            if line.startswith("part:"):
                if label is not None:
                    parts.append((label, total, fns))
                label, total, fns, fn = None, None, collections.Counter(), None
                continue
            m = DESC.match(line)
            if m:
                label = m.group(1)
                continue
            if line.startswith("summary:"):
                total = int(line.split()[1])
                continue
            if line.startswith("cfn="):
                m = re.match(r"cfn=\((\d+)\) (.*)", line)
                if m:
                    names[m.group(1)] = m.group(2)
                continue
            if line.startswith("fn="):
                m = re.match(r"fn=\((\d+)\)(?: (.*))?", line)
                if m:
                    if m.group(2):
                        names[m.group(1)] = m.group(2)
                    fn = names.get(m.group(1), m.group(1))
                else:
                    fn = line[3:]
                continue
            if line.startswith("calls="):
                after_calls = True
                continue
            if fn is not None and line[:1].isdigit() or line[:1] in "+-*":
                if after_calls:
                    after_calls = False  # inclusive cost of a call, not self
                    continue
                fields = line.split()
                if len(fields) >= 2 and fns is not None and fn is not None:
                    try:
                        fns[fn] += int(fields[-1])
                    except ValueError:
                        pass
    if label is not None:
        parts.append((label, total, fns))
    return parts


# the parts of the firmware a function's self cost is counted to (by its name; static
# functions the compiler inlined are part of their caller)
GROUPS = (
    ("the control step (law, model, trajectory, numeric backend)",
     re.compile(r"^(ctrl_|haac_|pdac_|smac_|arm2_|rig1_|num_|traj_|backend_|model_)")),
    ("the object dictionary (co_od.c: the mapped entries' checks, reads, writes)",
     re.compile(r"^(co_od_|value_of)")),
    ("PDOs and SYNC (co_pdo.c: apply, sample, send)",
     re.compile(r"^(co_pdo|co_sync|co_node_rpdo|apply|sample|co_send|co_node_on_frame)")),
    ("the drive (the sensor set, outputs, statusword, the application's hooks)",
     re.compile(r"^(drive_|sensor_|update_status|app_|on_sync|co402|store_|trace_)")),
)


def group_of(function):
    """The part of the firmware `function` belongs to (GROUPS), or 'other'."""
    name = function.split("'")[0].split(".")[0]
    for label, pattern in GROUPS:
        if pattern.match(name):
            return label
    return "other (libc, the EMCY tick, ...)"


def main():
    ap = argparse.ArgumentParser()
    ap.add_argument("--valgrind", default="valgrind")
    ap.add_argument("--json")
    ap.add_argument("binaries", nargs="+")
    a = ap.parse_args()
    results = []
    profiles = []
    for exe in a.binaries:
        backend = "q16" if exe.endswith("q16") else "f32"
        with tempfile.TemporaryDirectory() as td:
            out = os.path.join(td, "callgrind.out")
            r = subprocess.run([a.valgrind, "--tool=callgrind", "--callgrind-out-file=" + out,
                                "--combine-dumps=yes", "--dump-instr=no", "--dump-line=no", exe],
                               stdout=subprocess.PIPE, stderr=subprocess.PIPE, text=True)
            sys.stdout.write(r.stdout)
            if r.returncode != 0:
                sys.stderr.write(r.stderr)
                sys.exit("bench_callgrind: %s failed (exit %d)" % (exe, r.returncode))
            parts = parse(out)
        empty = [t for (lbl, t, _) in parts if lbl == "empty"]
        base = empty[0] if empty else 0
        by = collections.defaultdict(list)
        prof = collections.defaultdict(collections.Counter)
        for lbl, t, fns in parts:
            if lbl == "empty" or t is None:
                continue
            by[lbl].append(t - base)
            prof[lbl].update(fns)
        for lbl in sorted(by):
            region, ctrl = lbl.split()
            v = sorted(by[lbl])
            row = {"target": "host", "backend": backend, "ctrl": ctrl, "region": region,
                   "steps": len(v), "min": v[0], "median": v[len(v) // 2], "max": v[-1],
                   "mean": round(statistics.mean(v))}
            results.append(row)
            print("BENCH target=host backend=%s ctrl=%s region=%s steps=%d min=%d median=%d "
                  "max=%d mean=%d" % (backend, ctrl, region, len(v), v[0], v[len(v) // 2],
                                      v[-1], row["mean"]))
        for lbl in ("ctrl_step haac", "sync_cycle haac"):
            if lbl not in prof:
                continue
            n = len(by[lbl])
            tot = sum(prof[lbl].values())
            rows = [{"function": f, "instructions": round(c / n, 1), "share": round(c / tot, 4)}
                    for f, c in prof[lbl].most_common(12)]
            groups = collections.Counter()
            for f, c in prof[lbl].items():
                groups[group_of(f)] += c
            profiles.append({"backend": backend, "region": lbl, "functions": rows,
                             "groups": [{"group": g, "instructions": round(c / n, 1), "share": round(c / tot, 4)}
                                        for g, c in groups.most_common()]})
            print("PROFILE host backend=%s %s (self instructions per step)" % (backend, lbl))
            for r_ in rows:
                print("  %-36s %8.1f  %5.1f %%" % (r_["function"], r_["instructions"],
                                                   100 * r_["share"]))
    if a.json:
        with open(a.json, "w") as f:
            json.dump({"results": results, "profiles": profiles}, f, indent=1)


if __name__ == "__main__":
    main()
