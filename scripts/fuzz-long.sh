#!/usr/bin/env bash
# The long fuzz run of the front end (tests/fuzz.rs): CASES mutated scenes and as many mix files
# through the parsers, CASES/100 guarded static runs of the binary and as many DEM runs of small
# scenes, and CASES/100 mutated IDT scenes and mix files through run, idt and export-lammps --idt
# at whatever size and budget the mutation made (deadline 600 s each). Seeded: a failure prints its seed; rerun it with FUZZ_SEED=<seed> CASES=1.
#   scripts/fuzz-long.sh [CASES] [FIRST_SEED]     (default 100000 from seed 1000000)
set -euo pipefail
cd "$(dirname "$0")/.."
export HCPDEM_FUZZ_CASES="${1:-${CASES:-100000}}"
export HCPDEM_FUZZ_SEED="${2:-${FUZZ_SEED:-1000000}}"
echo "fuzz: ${HCPDEM_FUZZ_CASES} cases from seed ${HCPDEM_FUZZ_SEED}"
cargo test --release --test lib fuzz::long -- --ignored --nocapture --test-threads 1
