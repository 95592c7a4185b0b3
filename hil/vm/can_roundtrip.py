#!/usr/bin/env python3
"""Round-trip timing on a vcan interface (used by hil/vm/selftest.sh).

Two sockets on the same interface: one sends a frame, the other receives it;
the time of each send+receive pair is measured with time.perf_counter() and
the median, 90th percentile and maximum over N frames are reported. Every
received frame is checked (identifier, length, payload).

  raw      stdlib socket(AF_CAN, SOCK_RAW, CAN_RAW); no third-party code
  python-can  can.Bus(interface='socketcan'), the path the HIL tests use
             (needs python-can: run it with the repository's .venv)

It also checks the clocks the HIL code relies on: time.monotonic() and
time.perf_counter() never go backwards and agree with a 0.2 s sleep.

usage: can_roundtrip.py [--iface vcan0] [-n 1000] [--which raw,python-can]
                        [--json FILE]
Exit status 0 when every check passed, 1 otherwise; a JSON summary goes to
--json (and a short text to stdout).
"""
import argparse
import json
import os
import socket
import statistics
import struct
import sys
import time

CAN_FRAME = struct.Struct("=IB3x8s")  # struct can_frame: id, len, pad, data


def summarize(samples_s):
    us = sorted(s * 1e6 for s in samples_s)
    return {
        "n": len(us),
        "median_us": round(statistics.median(us), 1),
        "p90_us": round(us[int(0.9 * (len(us) - 1))], 1),
        "max_us": round(us[-1], 1),
    }


def check_clocks():
    problems = []
    last_m, last_p = time.monotonic(), time.perf_counter()
    for _ in range(10000):
        m, p = time.monotonic(), time.perf_counter()
        if m < last_m or p < last_p:
            problems.append("a clock went backwards")
            break
        last_m, last_p = m, p
    m0, p0 = time.monotonic(), time.perf_counter()
    time.sleep(0.2)
    dm, dp = time.monotonic() - m0, time.perf_counter() - p0
    # A loaded TCG guest oversleeps; it must not undersleep.
    if not 0.19 <= dm <= 2.0 or not 0.19 <= dp <= 2.0:
        problems.append(f"sleep(0.2) measured as monotonic {dm:.3f} s, perf_counter {dp:.3f} s")
    t0 = time.perf_counter()
    for _ in range(10000):
        time.monotonic()
    call_us = (time.perf_counter() - t0) / 10000 * 1e6
    return {"ok": not problems, "problems": problems,
            "sleep_0.2_monotonic_s": round(dm, 4), "monotonic_call_us": round(call_us, 2)}


def raw_roundtrip(iface, n):
    tx = socket.socket(socket.AF_CAN, socket.SOCK_RAW, socket.CAN_RAW)
    rx = socket.socket(socket.AF_CAN, socket.SOCK_RAW, socket.CAN_RAW)
    try:
        tx.bind((iface,))
        rx.bind((iface,))
        rx.settimeout(2.0)
        samples, bad = [], 0
        for i in range(n):
            can_id = 0x100 + (i % 0x100)
            payload = struct.pack("<II", i, ~i & 0xFFFFFFFF)
            frame = CAN_FRAME.pack(can_id, 8, payload)
            t0 = time.perf_counter()
            tx.send(frame)
            got = rx.recv(CAN_FRAME.size)
            samples.append(time.perf_counter() - t0)
            rid, rlen, rdata = CAN_FRAME.unpack(got)
            if rid != can_id or rlen != 8 or rdata != payload:
                bad += 1
        return {"ok": bad == 0, "bad_frames": bad, **summarize(samples)}
    finally:
        tx.close()
        rx.close()


def pycan_roundtrip(iface, n):
    import can  # the repository's .venv has python-can

    with can.Bus(interface="socketcan", channel=iface) as tx, \
            can.Bus(interface="socketcan", channel=iface) as rx:
        samples, bad, lost = [], 0, 0
        for i in range(n):
            can_id = 0x200 + (i % 0x100)
            payload = struct.pack("<II", i, ~i & 0xFFFFFFFF)
            msg = can.Message(arbitration_id=can_id, data=payload, is_extended_id=False)
            t0 = time.perf_counter()
            tx.send(msg)
            got = rx.recv(timeout=2.0)
            samples.append(time.perf_counter() - t0)
            if got is None:
                lost += 1
            elif got.arbitration_id != can_id or bytes(got.data) != payload:
                bad += 1
        return {"ok": bad == 0 and lost == 0, "bad_frames": bad, "lost_frames": lost,
                "python_can": can.__version__, **summarize(samples)}


def main():
    ap = argparse.ArgumentParser(description=__doc__.split("\n\n")[0])
    ap.add_argument("--iface", default="vcan0")
    ap.add_argument("-n", type=int, default=1000, help="frames per measurement (default 1000)")
    ap.add_argument("--which", default="raw,python-can")
    ap.add_argument("--json", metavar="FILE", help="write the summary here")
    args = ap.parse_args()

    result = {"iface": args.iface, "frames": args.n, "python": sys.version.split()[0],
              "executable": sys.executable, "vcan_mode": os.environ.get("HAAC_VCAN", ""),
              "clocks": check_clocks()}
    for which in args.which.split(","):
        try:
            if which == "raw":
                result["raw"] = raw_roundtrip(args.iface, args.n)
            elif which == "python-can":
                result["python-can"] = pycan_roundtrip(args.iface, args.n)
            else:
                ap.error(f"unknown measurement {which!r}")
        except Exception as exc:  # report, do not hide: the selftest fails on it
            result[which] = {"ok": False, "error": f"{type(exc).__name__}: {exc}"}
    ok = all(v.get("ok", True) for v in result.values() if isinstance(v, dict))
    result["ok"] = ok
    for key in ("clocks", "raw", "python-can"):
        if key in result:
            print(f"{key}: {json.dumps(result[key])}")
    if args.json:
        with open(args.json, "w") as f:
            json.dump(result, f, indent=2)
            f.write("\n")
    return 0 if ok else 1


if __name__ == "__main__":
    sys.exit(main())
