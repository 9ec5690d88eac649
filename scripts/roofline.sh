#!/usr/bin/env bash
# The DEM kernel against this machine's ceilings (issue 18.4; method: docs/performance.md).
#
#   scripts/roofline.sh [BALLS [STEPS]]            (default 100000 balls, 300 steps)
#
# 1. Builds and runs scripts/roofline.c (one core): the clock, the AVX2 and scalar multiply + add
#    peaks (no FMA: the kernel's bits forbid contraction), the sqrt + div throughput, and the STREAM
#    triad over 384 KiB, 12, 24 and 96 MiB — each the best of 21 passes in thread CPU time.
# 2. Runs `hcpdem bench-dem --balls BALLS --steps STEPS --json` on each path in HCPDEM_PATHS
#    (default "scalar avx2"; add avx512 on a CPU that has it), ROUNDS times (default 3), and prints
#    its ball-steps per CPU-second against:
#    - bench-dem's own bandwidth bound (its triad over 96 MiB / the bytes it counts per ball-step:
#      the figure issue 18 asks to reach 0.7 of);
#    - the bandwidth bound at the triad of the size nearest the kernel's working set;
#    - the arithmetic bound: the path's multiply + add peak over the flops per ball-step counted from
#      src/dynamics/kernel/sweep.rs (FLOPS_PER_CONTACT per contact, FLOPS_PER_BALL per ball; see
#      docs/performance.md for the count);
#    - the divider bound: one sqrt and one div per contact and one sqrt per ball on the divider.
# Environment: HCPDEM (default: the release build of this checkout), HCPDEM_PATHS, ROUNDS.
set -euo pipefail
cd "$(dirname "$0")/.."
BALLS=${1:-100000}
STEPS=${2:-300}
ROUNDS=${ROUNDS:-3}
HCPDEM_PATHS=${HCPDEM_PATHS:-scalar avx2}
# counted from the code (docs/performance.md, "Flops per ball-step"): per contact of a plain block
# 17 multiplies, 19 adds/subtracts, 1 sqrt, 1 div; per ball (integrate) 20 multiplies, 14 adds, 1 sqrt
FLOPS_PER_CONTACT=38
FLOPS_PER_BALL=35
. scripts/lammps-env.sh
hcpdem_binary
WORK=target/roofline
mkdir -p "$WORK"
gcc -O3 -mavx2 -mno-fma -ffp-contract=off scripts/roofline.c -o "$WORK/roofline"
echo "date: $(date -u +%Y-%m-%dT%H:%MZ)"
echo "machine: $(lscpu | sed -n 's/^Model name: *//p' | head -n 1), $(nproc --all) CPUs, L2 $(lscpu | sed -n 's/^L2 cache: *//p'), L3 $(lscpu | sed -n 's/^L3 cache: *//p'); load at start $(cut -d' ' -f1-3 /proc/loadavg)"
"$WORK/roofline" | tee "$WORK/ceilings.txt"
for round in $(seq 1 "$ROUNDS"); do
    for path in $HCPDEM_PATHS; do
        "$HCPDEM" bench-dem --balls "$BALLS" --steps "$STEPS" --path "$path" --json > "$WORK/bench-$path-$round.json"
        echo "$round $path $(cut -d' ' -f1 /proc/loadavg)" >> "$WORK/rounds.txt.tmp"
    done
done
mv "$WORK/rounds.txt.tmp" "$WORK/rounds.txt"
python3 - "$WORK" "$FLOPS_PER_CONTACT" "$FLOPS_PER_BALL" <<'EOF'
import json, statistics, sys
work, fpc, fpb = sys.argv[1], float(sys.argv[2]), float(sys.argv[3])
ceil = dict(line.split() for line in open(f"{work}/ceilings.txt"))
ceil = {k: float(v) for k, v in ceil.items()}
rounds = [line.split() for line in open(f"{work}/rounds.txt")]
by_path = {}
for rnd, path, load in rounds:
    r = json.load(open(f"{work}/bench-{path}-{rnd}.json"))
    by_path.setdefault(path, []).append((r, float(load)))
first = next(iter(by_path.values()))[0][0]
cpb0 = first["contacts"] / first["balls"]
flops0 = fpc * cpb0 + fpb
print()
print("per ball-step, counted: %.1f flops (%.3f contacts per ball), %.1f bytes moved; %.3f flop/byte"
      % (flops0, cpb0, first["bytes_moved_per_ball_step"], flops0 / first["bytes_moved_per_ball_step"]))
hdr = "%-7s %-11s %-10s %-22s %-22s %-22s %-22s %s" % (
    "path", "ball-st/CPU-s", "GFLOP/s", "÷ bench-dem bound", "÷ triad bound (set)", "÷ flop bound", "÷ divider bound", "load")
print(hdr)
for path, runs in by_path.items():
    fracs = {k: [] for k in ("bd", "bw", "fl", "dv")}
    for r, load in runs:
        rate = r["ball_steps_per_cpu_s"]
        cpb = r["contacts"] / r["balls"]
        flops = fpc * cpb + fpb
        wset = r["bytes_per_ball"] * r["balls"] + r["bytes_per_contact"] * r["contacts"]
        # the triad of the nearest size not smaller than the working set (or the largest)
        sizes = [(384 << 10, "384KiB"), (12 << 20, "12MiB"), (24 << 20, "24MiB"), (96 << 20, "96MiB")]
        name = next((n for s, n in sizes if s >= wset), "96MiB")
        bw_bound = ceil[f"triad_gbs_{name}"] * 1e9 / r["bytes_moved_per_ball_step"]
        peak = ceil["peak_avx2_gflops"] if path in ("avx2", "avx512") else ceil["peak_scalar_gflops"]
        fl_bound = peak * 1e9 / flops
        lanes = 4 if path == "avx2" else (8 if path == "avx512" else 1)
        # sqrt_div_avx2_per_ns: contacts' (sqrt, div) pairs per ns in 4 lanes; a ball's one sqrt
        # counted as half a pair; scalar: the same divider one lane at a time (an upper bound)
        pairs = cpb + 0.5
        dv_bound = ceil["sqrt_div_avx2_per_ns"] * 1e9 * (lanes / 4.0 if lanes >= 4 else 1.0) / pairs
        f = (rate / r["roofline_ball_steps_per_s"], rate / bw_bound, rate / fl_bound, rate / dv_bound)
        for k, v in zip(fracs, f):
            fracs[k].append(v)
        print("%-7s %-13.3e %-10.2f %-22s %-22s %-22s %-22s %.2f" % (
            path, rate, rate * flops / 1e9,
            "%.3f (of %.3e)" % (f[0], r["roofline_ball_steps_per_s"]),
            "%.3f (of %.3e, %s)" % (f[1], bw_bound, name),
            "%.3f (of %.3e)" % (f[2], fl_bound),
            "%.3f (of %.3e)" % (f[3], dv_bound), load))
    print("%-7s median ÷ bench-dem bound %.3f (%.3f–%.3f), ÷ triad bound %.3f, ÷ flop bound %.3f, ÷ divider bound %.3f"
          % (path, statistics.median(fracs["bd"]), min(fracs["bd"]), max(fracs["bd"]), statistics.median(fracs["bw"]),
             statistics.median(fracs["fl"]), statistics.median(fracs["dv"])))
EOF
