#!/usr/bin/env python3
"""The IDT cross-run's post-processor (scripts/lammps-idt.sh). Standard library only.

    python3 scripts/lammps_idt_results.py convert RUN_DIR [RUN_DIR ...]
    python3 scripts/lammps_idt_results.py compare HCPDEM_DIR LAMMPS_DIR [--elastic LAMMPS_UNBREAKABLE_DIR]

`convert` turns a LAMMPS run of an `hcpdem export-lammps --idt` deck (case-info.json, the
curve.lammps.txt and run.json LAMMPS wrote) into what `hcpdem idt --out` writes, so that
`hcpdem golden diff` reads both: curve.csv (time_s, strip_displacement_m, top_force_n,
bottom_force_n, bonds_broken: LAMMPS does not say which bonds broke in tension or shear) and
summary.json (the peak over the samples, the displacement there, S_t = 2P/(pi D t), the first
break: the first sample with a broken bond, steps, why it stopped).

`compare` prints, for hcpdem's run against LAMMPS's: the secant stiffness before the first break
(P(d)/d at d = 0.8 of the smaller first-break displacement, and the least-squares slope of P over
[0.2, 0.8] of it), the first-break load and displacement (hcpdem: at its exact step and at its
first sample with a broken bond, as LAMMPS's is), the peak, and with --elastic the unbreakable
LAMMPS run against hcpdem before hcpdem's first break.
"""

import argparse
import csv
import json
import math
import os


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
    fb = first_break(rows)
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
        "stop": run["stop"],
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
        row("first-break load, first sample with a break (N)", h_fb[0], l_fb[0])
        row("first-break displacement, same sample (mm)", h_fb[1] * 1e3, l_fb[1] * 1e3)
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
