#!/usr/bin/env python3
"""The IDT cross-run's post-processor (scripts/lammps-idt.sh). Standard library only.

    python3 scripts/lammps_idt_results.py convert RUN_DIR [RUN_DIR ...]
    python3 scripts/lammps_idt_results.py compare HCPDEM_DIR LAMMPS_DIR [--elastic LAMMPS_UNBREAKABLE_DIR]

`convert` turns a LAMMPS run of an `hcpdem export-lammps --idt` deck (case-info.json, the
curve.lammps.txt and run.json LAMMPS wrote) into what `hcpdem idt --out` writes, so that
`hcpdem golden diff` reads both: curve.csv (time_s, strip_displacement_m, top_force_n,
bottom_force_n, bonds_broken: LAMMPS does not say which bonds broke in tension or shear) and
summary.json (the peak over the samples, the displacement there, S_t = 2P/(pi D t), the first
break: the load and displacement of the last sample before the first broken bond — the load
drops within the sample interval of a break near a strip —, steps, why it stopped).

`compare` prints, for hcpdem's run against LAMMPS's: the secant stiffness before the first break
(P(d)/d at d = 0.8 of the smaller first-break displacement, and the least-squares slope of P over
[0.2, 0.8] of it), the first-break load and displacement (the last sample before the first
break in both; hcpdem's at its exact step too), the peak, and with --elastic the unbreakable
LAMMPS run against hcpdem before hcpdem's first break and, from its dumped bond forces, where
PFC's rule and LAMMPS's combined rule would first break a bond.
"""

import argparse
import csv
import json
import math
import os


# run.json's stop code (the deck's `variable stop`)
STOPS = {0: "max_steps", 1: "post_peak", 2: "displacement_limit"}


def read_lammps_curve(path):
    rows = []
    with open(path) as f:
        for line in f:
            if line.startswith("#") or not line.strip():
                continue
            t, d, top, bottom, broken = (float(v) for v in line.split()[:5])
            rows.append({"time_s": t, "strip_displacement_m": d, "top_force_n": top, "bottom_force_n": bottom,
                         "bonds_broken": int(round(broken))})
    return rows


def read_hcpdem_curve(path):
    with open(path) as f:
        rows = []
        for r in csv.DictReader(f):
            rows.append({"time_s": float(r["time_s"]), "strip_displacement_m": float(r["strip_displacement_m"]),
                         "top_force_n": float(r["top_force_n"]), "bottom_force_n": float(r["bottom_force_n"]),
                         "bonds_broken": int(r["tensile_broken"]) + int(r["shear_broken"])})
    return rows


def first_break(rows):
    """The first sample with a broken bond: (load, displacement), or None."""
    for r in rows:
        if r["bonds_broken"] > 0:
            return r["top_force_n"], r["strip_displacement_m"]
    return None


def last_before_break(rows):
    """The last sample before the first broken bond: (load, displacement), or None."""
    prev = None
    for r in rows:
        if r["bonds_broken"] > 0:
            return (prev["top_force_n"], prev["strip_displacement_m"]) if prev else None
        prev = r
    return None


def peak(rows):
    r = max(rows, key=lambda r: r["top_force_n"])
    return r["top_force_n"], r["strip_displacement_m"]


def convert(run_dir):
    info = json.load(open(os.path.join(run_dir, "case-info.json")))
    run = json.load(open(os.path.join(run_dir, "run.json")))
    idt = info["run"]["idt"]
    rows = [r for r in read_lammps_curve(os.path.join(run_dir, "curve.lammps.txt")) if r["time_s"] > 0.0]
    with open(os.path.join(run_dir, "curve.csv"), "w") as f:
        f.write("time_s,strip_displacement_m,top_force_n,bottom_force_n,bonds_broken\n")
        for r in rows:
            f.write(f"{r['time_s']:.8e},{r['strip_displacement_m']:.8e},{r['top_force_n']:.8e},"
                    f"{r['bottom_force_n']:.8e},{r['bonds_broken']}\n")
    p, dp = peak(rows)
    fb = last_before_break(rows)
    thickness = info_thickness(run_dir)
    summary = {
        "name": f"LAMMPS: {info['title']}",
        "balls": info["balls"],
        "contacts": info["bonds"],
        "local_damping": info["run"]["local_damping"],
        "rate": {"rate_m_per_s": math.hypot(*idt["strips"][0]["velocity_m_per_s"])},
        "peak_force_n": p,
        "displacement_at_peak_m": dp,
        "indirect_tensile_strength_pa": 2.0 * p / (math.pi * idt["diameter_m"] * thickness),
        "first_break": {"load_n": fb[0], "displacement_m": fb[1]} if fb else None,
        "bonds_broken_total": run["bonds_broken"],
        "steps": run["steps"],
        "stop": STOPS.get(run["stop"], str(run["stop"])),
        "atoms_left": run["atoms"],
    }
    json.dump(summary, open(os.path.join(run_dir, "summary.json"), "w"), indent=2)
    return summary


def info_thickness(run_dir):
    """The thickness t from the data file's mass variable line of the input script."""
    with open(os.path.join(run_dir, "in.lammps")) as f:
        for line in f:
            if line.startswith("variable        mass_1 atom"):
                return float(line.split("*")[-1].split()[0])
    raise ValueError(f"{run_dir}/in.lammps: no mass_1 variable")


def snapshots(path):
    """{timestep: rows} of a LAMMPS text dump with several snapshots."""
    out, step, rows, it = {}, None, None, iter(open(path))
    for line in it:
        if line.startswith("ITEM: TIMESTEP"):
            step = int(next(it))
        elif line.startswith("ITEM: ATOMS") or line.startswith("ITEM: ENTRIES"):
            rows = out.setdefault(step, [])
        elif line.startswith("ITEM:"):
            rows = None
        elif rows is not None and line.strip():
            rows.append(line.split())
    return out


def break_rules(run_dir):
    """From an unbreakable run's bond dumps: at each dumped step the largest ratio of each rule,
    PFC's max(F_n/T_f for F_n > 0, |F_s|/S_f) and LAMMPS's F_n⁺/T_f + |F_s|/S_f, with F_n, F_s
    in hcpdem's convention (tension positive). Returns [(step, pfc, lammps, pfc_mode)]."""
    info = json.load(open(os.path.join(run_dir, "case-info.json")))
    types = {t["type"]: t for t in info["bond_types"]}
    atoms = snapshots(os.path.join(run_dir, "atoms.dump"))
    out = []
    for step, bonds in sorted(snapshots(os.path.join(run_dir, "bonds.dump")).items()):
        if step == 0:
            continue
        pos = {int(r[0]): (float(r[1]), float(r[2])) for r in atoms[step]}
        pfc, lmp, mode = 0.0, 0.0, None
        for a1, a2, btype, fx, fy in bonds:
            a1, a2, fx, fy = int(a1), int(a2), float(fx), float(fy)
            i, j = min(a1, a2), max(a1, a2)
            if a1 != i:  # the dumped force acts on a1; hcpdem's is the force on the lower id
                fx, fy = -fx, -fy
            (xi, yi), (xj, yj) = pos[i], pos[j]
            d = math.hypot(xj - xi, yj - yi)
            n = ((xj - xi) / d, (yj - yi) / d)
            f_n = fx * n[0] + fy * n[1]
            f_s = -fx * n[1] + fy * n[0]
            t = types[int(btype)]
            tensile = max(f_n, 0.0) / t["tensile_strength_n"]
            shear = abs(f_s) / t["shear_strength_n"]
            if max(tensile, shear) > pfc:
                pfc, mode = max(tensile, shear), "tensile" if tensile >= shear else "shear"
            lmp = max(lmp, tensile + shear)
        out.append((step, pfc, lmp, mode))
    return out


def crossing(series, k, dt_disp):
    """Displacement where column k of `series` first reaches 1 (linear between dumps), or None."""
    prev = None
    for row in series:
        if row[k] >= 1.0:
            if prev is None:
                return row[0] * dt_disp, row
            f = (1.0 - prev[k]) / (row[k] - prev[k])
            return (prev[0] + f * (row[0] - prev[0])) * dt_disp, row
        prev = row
    return None


def interp(rows, d):
    for a, b in zip(rows, rows[1:]):
        if a["strip_displacement_m"] <= d <= b["strip_displacement_m"]:
            f = (d - a["strip_displacement_m"]) / (b["strip_displacement_m"] - a["strip_displacement_m"])
            return a["top_force_n"] + f * (b["top_force_n"] - a["top_force_n"])
    return float("nan")


def slope(rows, lo, hi):
    pts = [(r["strip_displacement_m"], r["top_force_n"]) for r in rows if lo <= r["strip_displacement_m"] <= hi]
    n = len(pts)
    mx = sum(x for x, _ in pts) / n
    my = sum(y for _, y in pts) / n
    return sum((x - mx) * (y - my) for x, y in pts) / sum((x - mx) ** 2 for x, _ in pts)


def rel(a, b):
    return (a - b) / b


def compare(hc_dir, lmp_dir, elastic_dir):
    hs = json.load(open(os.path.join(hc_dir, "summary.json")))
    hrows = read_hcpdem_curve(os.path.join(hc_dir, "curve.csv"))
    ls = convert(lmp_dir)
    lrows = read_lammps_curve(os.path.join(lmp_dir, "curve.lammps.txt"))
    h_fb = first_break(hrows)
    l_fb = first_break(lrows)
    d_min = min(h_fb[1], l_fb[1]) if l_fb else h_fb[1]
    ds = 0.8 * d_min
    print(f"hcpdem: {hs['name']}: {hs['balls']} balls, {hs['contacts']} bonds, {hs['steps']} steps, stop {hs['stop']}")
    print(f"LAMMPS: {ls['balls']} balls, {ls['contacts']} bonds, {ls['steps']} steps, stop {ls['stop']}, "
          f"{ls['bonds_broken_total']} bonds broken, {ls['atoms_left']} atoms left")
    print()
    print("| quantity | hcpdem | LAMMPS | (LAMMPS − hcpdem)/hcpdem |")
    print("|---|---|---|---|")

    def row(name, h, l, fmt="{:.6g}"):
        print(f"| {name} | {fmt.format(h)} | {fmt.format(l)} | {rel(l, h):+.2%} |")

    row(f"secant stiffness P(d)/d at d = {ds * 1e3:.4g} mm (N/m)", interp(hrows, ds) / ds, interp(lrows, ds) / ds)
    row(f"slope of P over d = {0.2 * d_min * 1e3:.4g}…{ds * 1e3:.4g} mm (N/m)",
        slope(hrows, 0.2 * d_min, ds), slope(lrows, 0.2 * d_min, ds))
    if l_fb:
        h_lb, l_lb = last_before_break(hrows), last_before_break(lrows)
        row("first-break load: the last sample before it (N)", h_lb[0], l_lb[0])
        row("first-break displacement: the same sample (mm)", h_lb[1] * 1e3, l_lb[1] * 1e3)
    else:
        print("| first break | – | no bond broke | – |")
    fbx = hs.get("first_break") or {}
    if fbx:
        print(f"| hcpdem's first break at its exact step: {fbx['load_n']:.6g} N at {fbx['displacement_m'] * 1e3:.4g} mm,"
              f" {fbx['mode']}, {fbx['phases']} | | | |")
    hp, hdp = peak(hrows)
    lp, ldp = peak(lrows)
    row("peak load over the samples (N)", hp, lp)
    row("displacement at the peak (mm)", hdp * 1e3, ldp * 1e3)
    if elastic_dir:
        es = convert(elastic_dir)
        erows = read_lammps_curve(os.path.join(elastic_dir, "curve.lammps.txt"))
        d_e = 0.95 * h_fb[1]
        print()
        print(f"bonds unbreakable in LAMMPS ({es['steps']} steps, to {max(r['strip_displacement_m'] for r in erows) * 1e3:.3g} mm)"
              f" against hcpdem before its first break ({h_fb[1] * 1e3:.4g} mm):")
        print()
        print("| quantity | hcpdem | LAMMPS unbreakable | (LAMMPS − hcpdem)/hcpdem |")
        print("|---|---|---|---|")
        for frac in (0.25, 0.5, 0.75, 0.95):
            d = frac * h_fb[1]
            row(f"load at d = {d * 1e3:.4g} mm (N)", interp(hrows, d), interp(erows, d))
        row(f"slope of P over d = {0.2 * h_fb[1] * 1e3:.4g}…{d_e * 1e3:.4g} mm (N/m)",
            slope(hrows, 0.2 * h_fb[1], d_e), slope(erows, 0.2 * h_fb[1], d_e))
        row(f"load at hcpdem's first break ({fbx['displacement_m'] * 1e3:.4g} mm), N", fbx["load_n"],
            interp(erows, fbx["displacement_m"]))
        if os.path.exists(os.path.join(elastic_dir, "bonds.dump")):
            series = break_rules(elastic_dir)
            info = json.load(open(os.path.join(elastic_dir, "case-info.json")))
            v = math.hypot(*info["run"]["idt"]["strips"][0]["velocity_m_per_s"])
            per_step = v * info["run"]["dt_s"]
            every = info["run"]["idt"]["check_every"]
            print()
            print(f"break rules applied to the unbreakable LAMMPS run's bond forces (dumped every {every} steps ="
                  f" {every * per_step * 1e6:.3g} µm; linear between dumps):")
            print()
            print("| first break | hcpdem | from LAMMPS's bond forces | (LAMMPS − hcpdem)/hcpdem |")
            print("|---|---|---|---|")
            pfc = crossing(series, 1, per_step)
            comb = crossing(series, 2, per_step)
            if pfc:
                row(f"PFC's rule ({pfc[1][3]}): displacement (mm)", fbx["displacement_m"] * 1e3, pfc[0] * 1e3)
                row("PFC's rule: load there (N)", fbx["load_n"], interp(erows, pfc[0]))
            if comb:
                lb = last_before_break(lrows)
                row("LAMMPS's combined rule: displacement (mm), against LAMMPS's breaking run", lb[1] * 1e3,
                    comb[0] * 1e3)
                row("LAMMPS's combined rule: load there (N), against LAMMPS's breaking run", lb[0],
                    interp(erows, comb[0]))


def main():
    p = argparse.ArgumentParser(description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter)
    sub = p.add_subparsers(dest="cmd", required=True)
    c = sub.add_parser("convert")
    c.add_argument("runs", nargs="+")
    k = sub.add_parser("compare")
    k.add_argument("hcpdem")
    k.add_argument("lammps")
    k.add_argument("--elastic")
    a = p.parse_args()
    if a.cmd == "convert":
        for d in a.runs:
            s = convert(d)
            print(f"{d}: peak {s['peak_force_n']:.6g} N at {s['displacement_at_peak_m']:.4g} m, stop {s['stop']}")
    else:
        compare(a.hcpdem, a.lammps, a.elastic)


if __name__ == "__main__":
    main()
