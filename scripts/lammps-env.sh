# Locate a LAMMPS executable with the BPM package (sourced by the LAMMPS scripts).
#
# Sets LMP_BIN (the real executable), MPIRUN (empty when only one rank can run) and
# LMP_VERSION, or LMP_BIN="" when no LAMMPS is found. Looks, in order, at:
#   $LMP                 an lmp executable (with $MPIRUN beside it, if you have one);
#   $LAMMPS_VENV         a venv with `pip install 'lammps[mpi]'`;
#   `lmp` on PATH        if it is the pip wheel's wrapper, its venv is used.
# The pip wheel's binary needs the mpich wheel's libmpi.so.12: LD_LIBRARY_PATH=<venv>/lib.

lammps_from_venv() {
    local venv=$1 bin
    bin=$(ls "$venv"/lib/python3*/site-packages/lammps/lmp 2>/dev/null | head -n 1)
    [ -n "$bin" ] && [ -x "$bin" ] || return 1
    LMP_BIN=$bin
    export LD_LIBRARY_PATH="$venv/lib${LD_LIBRARY_PATH:+:$LD_LIBRARY_PATH}"
    MPIRUN=""
    [ -x "$venv/bin/mpirun" ] && MPIRUN="$venv/bin/mpirun"
    return 0
}

LMP_BIN=""
MPIRUN=${MPIRUN:-}
if [ -n "${LMP:-}" ]; then
    LMP_BIN=$LMP
elif [ -n "${LAMMPS_VENV:-}" ]; then
    lammps_from_venv "$LAMMPS_VENV" || true
elif command -v lmp >/dev/null 2>&1; then
    wrapper=$(command -v lmp)
    lammps_from_venv "$(dirname "$wrapper")/.." || LMP_BIN=$wrapper
fi
LMP_VERSION=""
if [ -n "$LMP_BIN" ]; then
    # read the whole help text first: `lmp -h | grep -q` would kill lmp with SIGPIPE under pipefail
    lmp_help=$("$LMP_BIN" -h 2>/dev/null || true)
    if ! grep -q "bpm/rotational" <<< "$lmp_help"; then
        echo "warning: $LMP_BIN does not run or has no BPM package (bond_style bpm/rotational)" >&2
        LMP_BIN=""
    fi
    LMP_VERSION=$(sed -n 's/^Large-scale Atomic\/Molecular Massively Parallel Simulator - //p' <<< "$lmp_help" | head -n 1)
fi

# The hcpdem binary: $HCPDEM, or a release build of this checkout.
hcpdem_binary() {
    if [ -z "${HCPDEM:-}" ]; then
        cargo build --release --quiet
        HCPDEM="$(cargo metadata --format-version 1 --no-deps | python3 -c 'import json,sys; print(json.load(sys.stdin)["target_directory"])')/release/hcpdem"
    fi
}

# Exit 0 with a loud "skipped: no LAMMPS" when none was found.
require_lammps() {
    if [ -z "$LMP_BIN" ]; then
        no_lammps
        exit 0
    fi
}

no_lammps() {
    echo "=================================================================="
    echo "skipped: no LAMMPS"
    echo "  (no lmp with the BPM package: set LMP=/path/to/lmp or LAMMPS_VENV=<venv>;"
    echo "   install: python3 -m venv <venv> && <venv>/bin/pip install 'lammps[mpi]')"
    echo "=================================================================="
}
