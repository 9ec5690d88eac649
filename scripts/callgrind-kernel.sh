#!/usr/bin/env bash
# Instructions per ball-step of the DEM step under callgrind (repeatable on a loaded machine, unlike
# timings): for each hcpdem binary given, the difference of the instructions of two runs that differ
# only in their step count, over balls × the extra steps — so the set-up (lattice or specimen,
# layout, the stream triad of bench-dem) cancels.
#
#   scripts/callgrind-kernel.sh HCPDEM [HCPDEM2 ...]
#
# Cases: the bench lattice (`bench-dem --balls 100000`, steps 2 and 12, path $PATH_SIMD, default
# avx2; callgrind runs AVX2 but not AVX-512) and the CI-size IDT specimen of Mix 1
# (`idt --ball-radius-m 0.0015 --max-steps 1000` and 11000: 912 balls of mastic, aggregate and rubber
# with several laws, strips approaching and loading, no bond broken yet; the default path, the
# widest the CPU reports to valgrind). Environment: PATH_SIMD (the bench lattice only), WORK.
set -euo pipefail
PATH_SIMD=${PATH_SIMD:-avx2}
WORK=${WORK:-target/callgrind}
mkdir -p "$WORK"
ir() { # OUT CMD...: instructions collected
    local out=$1
    shift
    valgrind --tool=callgrind --callgrind-out-file="$out" "$@" 2>&1 >/dev/null | sed -n 's/.*Collected : //p'
}
echo "load at start $(cut -d' ' -f1-3 /proc/loadavg); valgrind $(valgrind --version)"
printf '%-40s %-22s %-22s\n' binary "bench lattice Ir/ball-step" "CI IDT Ir/ball-step"
for bin in "$@"; do
    tag=$(echo "$bin" | tr '/' '_')
    a=$(ir "$WORK/$tag-bench-2.out" "$bin" bench-dem --balls 100000 --steps 2 --path "$PATH_SIMD")
    b=$(ir "$WORK/$tag-bench-12.out" "$bin" bench-dem --balls 100000 --steps 12 --path "$PATH_SIMD")
    balls=$("$bin" bench-dem --balls 100000 --steps 1 --path "$PATH_SIMD" --json | python3 -c 'import json,sys; print(json.load(sys.stdin)["balls"])')
    c=$(ir "$WORK/$tag-idt-1000.out" "$bin" idt --ball-radius-m 0.0015 --max-steps 1000 --allow-unconverged --out "$WORK/$tag-idt-1000")
    d=$(ir "$WORK/$tag-idt-11000.out" "$bin" idt --ball-radius-m 0.0015 --max-steps 11000 --allow-unconverged --out "$WORK/$tag-idt-11000")
    n=$(python3 -c 'import json,sys; print(json.load(open(sys.argv[1]))["balls"])' "$WORK/$tag-idt-1000/summary.json")
    printf '%-40s %-22s %-22s\n' "$bin" \
        "$(python3 -c "print('%.2f' % ((${b//,/} - ${a//,/}) / ($balls * 10)))")" \
        "$(python3 -c "print('%.2f' % ((${d//,/} - ${c//,/}) / ($n * 10000)))")"
done
