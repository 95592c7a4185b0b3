#!/usr/bin/env python3
"""Mutation check of the fuzz harness: can its invariants fail?

Each mutant is one deliberate bug in a copy of firmware/app/drive.c (the core)
or drive_dbc.c (the DBC protocol), compiled like its $(BUILD)/fuzz/app/*.o
and linked with the other objects of the fuzz
build (run `make fuzz-bin` first). The committed corpus is replayed; a
mutant the corpus does not catch is fuzzed for -seed=1 -runs=30000. Prints
one line per mutant: CAUGHT (and by which invariant) or SURVIVED. Exit
status 1 if any survived or no longer applies (its anchor text is gone from
its file). Nothing outside $(BUILD)/fuzz/mutants is written.

usage: tests/fuzz/mutants.py [MUTANT...]
"""

import re
import subprocess
import sys
from pathlib import Path

ROOT = Path(__file__).resolve().parents[2]
BUILD = ROOT / "build" / "fuzz"

CORE = "drive.c"
DBC = "drive_dbc.c"
# name: (file in firmware/app, text in it, replacement)
MUTANTS = {
    "double-step": (CORE, "    d->fresh = 0;\n    if (err != HAAC_OK) {", "    if (err != HAAC_OK) {"),
    "stale-accepted": (DBC, "    if (drive_has_last(d) && !proto_seq_newer(m.seq, drive_last_seq(d))) {",
                       "    if (0 && drive_has_last(d) && !proto_seq_newer(m.seq, drive_last_seq(d))) {"),
    "enable-from-fault": (CORE, "    if (d->state != DRIVE_IDLE) {\n        return d->state == DRIVE_RUN ? HAAC_OK : HAAC_ESTATE;",
                          "    if (d->state == DRIVE_RUN) {\n        return d->state == DRIVE_RUN ? HAAC_OK : HAAC_ESTATE;"),
    "no-q-limit": (CORE, "q_q16 <= d->q_limit_q16 && q_q16 >= -d->q_limit_q16 &&", ""),
    "watchdog-off": (CORE, "++d->ticks_without_sensor >= wall_timeout(d))",
                     "++d->ticks_without_sensor >= wall_timeout(d) + 1000000u)"),
    "config-fault-clearable": (CORE, "d->state == DRIVE_FAULT && d->fault != DRIVE_FAULT_CONFIG", "d->state == DRIVE_FAULT"),
    "torque-in-fault": (DBC, "    send_fault_frame(d); /* the emergency first (highest priority id) */\n    send_torque(d, NULL, ",
                        "    send_fault_frame(d); /* the emergency first (highest priority id) */\n"
                        "    send_torque(d, drive_sample(d)->q_q16, "),
    "sets-mixed": (DBC, "        drive_count_rx_stale_seq(d);\n        b->incoming_mask = 0;", "        drive_count_rx_stale_seq(d);"),
    "no-seq-gap-rule": (CORE, "gap > d->cfg.comm_timeout_periods", "gap > 255u"),
    "tx-error-ignored": (CORE, "        d->tx_io_error = 0;\n        if (d->state == DRIVE_RUN) {\n            drive_fault(",
                         "        d->tx_io_error = 0;\n        if (0) {\n            drive_fault("),
    "telemetry-reordered": (DBC, "haac_telem_frames[i].frame_id, haac_telem_pack(i, r, &drv, buf)",
                            "haac_telem_frames[HAAC_TELEM_FRAME_COUNT - 1u - i].frame_id, "
                            "haac_telem_pack(HAAC_TELEM_FRAME_COUNT - 1u - i, r, &drv, buf)"),
    "telemetry-frame-missing": (DBC, "i < HAAC_TELEM_FRAME_COUNT; i++", "i + 1u < HAAC_TELEM_FRAME_COUNT; i++"),
    "telemetry-seq-wrong": (CORE, "    drv->seq = d->last_seq;", "    drv->seq = (uint8_t)(d->last_seq + 1u);"),
    "param-set-in-fault": (CORE, "    return d->state == DRIVE_IDLE || d->state == DRIVE_BOOT;", "    return d->state != DRIVE_RUN;"),
}
CFLAGS = ["-std=c99", "-O1", "-g", "-fsanitize=address,undefined", "-fno-sanitize-recover=all",
          "-fsanitize=fuzzer-no-link"]
INC = [f"-I{ROOT / d}" for d in ("firmware/include", "firmware/core", "firmware/hal", "firmware/proto", "firmware/app",
                                 "firmware/canopen")]
VIOLATION = re.compile(r"invariant violated at op \d+ \((\w+)\): .*\n  (.*)")
SANITIZER = re.compile(r"(ERROR: AddressSanitizer: [\w-]+|runtime error: .*)")


def main():
    srcs = {f: (ROOT / "firmware/app" / f).read_text() for f in (CORE, DBC)}
    all_objs = sorted(p for p in BUILD.glob("**/*.o") if p.name != "fuzz_canopen.o" and "mutants" not in p.parts)
    if not any(p.name == "fuzz_drive.o" for p in all_objs):
        sys.exit("mutants: no fuzz build (make fuzz-bin)")
    corpus = sorted(str(p) for p in (ROOT / "tests/fuzz/corpus").iterdir())
    bad = 0
    for name, (file, anchor, repl) in MUTANTS.items():
        if len(sys.argv) > 1 and name not in sys.argv[1:]:
            continue
        src = srcs[file]
        obj = file.replace(".c", ".o")
        objs = [str(p) for p in all_objs if not (p.name == obj and p.parent.name == "app")]
        if src.count(anchor) != 1:
            print(f"{name:24s} NOT APPLIED ({file} changed: anchor found {src.count(anchor)} times)")
            bad += 1
            continue
        d = BUILD / "mutants" / name
        d.mkdir(parents=True, exist_ok=True)
        (d / file).write_text(src.replace(anchor, repl))
        subprocess.run(["clang", *CFLAGS, *INC, "-c", str(d / file), "-o", str(d / obj)], check=True)
        subprocess.run(["clang", "-fsanitize=address,undefined,fuzzer", "-Wl,--wrap=drive_init",
                        "-Wl,--wrap=hal_can_send", "-o", str(d / "fuzz"), *objs, str(d / obj), "-lm"], check=True)
        r = subprocess.run([str(d / "fuzz"), *corpus], capture_output=True, text=True)
        how = "corpus replay"
        m = VIOLATION.search(r.stderr) or SANITIZER.search(r.stderr)
        if not m:
            (d / "corpus").mkdir(exist_ok=True)
            r = subprocess.run([str(d / "fuzz"), "-seed=1", "-runs=30000", "-max_len=2048", f"-artifact_prefix={d}/",
                                str(d / "corpus"), str(ROOT / "tests/fuzz/corpus")],
                               capture_output=True, text=True, timeout=1200)
            execs = re.findall(r"^#(\d+)", r.stderr, re.M)
            how = f"fuzzing, ~{execs[-1] if execs else '?'} executions"
            m = VIOLATION.search(r.stderr) or SANITIZER.search(r.stderr)
        if m:
            print(f"{name:24s} CAUGHT ({how}): {m.group(m.lastindex)}", flush=True)
        else:
            print(f"{name:24s} SURVIVED", flush=True)
            bad += 1
    sys.exit(1 if bad else 0)


if __name__ == "__main__":
    main()
