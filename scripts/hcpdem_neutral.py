"""Shared helpers for programs that read hcpdem's neutral case files and write results files
(spec/cases-export.md). Standard library only. Written from the format's documentation, not from
hcpdem's code."""

import json
import math


def read_case(path):
    """A case.json (plain or gzip) as a dict (schema hcpdem-neutral-case/1)."""
    with open(path) as f:
        case = json.load(f)
    if case.get("schema") != "hcpdem-neutral-case/1":
        raise SystemExit(f"{path}: schema {case.get('schema')!r}, expected 'hcpdem-neutral-case/1'")
    return case


def contact_frame(xi, yi, xj, yj):
    """Unit normal n from ball i to ball j and the tangent t = (-n_y, n_x)."""
    dx, dy = xj - xi, yj - yi
    d = math.hypot(dx, dy)
    n = (dx / d, dy / d)
    return n, (-n[1], n[0])


def first_break_factor(contacts, fn, fs, combined=False):
    """PFC contact-bond rule under proportional loading: the smallest factor by which the forces
    can be scaled before a bonded contact reaches its tensile strength (F_n > 0) or its shear
    strength (|F_s|). Forces below 1e-12 of the largest force are round-off of an exact zero.
    Returns (factor, index, mode) or None when nothing can break."""
    largest = max([abs(v) for v in fn] + [abs(v) for v in fs] + [0.0])
    floor = 1e-12 * largest
    best = None
    for k, c in enumerate(contacts):
        tf, sf = c.get("tensile_strength_n"), c.get("shear_strength_n")
        if not c["bonded"] or tf is None or sf is None:
            continue
        f_n = fn[k] if abs(fn[k]) > floor else 0.0
        f_s = fs[k] if abs(fs[k]) > floor else 0.0
        tensile = tf / f_n if f_n > 0.0 else math.inf
        shear = sf / abs(f_s) if f_s != 0.0 else math.inf
        factor, mode = (tensile, "tensile_break") if tensile <= shear else (shear, "shear_break")
        if combined:  # wrong on purpose: F_n/T + |F_s|/S = 1
            used = max(f_n, 0.0) / tf + abs(f_s) / sf
            factor = 1.0 / used if used > 0.0 else math.inf
        if math.isfinite(factor) and (best is None or factor < best[0]):
            best = (factor, k, mode)
    return best


def scalar_rows(case, top_wall_force_n, fn, fs, ignore_thickness=False, combined_break=False, fixed_strain=False):
    """The graded scalar rows of a case from the force on the measured wall and the contact forces
    (the keyword flags make them wrong on purpose)."""
    load = case["load"]
    thickness = 1.0 if ignore_thickness else case["thickness_m"]
    strain = 1e-4 if fixed_strain else load["strain"]
    stress = top_wall_force_n / (load["width_m"] * thickness)
    rows = [
        {"case": case["id"], "quantity": "top_wall_force_n", "value": top_wall_force_n},
        {"case": case["id"], "quantity": "apparent_modulus_pa", "value": stress / strain},
    ]
    if "first_break_stress_pa" in case["required"]:
        brk = first_break_factor(case["contacts"], fn, fs, combined_break)
        rows.append({"case": case["id"], "quantity": "first_break_stress_pa",
                     "value": brk[0] * stress if brk else float("nan")})
    return rows


def contact_rows(case_id, contacts, fn, fs):
    """Rows `contact.<i>.<j>.fn_n` and `.fs_n`."""
    rows = []
    for k, c in enumerate(contacts):
        rows.append({"case": case_id, "quantity": f"contact.{c['i']}.{c['j']}.fn_n", "value": fn[k]})
        rows.append({"case": case_id, "quantity": f"contact.{c['i']}.{c['j']}.fs_n", "value": fs[k]})
    return rows


def write_results(path, method, solver, rows):
    """A results file (JSON) for `hcpdem check --results`."""
    with open(path, "w") as f:
        json.dump({"method": method, "solver": solver, "results": rows}, f, indent=0)
        f.write("\n")
