#!/usr/bin/env bash
# LAMMPS cross-run (issue 9 §3): export the spec scenes with `hcpdem export-lammps`, run LAMMPS
# on 1 MPI rank and on 2 MPI ranks, turn its output into results files
# (scripts/lammps_results.py) and grade them with `hcpdem check --results`.
#
#   scripts/lammps-cross-run.sh [WORK_DIR]
#
# Environment: LMP / LAMMPS_VENV (see scripts/lammps-env.sh), SCENES (space-separated scene file
# stems; default: every spec scene), RANKS (default "1 2"), HCPDEM (default: cargo run --release).
# Prints "skipped: no LAMMPS" and exits 0 when no LAMMPS is found. Exit status 1 when a grade fails.
set -euo pipefail
cd "$(dirname "$0")/.."
. scripts/lammps-env.sh
require_lammps
WORK=${1:-target/lammps-cross-run}
RANKS=${RANKS:-1 2}
hcpdem_binary
SCENES=${SCENES:-$(ls spec/scenes/*.toml | xargs -n 1 basename | sed 's/\.toml$//')}
mkdir -p "$WORK"
echo "LAMMPS: $LMP_BIN ($LMP_VERSION); mpirun: ${MPIRUN:-none}"
echo "machine: $(lscpu | sed -n 's/^Model name: *//p' | head -n 1), $(nproc) CPUs, load $(cut -d' ' -f1-3 /proc/loadavg); $(date -u +%Y-%m-%dT%H:%MZ)"
status=0
for np in $RANKS; do
    if [ "$np" != 1 ] && [ -z "$MPIRUN" ]; then
        echo "skipped: $np ranks (no mpirun found next to LAMMPS)"
        continue
    fi
    dirs=()
    for s in $SCENES; do
        d="$WORK/np$np/$s"
        rm -rf "$d"
        "$HCPDEM" export-lammps "spec/scenes/$s.toml" --out "$d" > /dev/null
        start=$(date +%s.%N)
        if [ "$np" = 1 ]; then
            (cd "$d" && "$LMP_BIN" -in in.lammps -log log.lammps -screen none)
        else
            (cd "$d" && "$MPIRUN" -np "$np" "$LMP_BIN" -in in.lammps -log log.lammps -screen none)
        fi
        printf '  np=%s %-36s %6.1f s wall\n' "$np" "$s" "$(awk "BEGIN { print $(date +%s.%N) - $start }")"
        dirs+=("$d")
    done
    python3 scripts/lammps_results.py --contacts --out "$WORK/results-np$np.json" "${dirs[@]}"
    echo
    echo "== LAMMPS on $np MPI rank(s), graded by hcpdem check --results $WORK/results-np$np.json"
    if ! "$HCPDEM" check --results "$WORK/results-np$np.json" > "$WORK/grade-np$np.txt"; then
        status=1
    fi
    "$HCPDEM" check --results "$WORK/results-np$np.json" --json > "$WORK/grade-np$np.json" || true
    python3 - "$WORK/grade-np$np.json" <<'EOF'
import json, sys
g = json.load(open(sys.argv[1]))
by_case = {}
for r in g["rows"]:
    by_case.setdefault(r["case"], {})[r["quantity"]] = r
contacts = {c["case"]: c for c in g["contacts"]}
print(f"| case | oracle modulus (Pa) | LAMMPS (Pa) | rel. error | first break rel. error | worst contact force error / F_max | verdict |")
print("|---|---|---|---|---|---|---|")
for case, q in by_case.items():
    m = q.get("apparent_modulus_pa", {})
    fb = q.get("first_break_stress_pa")
    c = contacts.get(case)
    ok = all(r["verdict"] == "pass" for r in q.values()) and (c is None or c["failed"] == 0)
    fmt = lambda r: f"{r['error']:+.2e}" if r and r.get("error") is not None else "-"
    print(f"| {case} | {m.get('expected', float('nan')):.6e} | {m.get('got', float('nan')):.6e} | {fmt(m)} | "
          f"{fmt(fb)} | {c['worst'][1]:.2e} | {'PASS' if ok else 'FAIL'} |" if c else
          f"| {case} | {m.get('expected', float('nan')):.6e} | {m.get('got', float('nan')):.6e} | {fmt(m)} | {fmt(fb)} | - | {'PASS' if ok else 'FAIL'} |")
print(f"overall: {'PASS' if g['pass'] else 'FAIL'} (tolerances for {g['method']} solvers)")
EOF
    tail -n 1 "$WORK/grade-np$np.txt"
done
exit $status
