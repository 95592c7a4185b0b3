#!/usr/bin/env bash
# bench-target.sh - `make bench-target`: instructions per control step on the
# emulated targets (QEMU -icount) and on the host (callgrind), per SYNC cycle
# of the drive on CANopen (targets with CANOPEN := 1), the per-function
# profile of HAAC, the size and stack reports, then docs/performance.md.
#
#   bash mk/bench-target.sh QEMU BUILD CROSS_COMPILE
#
# Raw outputs stay in BUILD/bench/ (*.txt as printed, *.json for the report).
set -euo pipefail
qemu=$1 build=$2 cross=$3
out="$build/bench"
mkdir -p "$out"
shift=7 # see tests/bench/bench_clock.h: 3.2 SysTick counts per instruction

# the targets, their backends and QEMU machines: mk/targets/<name>.mk
mapfile -t specs < <(python3 mk/targets.py list BACKEND TEST_MACHINE CANOPEN)
bench_qemu() { # target machine [program: bench, bench_sync]
    local prog=${3:-bench} txt="$out/$1.txt"
    [ "$prog" = bench ] || txt="$out/$1-${prog#bench_}.txt"
    "$qemu" -M "$2" -nographic -monitor none -serial none \
        -semihosting-config enable=on,target=native -icount shift=$shift \
        -kernel "$build/$1/bench/$prog.elf" >"$txt" 2>&1
}
echo "bench: emulated targets (QEMU -icount shift=$shift), host (callgrind)"
pids=() names=()
for spec in "${specs[@]}"; do
    read -r name backend machine canopen <<<"$spec"
    bench_qemu "$name" "$machine" & pids+=($!)
    names+=("$name")
    if [ "$canopen" = 1 ]; then
        bench_qemu "$name" "$machine" bench_sync & pids+=($!)
        names+=("$name-sync")
    fi
done
python3 mk/bench_callgrind.py --json "$out/host.json" \
    "$build/bench-host/bench_f32" "$build/bench-host/bench_q16" "$build/bench-host/bench_sync_f32" >"$out/host.txt"
rc=0
for p in "${pids[@]}"; do wait "$p" || rc=1; done
for n in "${names[@]}"; do cat "$out/$n.txt"; done | grep -E '^BENCH' || true
grep -E '^BENCH' "$out/host.txt" || true
if [ $rc -ne 0 ]; then
    echo "bench: an emulated run failed:" >&2
    for n in "${names[@]}"; do cat "$out/$n.txt" >&2; done
    exit 1
fi
sizes=() stacks=()
for spec in "${specs[@]}"; do
    read -r name backend machine canopen <<<"$spec"
    python3 mk/qemu_profile.py --qemu "$qemu" --machine "$machine" \
        --elf "$build/$name/bench/bench_prof.elf" --entry "ctrl_step_$backend" \
        --json "$out/profile-$name.json" >"$out/profile-$name.txt"
    cat "$out/profile-$name.txt"
    sizes+=("$name=$build/$name/haac-drive.elf")
    stacks+=(--target "$name=$build/$name/haac-drive.elf:$build/$name")
done
python3 mk/target_size.py --size "${cross}size" --json "$out/size.json" "${sizes[@]}" \
    >"$out/size.txt" || true
python3 mk/stack_usage.py --objdump "${cross}objdump" --nm "${cross}nm" --hints mk/stack_hints.txt \
    --json "$out/stack.json" "${stacks[@]}" >"$out/stack.txt" || true
python3 mk/perf_report.py --dir "$out" --out docs/performance.md \
    --qemu-version "$("$qemu" --version | head -n1)" \
    --cc-version "$("${cross}gcc" --version | head -n1)" \
    --host-cc-version "$(${CC:-gcc} --version | head -n1)" \
    --valgrind-version "$(valgrind --version)"
echo "bench: wrote docs/performance.md (raw outputs in $out/)"
