#!/usr/bin/env bash
# IDT cross-run (issue 9 §3): export the CI-size IDT with `hcpdem export-lammps --idt`, run it in
# LAMMPS (bonds breaking by LAMMPS's BPM rule, and bonds unbreakable to isolate the elastic
# mapping), run hcpdem on the same scene, and compare the secant stiffness before the first
# break, the first-break load and the peak (scripts/lammps_idt_results.py), and the curves with
# `hcpdem golden diff` at stated tolerances.
#
#   scripts/lammps-idt.sh [WORK_DIR]
#
# Environment: LMP / LAMMPS_VENV (see scripts/lammps-env.sh), SCENE (default
# spec/scenes/idt/idt_ci_mix1_seed7.toml), RANKS (default "1"; "1 2" adds a 2-rank run of the
# breaking deck), ELASTIC_MM (the unbreakable run's displacement limit, mm; default 2),
# HCPDEM (default: cargo run --release). Prints "skipped: no LAMMPS" and exits 0 when no LAMMPS
# is found. Exit status 1 when the elastic curves differ beyond the tolerances below.
#
# Tolerances of the golden diffs, and why:
# - elastic (LAMMPS unbreakable against hcpdem, up to 0.95 of hcpdem's first-break displacement,
#   from 0.1 mm on: the first 0.1 mm is the strip's start-up rattle, which local damping
#   applied to different half-step velocities — velocity Verlet against the staggered scheme —
#   changes by tens of percent, as damping 0.69 against 0.7 does in hcpdem alone): per point
#   50 N + 5% (the load fluctuates between samples by a few percent in both codes);
# - breaking (LAMMPS's BPM rule against PFC's separate tests): reported, not graded — the combined
#   rule breaks bonds earlier, so the curves part at LAMMPS's first break.
set -euo pipefail
cd "$(dirname "$0")/.."
. scripts/lammps-env.sh
require_lammps
WORK=${1:-target/lammps-idt}
SCENE=${SCENE:-spec/scenes/idt/idt_ci_mix1_seed7.toml}
RANKS=${RANKS:-1}
ELASTIC_MM=${ELASTIC_MM:-2}
hcpdem_binary
mkdir -p "$WORK"
echo "LAMMPS: $LMP_BIN ($LMP_VERSION); mpirun: ${MPIRUN:-none}"
echo "machine: $(lscpu | sed -n 's/^Model name: *//p' | head -n 1), $(nproc) CPUs, load $(cut -d' ' -f1-3 /proc/loadavg); $(date -u +%Y-%m-%dT%H:%MZ)"
echo "scene: $SCENE"

lammps_run() { # DIR NP
    local d=$1 np=$2 start
    start=$(date +%s.%N)
    if [ "$np" = 1 ]; then
        (cd "$d" && "$LMP_BIN" -in in.lammps -log log.lammps -screen none)
    else
        (cd "$d" && "$MPIRUN" -np "$np" "$LMP_BIN" -in in.lammps -log log.lammps -screen none)
    fi
    printf '  LAMMPS np=%s %-28s %6.1f s wall\n' "$np" "$(basename "$d")" "$(awk "BEGIN { print $(date +%s.%N) - $start }")"
}

rm -rf "$WORK/hcpdem" "$WORK"/lammps-*
start=$(date +%s.%N)
"$HCPDEM" run "$SCENE" --solver dem --out "$WORK/hcpdem" --json > /dev/null
printf '  hcpdem %-35s %6.1f s wall\n' "" "$(awk "BEGIN { print $(date +%s.%N) - $start }")"
"$HCPDEM" export-lammps --idt "$SCENE" --unbreakable --max-displacement-m "$(awk "BEGIN { print $ELASTIC_MM / 1000 }")" \
    --out "$WORK/lammps-elastic"
lammps_run "$WORK/lammps-elastic" 1
for np in $RANKS; do
    if [ "$np" != 1 ] && [ -z "$MPIRUN" ]; then
        echo "skipped: $np ranks (no mpirun found next to LAMMPS)"
        continue
    fi
    "$HCPDEM" export-lammps --idt "$SCENE" --out "$WORK/lammps-np$np" > /dev/null
    lammps_run "$WORK/lammps-np$np" "$np"
done
python3 scripts/lammps_idt_results.py convert "$WORK"/lammps-*

status=0
for np in $RANKS; do
    [ -d "$WORK/lammps-np$np" ] || continue
    echo
    echo "== hcpdem against LAMMPS ($np MPI rank(s)), bonds breaking (LAMMPS: its BPM rule)"
    python3 scripts/lammps_idt_results.py compare "$WORK/hcpdem" "$WORK/lammps-np$np" --elastic "$WORK/lammps-elastic"
done

# the elastic curves, from 0.1 mm to 0.95 of hcpdem's first-break displacement
x_hi=$(python3 -c "import json,sys; print(0.95*json.load(open(sys.argv[1]))['first_break']['displacement_m'])" "$WORK/hcpdem/summary.json")
clip() { # IN OUT: keep the rows with 1e-4 <= strip displacement <= x_hi
    awk -F, -v hi="$x_hi" 'NR == 1 || ($2 >= 1e-4 && $2 <= hi)' "$1" > "$2"
}
clip "$WORK/hcpdem/curve.csv" "$WORK/elastic-hcpdem.csv"
clip "$WORK/lammps-elastic/curve.csv" "$WORK/elastic-lammps.csv"
echo
echo "== golden diff: LAMMPS bonds unbreakable against hcpdem, 0.1 mm … $(awk "BEGIN { printf \"%.4g\", $x_hi * 1000 }") mm (50 N + 5% per point)"
"$HCPDEM" golden diff "$WORK/elastic-hcpdem.csv" "$WORK/elastic-lammps.csv" --abs-tol 50 --rel-tol 0.05 \
    --svg "$WORK/elastic-overlay.svg" | sed -n '1,12p' || status=1
for np in $RANKS; do
    [ -d "$WORK/lammps-np$np" ] || continue
    echo
    echo "== golden diff: LAMMPS ($np rank(s)) bonds breaking against hcpdem, whole curve (reported, not graded)"
    "$HCPDEM" golden diff "$WORK/hcpdem" "$WORK/lammps-np$np" --abs-tol 50 --rel-tol 0.05 --summary-rel-tol 0.05 \
        --svg "$WORK/breaking-overlay-np$np.svg" | sed -n '1,40p' || true
done
exit $status
