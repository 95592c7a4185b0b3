#!/usr/bin/env bash
# make demo: the main job end to end, into out/.
#   1. section III reproduction (SIL, cases 1-4, claims C1-C6)  -> out/paper/
#   2. a HIL run of case 3 over vcan, with the whole bus logged  -> out/hil/case3/
#   3. section IV rig: the calibration against Table 2 (PD-AC's row), then
#      the recordings, PD-AC 300-1600 and HAAC 600-1600 rpm        -> out/rig/
#   4. the vibration report (Table 2, Fig. 11, claim C7 three ways, velocity
#      and zones, spectra and Campbell diagram, report.html)       -> out/vib/
#   5. claims C1-C6 over a Monte-Carlo sweep (plant errors, noise, delay;
#      100 samples of sweeps/robustness.toml, all cores)          -> out/robustness/
# Where the kernel has no CAN, step 2 runs in a QEMU guest (hil/run-with-vcan);
# the rig recordings then run with the drive in-process (SIL: the same drive
# code, without the socket), because 200 s of lockstep at 800 Hz take about an
# hour in the emulated guest; with native vcan they run over CAN.
set -euo pipefail
cd "$(dirname "$0")/.."
haac=.venv/bin/haac
mkdir -p out

echo "demo 1/5: paper reproduction (section III) -> out/paper"
$haac paper --out out/paper

echo "demo 2/5: HIL, case 3 over vcan (firmware process + python-can) -> out/hil/case3"
HAAC_VM_RW="$PWD" hil/run-with-vcan --timeout 3000 -- \
    $haac hil --controller haac --disturbance 1 --duration 10 --out out/hil/case3

if hil/run-with-vcan --mode native -- true 2>/dev/null; then link=can; else link=sil; fi
echo "demo 3/5: test-rig calibration (PD-AC's Table 2 row; SIL) -> out/rig/calibration"
$haac rig calibrate --out out/rig/calibration --check
echo "demo 3/5: test-rig recordings (section IV, link: $link) -> out/rig"
rig() {
    if [ "$link" = can ]; then
        HAAC_VM_RW="$PWD" hil/run-with-vcan --timeout 7200 -- $haac hil rig --link can "$@"
    else
        $haac hil rig --link sil "$@"
    fi
}
rig --controller pdac --speeds 300:1600:100 --dwell 10 --out out/rig
rig --controller haac --speeds 600:1600:100 --dwell 10 --out out/rig

echo "demo 4/5: vibration report (Table 2, Fig. 11, C7 three ways, velocity zones, spectra, report.html) -> out/vib"
$haac vib report out/rig/pdac.csv out/rig/haac.csv --out out/vib --compare-paper

echo "demo 5/5: robustness of claims C1-C6 (Monte-Carlo sweep, 100 samples) -> out/robustness"
$haac paper --robustness --samples 100 --out out/robustness --quiet

echo
echo "make demo: done"
echo "  out/paper/report.md    section III: metrics, claims C1-C6, figures"
echo "  out/hil/case3/         HIL run: run.csv, metrics.json, bus.log (candump), firmware.log, figures"
echo "  out/rig/               rig recordings ($link): pdac.csv, haac.csv (+ .json)"
echo "  out/rig/calibration/   calibration.md: rig parameters fitted to PD-AC's Table 2 row, HAAC's predicted"
echo "  out/vib/table.md       Table 2 next to the paper's numbers, claim C7 three ways; velocity RMS and"
echo "                         zones A-D, peaks and orders per speed; fig11.png, fig-severity.png,"
echo "                         fig-psd.png, fig-campbell.png; speeds.csv, peaks.csv, psd.csv, table.json"
echo "  out/vib/report.html    the same as one self-contained page (figures embedded)"
echo "  out/robustness/        robustness.md: C1-C6 over plant errors, noise, delay; sweep/runs.parquet"
