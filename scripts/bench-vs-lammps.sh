#!/usr/bin/env bash
# hcpdem's DEM kernel against LAMMPS on the same lattice (issue 10): `hcpdem bench-dem`, LAMMPS
# `bond_style bpm/rotational` (the same physics: normal + shear springs, rotation, Cundall damping,
# wall springs) and LAMMPS `bond_style harmonic` (normal springs on point masses, viscous damping:
# a code doing less physics), one thread and one MPI rank each, interleaved for ROUNDS rounds.
# Prints ball-steps per CPU-second of each and, per round, hcpdem/LAMMPS-bpm and
# hcpdem/LAMMPS-harmonic. Only ratios within one round mean much on a shared machine.
#
#   scripts/bench-vs-lammps.sh [BALLS [ROUNDS]]          (default 100000 balls, 3 rounds)
#
# Environment: HCPDEM_STEPS (default 300), BPM_STEPS (default 100), HARMONIC_STEPS (default 300),
# HCPDEM_PATHS (SIMD paths of bench-dem, each timed every round; default "default", the widest the
# CPU has; e.g. "scalar avx2 avx512"), LMP / LAMMPS_VENV (scripts/lammps-env.sh), HCPDEM (default:
# the release build of this checkout).
# Prints "skipped: no LAMMPS" and exits 0 when no LAMMPS is found.
set -euo pipefail
cd "$(dirname "$0")/.."
. scripts/lammps-env.sh
require_lammps
BALLS=${1:-100000}
ROUNDS=${2:-3}
HCPDEM_STEPS=${HCPDEM_STEPS:-300}
BPM_STEPS=${BPM_STEPS:-100}
HARMONIC_STEPS=${HARMONIC_STEPS:-300}
HCPDEM_PATHS=${HCPDEM_PATHS:-default}
hcpdem_binary
export OMP_NUM_THREADS=1
WORK=target/bench-vs-lammps
mkdir -p "$WORK"
# the decks are re-exported each run; LAMMPS's logs in them make hcpdem refuse to replace them
rm -rf "$WORK/bpm" "$WORK/harmonic"
"$HCPDEM" export-lammps --bench-balls "$BALLS" --bench-steps "$BPM_STEPS" --bonds bpm --out "$WORK/bpm" > /dev/null
"$HCPDEM" export-lammps --bench-balls "$BALLS" --bench-steps "$HARMONIC_STEPS" --bonds harmonic --out "$WORK/harmonic" > /dev/null

echo "date: $(date -u +%Y-%m-%dT%H:%MZ)"
echo "machine: $(lscpu | sed -n 's/^Model name: *//p' | head -n 1), $(nproc --all) CPUs; load at start $(cut -d' ' -f1-3 /proc/loadavg) (shared machine)"
echo "LAMMPS: $LMP_VERSION ($LMP_BIN), 1 MPI rank, OMP_NUM_THREADS=1"
echo "hcpdem: $("$HCPDEM" --version), bench-dem --balls $BALLS --steps $HCPDEM_STEPS"
echo "steps timed: hcpdem $HCPDEM_STEPS, LAMMPS bpm/rotational $BPM_STEPS, LAMMPS harmonic $HARMONIC_STEPS"

# ball-steps per CPU-second of a LAMMPS log: atoms × steps / (loop time × CPU use)
lammps_rate() {
    python3 - "$1" <<'EOF'
import re, sys
text = open(sys.argv[1]).read()
loop = re.findall(r"Loop time of ([0-9.eE+-]+) on 1 procs for (\d+) steps with (\d+) atoms", text)[-1]
cpu = re.findall(r"([0-9.]+)% CPU use with 1 MPI tasks x 1 OpenMP threads", text)[-1]
seconds, steps, atoms = float(loop[0]), int(loop[1]), int(loop[2])
print(f"{atoms * steps / (seconds * float(cpu) / 100.0):.4e} {atoms * steps / seconds:.4e}")
EOF
}

# ball-steps per CPU-second and per wall second of `bench-dem --json` on stdin
hcpdem_rate() {
    python3 -c '
import json, sys
r = json.load(sys.stdin)
print("%.4e %.4e" % (r["ball_steps_per_cpu_s"], r["ball_steps_per_s"]))'
}

printf '%-6s %-8s %-26s %-26s %-26s %10s %10s  %s\n' round path "hcpdem (per CPU-s, wall)" \
    "LAMMPS bpm (CPU-s, wall)" "LAMMPS harmonic (CPU-s, wall)" "h/bpm" "h/harm" load
for round in $(seq 1 "$ROUNDS"); do
    (cd "$WORK/bpm" && "$LMP_BIN" -in in.lammps -log log.lammps -screen none)
    b=$(lammps_rate "$WORK/bpm/log.lammps")
    (cd "$WORK/harmonic" && "$LMP_BIN" -in in.lammps -log log.lammps -screen none)
    m=$(lammps_rate "$WORK/harmonic/log.lammps")
    read -r bc bw <<< "$b"
    read -r mc mw <<< "$m"
    for path in $HCPDEM_PATHS; do
        args=()
        [ "$path" = default ] || args=(--path "$path")
        h=$("$HCPDEM" bench-dem --balls "$BALLS" --steps "$HCPDEM_STEPS" ${args[@]+"${args[@]}"} --json | hcpdem_rate)
        read -r hc hw <<< "$h"
        printf '%-6s %-8s %-26s %-26s %-26s %10.3f %10.3f  %s\n' "$round" "$path" "$hc $hw" "$bc $bw" "$mc $mw" \
            "$(awk "BEGIN { print $hc / $bc }")" "$(awk "BEGIN { print $hc / $mc }")" "$(cut -d' ' -f1 /proc/loadavg)"
    done
done
echo "(ratios are ball-steps per CPU-second, hcpdem over LAMMPS, within the same round)"
