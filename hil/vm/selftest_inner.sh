#!/usr/bin/env bash
# hil/vm/selftest_inner.sh - the part of hil/vm/selftest.sh that runs INSIDE
# hil/run-with-vcan (natively in our netns, or in the QEMU guest).
#
# usage: selftest_inner.sh OUTDIR EXPECTED_CWD EXPECTED_ARG FRAMES
# Prints "ok NAME" / "FAIL NAME: why" per check, exits 1 if any failed.
set -euo pipefail

outdir=$1 want_cwd=$2 want_arg=$3 frames=$4
repo=$(cd "$(dirname "${BASH_SOURCE[0]}")/../.." && pwd)
fails=0
ok() { echo "ok $1"; }
bad() { echo "FAIL $1: $2"; fails=$((fails + 1)); }
chk() {  # chk NAME CMD...: ok if CMD succeeds
    local name=$1; shift
    if "$@" >/dev/null 2>&1; then ok "$name"; else bad "$name" "'$*' failed"; fi
}

mode=${HAAC_VCAN:-}
case $mode in native|vm) ok "HAAC_VCAN=$mode" ;; *) bad HAAC_VCAN "not set (got '$mode')" ;; esac
[ "${HAAC_VCAN_IFACES:-}" = "vcan0,vcan1" ] && ok "HAAC_VCAN_IFACES" || bad HAAC_VCAN_IFACES "'${HAAC_VCAN_IFACES:-}'"

# The interfaces, and nothing else but lo in this namespace.
if ip -details link show vcan0 | tee "$outdir/ip-details-$mode.txt" | grep -q ' vcan '; then
    ok "ip -details link show vcan0 (type vcan)"
else
    bad "ip -details link show vcan0" "no 'vcan' in: $(cat "$outdir/ip-details-$mode.txt")"
fi
chk "vcan1 exists" ip link show vcan1
chk "/sys/class/net/vcan0 exists" test -e /sys/class/net/vcan0
# A kernel with ipip/sit/gre loaded gives every new namespace its fallback
# tunnel devices (tunl0@NONE, ...): those are no way out either.
links=$(ip -o link show | awk -F': ' '{print $2}' | sed 's/@.*//' \
        | { grep -vxE 'lo|vcan0|vcan1|tunl0|sit0|ip6tnl0|gre0|gretap0|erspan0|ip_vti0|ip6_vti0|ip6gre0' || true; } | tr '\n' ' ')
[ -z "$links" ] && ok "only lo, vcan0, vcan1 in the namespace" || bad "namespace links" "unexpected: $links"
ip -o link show lo | grep -q 'state UNKNOWN\|UP' && ok "lo up" || bad "lo up" "$(ip -o link show lo)"

# Environment, arguments, working directory.
[ "$PWD" = "$want_cwd" ] && ok "cwd $PWD" || bad cwd "$PWD, expected $want_cwd"
[ "$want_arg" = "a b 'c' \"d\" \$e \\f" ] && ok "argument quoting" || bad "argument quoting" "got [$want_arg]"
[ "${HAAC_SELFTEST_TOKEN:-}" = "x y 'z' \"w\" \$v" ] && ok "HAAC_* passed" || bad "HAAC_* passed" "[${HAAC_SELFTEST_TOKEN:-}]"
[ -n "${PATH:-}" ] && [ -n "${HOME:-}" ] && ok "PATH and HOME set" || bad "PATH/HOME" "PATH=${PATH:-} HOME=${HOME:-}"

# Files: results under build/ reach the host; /tmp is writable; in the guest
# the rest of the root is read-only.
echo "$mode" > "$outdir/written-inside" && ok "write under build/" || bad "write under build/" "failed"
t=$(mktemp) && echo x > "$t" && rm -f "$t" && ok "/tmp writable" || bad "/tmp writable" "mktemp failed"
if [ "$mode" = vm ]; then
    if touch "$repo/.haac-ro-probe" 2>/dev/null; then
        rm -f "$repo/.haac-ro-probe"; bad "root read-only in the guest" "could write $repo"
    else
        ok "root read-only in the guest"
    fi
fi

# Output streams: the host side checks where these land.
echo "selftest-stdout-marker"
echo "selftest-stderr-marker" >&2

# cansend -> candump. candump needs a moment to bind (seconds under TCG):
# send once per 0.2 s until it has received one frame.
if command -v cansend >/dev/null && command -v candump >/dev/null; then
    dump=$outdir/candump-$mode.txt
    candump -n 1 -T 30000 vcan0 > "$dump" &
    cpid=$!
    n=0
    while kill -0 "$cpid" 2>/dev/null && [ $n -lt 100 ]; do
        cansend vcan0 123#DEADBEEF; sleep 0.2; n=$((n + 1))
    done
    wait "$cpid" || true
    if grep -q '123.*\[4\].*DE AD BE EF' "$dump"; then
        ok "cansend/candump round trip"
    else
        bad "cansend/candump round trip" "candump printed: $(cat "$dump")"
    fi
else
    bad "can-utils" "cansend/candump missing (Debian package can-utils)"
fi

# python-can and raw AF_CAN with the repository's venv; timings to JSON.
py=$repo/.venv/bin/python
if [ -x "$py" ]; then
    chk ".venv python imports can and numpy" "$py" -c 'import can, numpy'
    if "$py" "$repo/hil/vm/can_roundtrip.py" --iface vcan0 -n "$frames" --json "$outdir/roundtrip-$mode.json"; then
        ok "python-can and raw AF_CAN round trips ($frames frames)"
    else
        bad "round trips" "see $outdir/roundtrip-$mode.json"
    fi
else
    bad ".venv" "$py missing: run bash mk/bootstrap.sh"
fi

# The same raw round trip from C, without Python's cost (built by selftest.sh).
if [ -x "$outdir/can_rtt" ]; then
    if "$outdir/can_rtt" vcan0 "$frames" > "$outdir/rtt-c-$mode.json"; then
        ok "raw AF_CAN round trip from C: $(cat "$outdir/rtt-c-$mode.json")"
    else
        bad "raw AF_CAN round trip from C" "$(cat "$outdir/rtt-c-$mode.json")"
    fi
fi

echo "inner: $fails failed"
[ "$fails" -eq 0 ]
