#!/usr/bin/env bash
# run-port-test.sh - run the port benches and the emulated-MCU scenarios,
# merge their rows into OUT/scenarios.json (docs/port-bench.md).
#
#   bash mk/run-port-test.sh OUT NAME=PROGRAM... [qemu=SCRIPT ARGS...]
#
# Each NAME=PROGRAM is a bench (tests/port, one per chip) that writes its
# rows to OUT/scenarios-NAME.json; the rows get "target": NAME. The exit
# status is 1 if a program failed or a row did not pass.
set -u
out=$1; shift
mkdir -p "$out"
fail=0
parts=()
for spec in "$@"; do
    name=${spec%%=*}
    prog=${spec#*=}
    json="$out/scenarios-$name.json"
    rm -f "$json"
    echo "---- port bench $name ($prog)"
    if ! PORT_SCENARIOS_JSON="$json" $prog >"$out/test_port-$name.log" 2>&1; then
        fail=1
    fi
    grep -E '^scenario |^\[  (PASSED|FAILED)' "$out/test_port-$name.log"
    parts+=("$name=$json")
done
python3 - "$out/scenarios.json" "${parts[@]}" <<'PY' || fail=1
import json, os, sys
dest, parts = sys.argv[1], sys.argv[2:]
rows = []
for p in parts:
    name, path = p.split("=", 1)
    if not os.path.exists(path):
        print(f"port-test: {name} wrote no results", file=sys.stderr)
        sys.exit(1)
    for r in json.load(open(path))["scenarios"]:
        rows.append({"name": r["name"], "expected": r["expected"], "observed": r["observed"],
                     "pass": r["pass"], "target": r.get("target", name)})
tmp = dest + ".tmp"
with open(tmp, "w") as f:
    json.dump({"scenarios": rows}, f, indent=1)
os.replace(tmp, dest)
bad = [r["name"] + " (" + r["target"] + ")" for r in rows if not r["pass"]]
print(f"port-test: {len(rows) - len(bad)} of {len(rows)} scenario rows pass -> {dest}")
if bad:
    print("port-test: failing: " + ", ".join(bad), file=sys.stderr)
    sys.exit(1)
PY
exit $fail
