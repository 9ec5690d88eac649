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
# HCPDEM (default: cargo run --release), REUSE=1 (keep the runs already in WORK_DIR that
# finished — their run.json or summary.json exists — and only compare). Prints "skipped: no LAMMPS" and exits 0 when no LAMMPS
# is found. Exit status 1 when the elastic curves differ beyond the tolerances below.
#
# Tolerances of the golden diffs, and why:
# - elastic, graded (LAMMPS unbreakable against hcpdem, from 0.6 mm to 0.95 of hcpdem's
#   first-break displacement): per point 50 N + 2%. Before 0.6 mm the strip's start-up rattle
#   dominates: local damping acts on velocities half a step apart (velocity Verlet against the
#   staggered scheme), and the rattle is that sensitive to damping in hcpdem alone (damping 0.69
#   against 0.7 parts the curves beyond 50 N + 1% up to 0.72 mm: docs/golden-review.md, the worked example "Reviewing golden-curve
#   diffs"). The window and the 2% were set after the first comparison (which had 19 of 1481
#   points from 0.1 mm beyond 50 N + 5%, all before 0.55 mm); the diff from 0.1 mm is printed too.
# - breaking (LAMMPS's BPM rule against PFC's separate tests): reported, not graded — the combined
#   rule breaks the first bond earlier, so the curves part at LAMMPS's first break.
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
    if [ "${REUSE:-0}" = 1 ] && [ -f "$d/run.json" ]; then
        echo "  LAMMPS np=$np $(basename "$d"): reused"
        return
    fi
    start=$(date +%s.%N)
    if [ "$np" = 1 ]; then
        (cd "$d" && "$LMP_BIN" -in in.lammps -log log.lammps -screen none)
    else
        (cd "$d" && "$MPIRUN" -np "$np" "$LMP_BIN" -in in.lammps -log log.lammps -screen none)
    fi
    printf '  LAMMPS np=%s %-28s %6.1f s wall\n' "$np" "$(basename "$d")" "$(awk "BEGIN { print $(date +%s.%N) - $start }")"
}

export_deck() { # DIR ARGS...: export unless REUSE keeps a finished run there
    local d=$1
    shift
    if [ "${REUSE:-0}" = 1 ] && [ -f "$d/run.json" ]; then
        return
    fi
    rm -rf "$d"
    "$HCPDEM" export-lammps --idt "$SCENE" "$@" --out "$d" > /dev/null
}

if [ "${REUSE:-0}" != 1 ] || [ ! -f "$WORK/hcpdem/summary.json" ]; then
    rm -rf "$WORK/hcpdem"
    start=$(date +%s.%N)
    "$HCPDEM" run "$SCENE" --solver dem --out "$WORK/hcpdem" --json > /dev/null
    printf '  hcpdem %-35s %6.1f s wall\n' "" "$(awk "BEGIN { print $(date +%s.%N) - $start }")"
fi
export_deck "$WORK/lammps-elastic" --unbreakable --max-displacement-m "$(awk "BEGIN { print $ELASTIC_MM / 1000 }")"
lammps_run "$WORK/lammps-elastic" 1
for np in $RANKS; do
    if [ "$np" != 1 ] && [ -z "$MPIRUN" ]; then
        echo "skipped: $np ranks (no mpirun found next to LAMMPS)"
        continue
    fi
    export_deck "$WORK/lammps-np$np"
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

# the elastic curves up to 0.95 of hcpdem's first-break displacement
x_hi=$(python3 -c "import json,sys; print(0.95*json.load(open(sys.argv[1]))['first_break']['displacement_m'])" "$WORK/hcpdem/summary.json")
clip() { # IN OUT FROM: keep the rows with FROM <= strip displacement <= x_hi
    awk -F, -v lo="$3" -v hi="$x_hi" 'NR == 1 || ($2 >= lo && $2 <= hi)' "$1" > "$2"
}
mm() { awk "BEGIN { printf \"%.4g\", $1 * 1000 }"; }
for from in 1e-4 6e-4; do
    clip "$WORK/hcpdem/curve.csv" "$WORK/elastic-hcpdem-$from.csv" "$from"
    clip "$WORK/lammps-elastic/curve.csv" "$WORK/elastic-lammps-$from.csv" "$from"
done
echo
echo "== golden diff: LAMMPS bonds unbreakable against hcpdem, $(mm 1e-4) … $(mm "$x_hi") mm (50 N + 5% per point; reported)"
"$HCPDEM" golden diff "$WORK/elastic-hcpdem-1e-4.csv" "$WORK/elastic-lammps-1e-4.csv" --abs-tol 50 --rel-tol 0.05 \
    --svg "$WORK/elastic-overlay.svg" | sed -n '1,30p' || true
echo
echo "== golden diff: LAMMPS bonds unbreakable against hcpdem, $(mm 6e-4) … $(mm "$x_hi") mm (50 N + 2% per point; graded)"
"$HCPDEM" golden diff "$WORK/elastic-hcpdem-6e-4.csv" "$WORK/elastic-lammps-6e-4.csv" --abs-tol 50 --rel-tol 0.02 \
    | sed -n '1,30p' || status=1
for np in $RANKS; do
    [ -d "$WORK/lammps-np$np" ] || continue
    echo
    echo "== golden diff: LAMMPS ($np rank(s)) bonds breaking against hcpdem, whole curve (reported, not graded)"
    "$HCPDEM" golden diff "$WORK/hcpdem" "$WORK/lammps-np$np" --abs-tol 50 --rel-tol 0.05 --summary-rel-tol 0.05 \
        --svg "$WORK/breaking-overlay-np$np.svg" | sed -n '1,40p' || true
done
exit $status
