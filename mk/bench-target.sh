#!/usr/bin/env bash
# bench-target.sh - `make bench-target`: instructions per control step on the
# emulated targets (QEMU -icount) and on the host (callgrind), the per-function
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

bench_qemu() { # target machine
    "$qemu" -M "$2" -nographic -monitor none -serial none \
        -semihosting-config enable=on,target=native -icount shift=$shift \
        -kernel "$build/$1/bench/bench.elf" >"$out/$1.txt" 2>&1
}
echo "bench: emulated targets (QEMU -icount shift=$shift), host (callgrind)"
bench_qemu stm32f4 mps2-an386 & p1=$!
bench_qemu cortex-m3-fixed mps2-an385 & p2=$!
python3 mk/bench_callgrind.py --json "$out/host.json" \
    "$build/bench-host/bench_f32" "$build/bench-host/bench_q16" >"$out/host.txt"
rc=0
wait $p1 || rc=1
wait $p2 || rc=1
cat "$out/stm32f4.txt" "$out/cortex-m3-fixed.txt" "$out/host.txt" | grep -E '^BENCH' || true
if [ $rc -ne 0 ]; then
    echo "bench: an emulated run failed:" >&2
    cat "$out/stm32f4.txt" "$out/cortex-m3-fixed.txt" >&2
    exit 1
fi
python3 mk/qemu_profile.py --qemu "$qemu" --machine mps2-an386 \
    --elf "$build/stm32f4/bench/bench_prof.elf" --entry ctrl_step_f32 \
    --json "$out/profile-stm32f4.json" >"$out/profile-stm32f4.txt"
python3 mk/qemu_profile.py --qemu "$qemu" --machine mps2-an385 \
    --elf "$build/cortex-m3-fixed/bench/bench_prof.elf" --entry ctrl_step_q16 \
    --json "$out/profile-cortex-m3-fixed.json" >"$out/profile-cortex-m3-fixed.txt"
cat "$out/profile-stm32f4.txt" "$out/profile-cortex-m3-fixed.txt"
python3 mk/target_size.py --size "${cross}size" --json "$out/size.json" \
    stm32f4="$build/stm32f4/haac-drive.elf" cortex-m3-fixed="$build/cortex-m3-fixed/haac-drive.elf" \
    >"$out/size.txt" || true
python3 mk/stack_usage.py --objdump "${cross}objdump" --nm "${cross}nm" --hints mk/stack_hints.txt \
    --json "$out/stack.json" \
    --target stm32f4="$build/stm32f4/haac-drive.elf:$build/stm32f4" \
    --target cortex-m3-fixed="$build/cortex-m3-fixed/haac-drive.elf:$build/cortex-m3-fixed" \
    >"$out/stack.txt" || true
python3 mk/perf_report.py --dir "$out" --out docs/performance.md \
    --qemu-version "$("$qemu" --version | head -n1)" \
    --cc-version "$("${cross}gcc" --version | head -n1)" \
    --host-cc-version "$(${CC:-gcc} --version | head -n1)" \
    --valgrind-version "$(valgrind --version)"
echo "bench: wrote docs/performance.md (raw outputs in $out/)"
