#!/usr/bin/env python3
"""Turn the output of LAMMPS runs of `hcpdem export-lammps` decks into one results file for
`hcpdem check --results` (spec/cases-export.md). Standard library only.

    python3 scripts/lammps_results.py --out results.json [--contacts] RUN_DIR [RUN_DIR ...]

Each RUN_DIR holds case-info.json (from the export) and, after LAMMPS ran there, results.json
(the scalars LAMMPS computed itself: the measured wall force and the apparent modulus),
bonds.dump (force on the first atom of each bond) and atoms.dump (final positions). From the
bond forces it computes each contact's normal and shear force in hcpdem's convention (n from the
lower ball id i to j, t = (-n_y, n_x), tension positive, force on i = F_n n + F_s t) and, where the
case grades it, the first-break stress by PFC's rule under linear scaling.
"""

import argparse
import json
import math
import os
import sys

sys.path.insert(0, os.path.dirname(os.path.abspath(__file__)))
import hcpdem_neutral as hn  # noqa: E402


def read_dump_rows(path, columns):
    """Rows after the last ITEM: header of a LAMMPS text dump."""
    with open(path) as f:
        lines = f.read().split("\n")
    start = max(k for k, line in enumerate(lines) if line.startswith("ITEM: ATOMS") or line.startswith("ITEM: ENTRIES"))
    return [line.split()[:columns] for line in lines[start + 1:] if line.strip()]


def process(run_dir, with_contacts):
    info = json.load(open(os.path.join(run_dir, "case-info.json")))
    scalars = json.load(open(os.path.join(run_dir, "results.json")))
    types = {t["type"]: t for t in info["bond_types"]}
    pos = {int(r[0]): (float(r[1]), float(r[2])) for r in read_dump_rows(os.path.join(run_dir, "atoms.dump"), 3)}
    contacts, fn, fs = [], [], []
    for a1, a2, btype, fx, fy in read_dump_rows(os.path.join(run_dir, "bonds.dump"), 5):
        a1, a2, btype, fx, fy = int(a1), int(a2), int(btype), float(fx), float(fy)
        i, j = min(a1, a2), max(a1, a2)
        if a1 != i:  # the dumped force acts on a1; hcpdem's is the force on the lower id
            fx, fy = -fx, -fy
        n, t = hn.contact_frame(*pos[i], *pos[j])
        t_ = types[btype]
        contacts.append({"i": i - 1, "j": j - 1, "bonded": True,
                         "tensile_strength_n": t_["tensile_strength_n"], "shear_strength_n": t_["shear_strength_n"]})
        fn.append(fx * n[0] + fy * n[1])
        fs.append(fx * t[0] + fy * t[1])
    order = sorted(range(len(contacts)), key=lambda k: (contacts[k]["i"], contacts[k]["j"]))
    contacts, fn, fs = [contacts[k] for k in order], [fn[k] for k in order], [fs[k] for k in order]
    rows = list(scalars["results"])
    load = info["run"]["load"]
    if load["first_break"]:
        force = next(r["value"] for r in rows if r["quantity"] == "top_wall_force_n")
        brk = hn.first_break_factor(contacts, fn, fs)
        stress = force / load["stress_area_m2"]
        rows.append({"case": info["case"], "quantity": "first_break_stress_pa",
                     "value": brk[0] * stress if brk else float("nan")})
    if with_contacts:
        rows += hn.contact_rows(info["case"], contacts, fn, fs)
    run = scalars.get("run", {})
    print(f"{info['case']}: {info['bond_style']}, {run.get('steps')} steps (ramp {run.get('ramp_steps')}), "
          f"force ratio {run.get('unbalanced_ratio')} ({'converged' if run.get('converged') else 'NOT converged'})",
          file=sys.stderr)
    return rows, scalars.get("solver", "LAMMPS"), bool(run.get("converged"))


def main():
    p = argparse.ArgumentParser(description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter)
    p.add_argument("runs", nargs="+", help="run directories (export + LAMMPS output)")
    p.add_argument("--out", required=True, help="results file to write (JSON)")
    p.add_argument("--contacts", action="store_true", help="also write every contact force")
    args = p.parse_args()
    rows, solvers, unconverged = [], set(), []
    for d in args.runs:
        r, solver, converged = process(d, args.contacts)
        rows += r
        solvers.add(solver)
        if not converged:
            unconverged.append(d)
    hn.write_results(args.out, "dynamic", ", ".join(sorted(solvers)), rows)
    if unconverged:
        print(f"warning: not converged within the step budget: {' '.join(unconverged)}", file=sys.stderr)
    if any(isinstance(r["value"], float) and math.isnan(r["value"]) for r in rows):
        print("warning: some values are NaN", file=sys.stderr)


if __name__ == "__main__":
    main()
