#!/usr/bin/env bash
# Mutation testing of hcpdem's own physics with cargo-mutants (issue 15 item 4b; docs/mutants.md).
# Not part of .ci/run: a module takes from one hour (contact) to many (statics) on 2 shared cores.
#
#   scripts/mutants.sh [--iterate] [--score] [MODULE...] [-- CARGO_MUTANTS_ARGS...]
#
# MODULE is one of: contact theory statics kernel lab (default: contact theory statics).
#   --iterate  retest only the mutants not caught by the previous runs of the module (cargo-mutants
#              --iterate): the rerun after new tests.
#   --score    run nothing; print the scores of what mutants.out/ holds.
#   after --    extra arguments for cargo mutants (e.g. `-- --re 'path.rs:4[0-9][0-9]'`).
#
# Each module's run goes to mutants.out/<module>/mutants.out/ (cargo-mutants' own layout: caught.txt,
# missed.txt, timeout.txt, unviable.txt, outcomes.json, a log per mutant; the run before is moved to
# mutants.out.old/). mutants.out/ is git-ignored. mutants.out/<module>/ledger.tsv keeps the latest
# outcome of every mutant over all runs (an --iterate run retests only the survivors), and the score
# printed is computed from it:
#     score = caught / (caught + missed)
# with unviable mutants (the mutated code does not compile) excluded, and timeouts counted as caught:
# a mutant that makes the test subset run past --timeout (see below) hangs the test suite, which fails CI; every timeout is listed in docs/mutants.md
# with what it does. The score with timeouts excluded is printed too.
#
# How: cargo-mutants mutates the worktree in place (--in-place: one mutant at a time, the source
# restored after each; DO NOT edit the tree while a run goes on) and builds each mutant with the
# `iter` profile of Cargo.toml (release optimisation, debug = 0, incremental, 256 codegen units:
# seconds to rebuild hcpdem after a one-line change on an idle machine; the release and test
# profiles are untouched) into the worktree's own target/iter, so nothing is rebuilt from scratch
# (a copy of the tree would have another path and rebuild hcpdem in full: ~20 min at load 14). It
# builds only the library's unit tests and the integration-test crate (-C --lib -C --test=lib: no
# examples, benches, binaries) and runs the module's test subset below.
#
# Timeouts: --timeout $MUTANTS_TIMEOUT_S (default 180 s) per test run, over 4x the subset's wall
# time on this machine at load ~15 (2 cores shared with other jobs).
# MUTANTS_TESTS="filter ..." replaces the module's test subset (e.g. a targeted rerun).
set -euo pipefail
cd "$(dirname "$0")/.."

# --- the test subsets ----------------------------------------------------------------------------
# Libtest filters (substrings of test names; a filter matches in both test binaries: `theory::`
# selects the unit tests theory::tests::* and tests/theory.rs). Each subset is the tests that
# exercise the module's code with numbers checked against an independent expectation, minus those
# that take more than ~2 s and add no check the others lack (named in SKIP_COMMON). Measured wall
# time of the subset on this machine (2 cores, load ~6): ~13 s.
#
# The static oracle, the closed forms and the contact law are one chain (statics builds its frames
# with contact::ball_ball, theory and lab compare both), so contact, theory and statics share one
# subset:
#   contact::tests  theory::tests  statics::...::tests  calibrate::tests   (unit tests, lib)
#   theory::        tests/theory.rs: closed forms against the static oracle and the homogenised cell
#   statics::       tests/statics.rs: the spec/cases.json vectors (every closed form of
#                   spec/equations.md with its expected value), the static oracle's properties
#                   (linearity, scaling, equilibrium, exact series formulas), the validation table
#   conformance::static_oracle   the neutral suite's static cases run on the static oracle
#                   (unilateral contacts, several radii, thickness ≠ 1, rotated boxes)
#   conformance::idt_case        the IDT case read through the sequentially linear path
#   cases::export_round_trips    exported cases solved again (solve_unilateral, several radii)
#   idt::static_path             the sequentially linear path on a linear box is the linear solve
#   kernel::the_lanes_follow_update_linear_bond   the DEM kernel's law against contact.rs
#   dynamic_cases::dem::         the dynamic cases with closed-form answers run on the DEM
#                                (ball_wall, the contact law's dynamics)
PHYSICS_FILTERS=(
  contact::tests theory:: calibrate::tests statics::
  conformance::static_oracle conformance::idt_case cases::export_round_trips idt::static_path
  kernel::the_lanes_follow_update_linear_bond dynamic_cases::dem::
)
# largest_lattice_200x400 (6 s): one more size of the box checks that the smaller sizes make;
# one_wall_stiffness (2 s): a fit of the wall stiffness, the box modulus it calls is checked by
# rigid_wall_box_deficit_is_geometric and the spec vectors.
SKIP_COMMON=(largest_lattice_200x400 one_wall_stiffness_cannot_reproduce)

# The DEM kernel (later round; provisional): its unit tests (lanes against scalar), the bit-identity
# of every SIMD path, the law against contact.rs, the dynamic closed-form cases and the small twin
# checks against the static oracle.
KERNEL_FILTERS=(
  dynamics::kernel kernel:: dynamic_cases::dem:: dem::twin_check_small_scenes dem::energy_balance
  dem::twin_first_break dem::runs_are_bit_identical dem::golden_digest contact::tests
)
KERNEL_SKIP=(every_path_gives_the_same_bits_on_the_ci_idt)
# The lab (later round; provisional): what drives the oracles and reads their answers.
LAB_FILTERS=(
  lab:: theory:: statics:: conformance::static_oracle conformance::idt_case idt::static_path
  idt::flat_platens idt::curved_strips dem::twin_check_small_scenes dem::twin_first_break rate::slow
  golden::validation_values
)

module_files() {
  case "$1" in
    contact) echo "src/contact.rs" ;;
    theory) echo "src/theory.rs" ;;
    statics) echo "src/statics/*.rs" ;;
    kernel) echo "src/dynamics/kernel/*.rs" ;;
    lab) echo "src/lab/*.rs" ;;
    *) echo "mutants.sh: unknown module '$1' (contact, theory, statics, kernel, lab)" >&2; exit 2 ;;
  esac
}

module_test_args() {
  local filters=() skips=("${SKIP_COMMON[@]}")
  case "$1" in
    contact | theory | statics) filters=("${PHYSICS_FILTERS[@]}") ;;
    kernel) filters=("${KERNEL_FILTERS[@]}"); skips+=("${KERNEL_SKIP[@]}") ;;
    lab) filters=("${LAB_FILTERS[@]}") ;;
  esac
  printf '%s\n' "${filters[@]}"
  for s in "${skips[@]}"; do printf -- '--skip\n%s\n' "$s"; done
}

# --- scores --------------------------------------------------------------------------------------
# merge MODULE: fold the latest run's outcome files into the module's ledger
merge() {
  python3 - "mutants.out/$1" <<'EOF'
import os, sys
root = sys.argv[1]
ledger_path = os.path.join(root, "ledger.tsv")
ledger = {}
if os.path.exists(ledger_path):
    for line in open(ledger_path, encoding="utf-8"):
        name, status = line.rstrip("\n").split("\t")
        ledger[name] = status
run = os.path.join(root, "mutants.out")
for status in ["caught", "missed", "timeout", "unviable"]:
    p = os.path.join(run, status + ".txt")
    if os.path.exists(p):
        for line in open(p, encoding="utf-8"):
            if line.strip():
                ledger[line.rstrip("\n")] = status
with open(ledger_path + ".tmp", "w", encoding="utf-8") as f:
    for name in sorted(ledger):
        f.write(f"{name}\t{ledger[name]}\n")
os.replace(ledger_path + ".tmp", ledger_path)
EOF
}

# score MODULE: the ledger against the current list of mutants
score() {
  local m="$1" list
  list=$(mktemp)
  # shellcheck disable=SC2046
  cargo mutants --list $(for f in $(module_files "$m"); do printf -- '-f %s ' "$f"; done) > "$list" 2> /dev/null
  python3 - "$m" "mutants.out/$m/ledger.tsv" "$list" <<'EOF'
import os, sys
module, ledger_path, list_path = sys.argv[1:4]
names = [l.rstrip("\n") for l in open(list_path, encoding="utf-8") if l.strip()]
ledger = {}
if os.path.exists(ledger_path):
    for line in open(ledger_path, encoding="utf-8"):
        name, status = line.rstrip("\n").split("\t")
        ledger[name] = status
count = {s: 0 for s in ["caught", "missed", "timeout", "unviable", "untested"]}
for n in names:
    count[ledger.get(n, "untested")] += 1
stale = sum(1 for n in ledger if n not in set(names))
c, m, t = count["caught"], count["missed"], count["timeout"]
with_t = (c + t) / (c + t + m) if c + t + m else float("nan")
without_t = c / (c + m) if c + m else float("nan")
print(f"{module:8} mutants {len(names):5}  caught {c:5}  missed {m:4}  timeout {t:4}  unviable {count['unviable']:4}"
      f"  untested {count['untested']:5}  score {100 * with_t:6.2f} %  (timeouts excluded: {100 * without_t:6.2f} %)"
      + (f"  [{stale} ledger entries no longer listed]" if stale else ""))
EOF
  rm -f "$list"
}

# --- main ----------------------------------------------------------------------------------------
iterate=() only_score=0 modules=() extra=()
while [ $# -gt 0 ]; do
  case "$1" in
    --iterate) iterate=(--iterate) ;;
    --score) only_score=1 ;;
    --) shift; extra=("$@"); break ;;
    *) modules+=("$1") ;;
  esac
  shift
done
[ ${#modules[@]} -gt 0 ] || modules=(contact theory statics)
for m in "${modules[@]}"; do module_files "$m" > /dev/null; done

if [ "$only_score" = 0 ]; then
  cargo mutants --version
  timeout="${MUTANTS_TIMEOUT_S:-180}"
  for m in "${modules[@]}"; do
    mkdir -p "mutants.out/$m"
    files=()
    for f in $(module_files "$m"); do files+=(-f "$f"); done
    if [ -n "${MUTANTS_TESTS:-}" ]; then
      read -r -a test_args <<< "$MUTANTS_TESTS"
    else
      mapfile -t test_args < <(module_test_args "$m")
    fi
    echo "== $m: ${files[*]}; tests: ${test_args[*]}"
    echo "   started $(date -u +%FT%TZ), load: $(cut -d' ' -f1-3 /proc/loadavg)"
    start=$(date +%s)
    # exit status 2 = some mutants missed, 3 = some timed out: results, not failures of the run
    status=0
    CARGO_INCREMENTAL=1 CARGO_MUTANTS_MINIMUM_TEST_TIMEOUT=30 cargo mutants "${files[@]}" "${iterate[@]}" \
      --output "mutants.out/$m" --profile iter --in-place --no-shuffle \
      --timeout "$timeout" --build-timeout 1800 \
      -C --lib -C --test=lib "${extra[@]}" -- -- "${test_args[@]}" || status=$?
    echo "   cargo mutants exit status $status after $(( $(date +%s) - start )) s"
    merge "$m" # also after an interrupted run: the outcomes it has are kept
    if [ "$status" -ne 0 ] && [ "$status" -ne 2 ] && [ "$status" -ne 3 ]; then
      echo "mutants.sh: cargo mutants failed on $m (status $status)" >&2
      exit "$status"
    fi
  done
fi
for m in "${modules[@]}"; do score "$m"; done
