"""Start-up time of the haac command: wall time of `haac --help` (and of one command's help).

    .venv/bin/python mk/bench_startup.py [N]      (make bench-startup)

Prints the median, 90th percentile and maximum of N runs (default 20) of each,
and the modules `haac --help` imports that take the most time (python -X
importtime). Target: `haac --help` under 0.3 s. A benchmark, not a test: it
prints numbers and always exits 0.
"""

import statistics
import subprocess
import sys
import time
from pathlib import Path

HAAC = str(Path(sys.executable).with_name("haac"))


def wall(cmd, n):
    times = []
    for _ in range(n):
        t0 = time.perf_counter()
        subprocess.run(cmd, stdout=subprocess.DEVNULL, stderr=subprocess.DEVNULL, check=False)
        times.append(time.perf_counter() - t0)
    times.sort()
    return statistics.median(times), times[int(0.9 * (n - 1))], times[-1]


def main():
    n = int(sys.argv[1]) if len(sys.argv) > 1 else 20
    for cmd in ([HAAC, "--help"], [HAAC, "--version"], [HAAC, "sim", "--help"]):
        med, p90, mx = wall(cmd, n)
        target = "  (target < 0.300 s)" if cmd[1] == "--help" else ""
        print(f"{' '.join(['haac', *cmd[1:]]):16s} median {med:.3f} s, p90 {p90:.3f} s, max {mx:.3f} s "
              f"over {n} runs{target}")
    r = subprocess.run([sys.executable, "-X", "importtime", "-m", "haac", "--help"], capture_output=True, text=True)
    rows = []
    for line in r.stderr.splitlines():
        parts = line.split("|")
        if len(parts) == 3 and parts[1].strip().isdigit():
            rows.append((int(parts[1]), parts[2].rstrip()))
    print("haac --help, slowest imports (cumulative us):")
    for us, name in sorted(rows, reverse=True)[:6]:
        print(f"  {us:8d}  {name.strip()}")


if __name__ == "__main__":
    main()
