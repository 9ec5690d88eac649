#!/usr/bin/env python3
"""An independent static solver of hcpdem's neutral case files (spec/cases-export.md), in pure
Python (standard library only): assembles the linear stiffness of the ball lattice and its wall
springs from the documented conventions, factors it with a banded Cholesky, and writes a results
file for `hcpdem check --results`.

    python3 scripts/neutral_solve.py --out results.json CASES_DIR/<id>/case.json [...]

Unbonded contacts (`bonded: false`) and unilateral wall contacts (`bilateral: false`) are
compression-only and frictionless: an active-set iteration opens the closed one that pulls hardest
or closes the open one that penetrates deepest, one at a time, until none is on the wrong side.
Rotation DOFs are modelled when any contact has ks > 0, as a = R w (m); a zero pivot (the
force-free counter-rotation of a square lattice with ks > 0) pins that unknown, which changes no
force.

Wrong on purpose (to see the checker fail; spec/cases-export.md, "What the suite catches"):
--wrong-shear-sign (ball j's rotation mis-signed, delta_s = (u_j - u_i).t - (R_i w_i - R_j w_j);
flipping both signs would change no force), --swap-radii (R_j w_i + R_i w_j), --missing-wall NAME,
--half-wall-stiffness, --unbonded-tension (unbonded contacts as linear springs), --ignore-thickness
(stresses with t = 1 m), --combined-break (first break at F_n/T + |F_s|/S = 1),
--flip-contact-sign (contact forces compression positive), --axis-walls (wall normals rounded to
an axis), --fixed-strain (modulus with strain 1e-4).
"""

import argparse
import math
import os
import json
import sys

sys.path.insert(0, os.path.dirname(os.path.abspath(__file__)))
import hcpdem_neutral as hn  # noqa: E402


def axis(m):
    return [math.copysign(1.0, m[0]), 0.0] if abs(m[0]) >= abs(m[1]) else [0.0, math.copysign(1.0, m[1])]


def assemble(case, wrong, touching, closed):
    """Lower band of K (dict of dicts), right-hand side f, dofs per ball and contact rows, with the
    unbonded contacts `touching[k]` and the wall contacts `closed[w]` in."""
    balls = case["balls"]
    nb = len(balls["x_m"])
    rot = any(c["ks_n_per_m"] != 0.0 for c in case["contacts"])
    per = 3 if rot else 2
    n = nb * per
    k = [dict() for _ in range(n)]  # k[i][j] for j <= i
    f = [0.0] * n

    def add(i, j, v):
        if j > i:
            i, j = j, i
        k[i][j] = k[i].get(j, 0.0) + v

    rows = []
    for ci, c in enumerate(case["contacts"]):
        i, j = c["i"], c["j"]
        nrm, tan = hn.contact_frame(balls["x_m"][i], balls["y_m"][i], balls["x_m"][j], balls["y_m"][j])
        dofs = [i * per, i * per + 1, j * per, j * per + 1]
        # delta_n = (u_j - u_i).n ; delta_s = (u_j - u_i).t - (R_i w_i + R_j w_j), with a = R w
        bn = [-nrm[0], -nrm[1], nrm[0], nrm[1]]
        bs = [-tan[0], -tan[1], tan[0], tan[1]]
        if rot:
            ri, rj = balls["radius_m"][i], balls["radius_m"][j]
            li, lj = (rj / ri, ri / rj) if "swap_radii" in wrong else (1.0, 1.0)
            dofs += [i * per + 2, j * per + 2]
            bn += [0.0, 0.0]
            bs += [-li, lj if "wrong_shear_sign" in wrong else -lj]
        kn, ks = c["kn_n_per_m"], c["ks_n_per_m"]
        if unilateral_contact(c, wrong):
            kn, ks = (kn, 0.0) if touching[ci] else (0.0, 0.0)
        for a in range(len(dofs)):
            for b in range(a + 1):
                v = kn * bn[a] * bn[b] + ks * bs[a] * bs[b]
                if v != 0.0:
                    add(dofs[a], dofs[b], v)
        rows.append((dofs, bn, bs, kn, ks))
    disp = case["load"]["wall_displacement_m"]
    for wi, wc in enumerate(case["wall_contacts"]):
        if not closed[wi]:
            continue
        wall = case["walls"][wc["wall"]]
        m, kw = wall_normal(wall, wrong), wall_stiffness(wall, wrong)
        b = wc["ball"] * per
        # energy kw/2 ((u - d).m)^2
        add(b, b, kw * m[0] * m[0])
        add(b + 1, b + 1, kw * m[1] * m[1])
        add(b + 1, b, kw * m[0] * m[1])
        dm = disp[wc["wall"]][0] * m[0] + disp[wc["wall"]][1] * m[1]
        f[b] += kw * dm * m[0]
        f[b + 1] += kw * dm * m[1]
    return k, f, per, rows


def unilateral_contact(c, wrong):
    return not c["bonded"] and "unbonded_tension" not in wrong


def wall_normal(wall, wrong):
    return axis(wall["normal"]) if "axis_walls" in wrong else wall["normal"]


def wall_stiffness(wall, wrong):
    return wall["kn_n_per_m"] * (0.5 if "half_wall_stiffness" in wrong else 1.0)


def band_cholesky_solve(k, f):
    """Solve K x = f with a banded Cholesky; a pivot below 1e-10 of its diagonal pins that unknown
    (x = 0): a force-free mechanism of the lattice."""
    n = len(f)
    band = max((i - j for i in range(n) for j in k[i]), default=0)
    # row-wise band storage: a[i][d] = L[i][i-d]
    a = [[0.0] * (band + 1) for _ in range(n)]
    for i in range(n):
        for j, v in k[i].items():
            a[i][i - j] = v
    diag = [a[i][0] for i in range(n)]
    pinned = [False] * n
    for j in range(n):
        row = a[j]
        # L[j][j]^2 = A[j][j] - sum_k L[j][k]^2 ; L[i][j] = (A[i][j] - sum_k L[i][k] L[j][k]) / L[j][j]
        s = row[0] - sum(row[d] * row[d] for d in range(1, band + 1))
        if s <= 1e-10 * diag[j]:
            pinned[j] = True
            row[0] = 1.0
            for d in range(1, band + 1):
                row[d] = 0.0
        else:
            row[0] = math.sqrt(s)
        ljj = row[0]
        for i in range(j + 1, min(n, j + band + 1)):
            ri = a[i]
            dij = i - j
            if pinned[j]:
                ri[dij] = 0.0
                continue
            acc = ri[dij]
            # sum over k < j within both bands: L[i][k] = ri[i-k], L[j][k] = row[j-k]
            for kk in range(max(0, i - band), j):
                acc -= ri[i - kk] * row[j - kk]
            ri[dij] = acc / ljj
    y = [0.0] * n
    for i in range(n):
        if pinned[i]:
            continue
        acc = f[i]
        for d in range(1, min(band, i) + 1):
            acc -= a[i][d] * y[i - d]
        y[i] = acc / a[i][0]
    x = [0.0] * n
    for i in range(n - 1, -1, -1):
        if pinned[i]:
            continue
        acc = y[i]
        for d in range(1, min(band, n - 1 - i) + 1):
            acc -= a[i + d][d] * x[i + d]
        x[i] = acc / a[i][0]
    return x, sum(pinned)


def solve(case, wrong=(), missing_wall=None):
    """Forces on the measured wall against its motion, every contact's (F_n, F_s), pinned unknowns."""
    if missing_wall is not None:
        case = dict(case)
        case["wall_contacts"] = [w for w in case["wall_contacts"] if case["walls"][w["wall"]]["name"] != missing_wall]
    disp = case["load"]["wall_displacement_m"]
    touching = [True] * len(case["contacts"])
    closed = [True] * len(case["wall_contacts"])
    tol = 1e-12 * max(math.hypot(d[0], d[1]) for d in disp)
    for _ in range(4 * (len(touching) + len(closed)) + 16):
        k, f, per, rows = assemble(case, wrong, touching, closed)
        x, pinned = band_cholesky_solve(k, f)
        worst = None  # (violation, kind, index)
        for ci, (c, (dofs, bn, bs, kn, ks)) in enumerate(zip(case["contacts"], rows)):
            if unilateral_contact(c, wrong):
                g = sum(b * x[d] for b, d in zip(bn, dofs))
                v = g if touching[ci] else -g
                if v > tol and (worst is None or v > worst[0]):
                    worst = (v, "contact", ci)
        for wi, wc in enumerate(case["wall_contacts"]):
            if wc["bilateral"]:
                continue
            m = wall_normal(case["walls"][wc["wall"]], wrong)
            d = disp[wc["wall"]]
            b = wc["ball"] * per
            g = (x[b] - d[0]) * m[0] + (x[b + 1] - d[1]) * m[1]
            v = g if closed[wi] else -g
            if v > tol and (worst is None or v > worst[0]):
                worst = (v, "wall", wi)
        if worst is None:
            break
        if worst[1] == "contact":
            touching[worst[2]] = not touching[worst[2]]
        else:
            closed[worst[2]] = not closed[worst[2]]
    else:
        raise SystemExit(f"{case['id']}: the compression-only contacts did not settle")
    fn, fs = [], []
    for dofs, bn, bs, kn, ks in rows:
        fn.append(kn * sum(b * x[d] for b, d in zip(bn, dofs)))
        fs.append(ks * sum(b * x[d] for b, d in zip(bs, dofs)))
    load = case["load"]
    w = load["measured_wall"]
    d = load["wall_displacement_m"][w]
    dlen = math.hypot(d[0], d[1])
    # the force the balls exert on the wall is sum kw ((u - d).m) m over its closed contacts; against
    # the wall's motion: minus its component along d/|d|
    top = 0.0
    for wi, wc in enumerate(case["wall_contacts"]):
        if wc["wall"] != w or not closed[wi]:
            continue
        wall = case["walls"][w]
        m, kw = wall_normal(wall, wrong), wall_stiffness(wall, wrong)
        b = wc["ball"] * per
        g = (x[b] - d[0]) * m[0] + (x[b + 1] - d[1]) * m[1]
        top -= kw * g * (m[0] * d[0] + m[1] * d[1]) / dlen
    if "flip_contact_sign" in wrong:
        fn, fs = [-v for v in fn], [-v for v in fs]
    return top, fn, fs, pinned


def main():
    p = argparse.ArgumentParser(description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter)
    p.add_argument("cases", nargs="+", help="case.json files of `hcpdem cases export`")
    p.add_argument("--out", required=True, help="results file to write (JSON)")
    p.add_argument("--contacts", action="store_true", help="also write every contact force")
    for flag, what in [("--wrong-shear-sign", "ball j's rotation mis-signed in the shear term"),
                       ("--swap-radii", "R_j w_i + R_i w_j in the shear term"),
                       ("--half-wall-stiffness", "wall springs kw/2"),
                       ("--unbonded-tension", "unbonded contacts as linear springs"),
                       ("--ignore-thickness", "stresses with t = 1 m"),
                       ("--combined-break", "first break at F_n/T + |F_s|/S = 1"),
                       ("--flip-contact-sign", "contact forces compression positive"),
                       ("--axis-walls", "wall normals rounded to an axis"),
                       ("--fixed-strain", "modulus with strain 1e-4")]:
        p.add_argument(flag, action="store_true", help=f"{what} (wrong on purpose)")
    p.add_argument("--missing-wall", metavar="NAME", help="drop the springs of this wall (wrong on purpose)")
    args = p.parse_args()
    wrong = {k for k, v in vars(args).items() if v is True and k not in ("contacts",)}
    rows = []
    for path in args.cases:
        with open(path) as f:
            schema = json.load(f).get("schema")
        if schema == "hcpdem-dynamic-case/1":
            # `cases export` writes the dynamic cases into the same directory; they are for an
            # explicit code (scripts/dyn_solve.py), and a static results file is not graded on them
            print(f"{path}: a dynamic case, skipped (static solver)", file=sys.stderr)
            continue
        case = hn.read_case(path)
        top, fn, fs, pinned = solve(case, wrong, args.missing_wall)
        rows += hn.scalar_rows(case, top, fn, fs, ignore_thickness="ignore_thickness" in wrong,
                               combined_break="combined_break" in wrong, fixed_strain="fixed_strain" in wrong)
        if args.contacts:
            rows += hn.contact_rows(case["id"], case["contacts"], fn, fs)
        print(f"{case['id']}: top wall force {top:.12e} N, {pinned} unknowns pinned", file=sys.stderr)
    hn.write_results(args.out, "static", "scripts/neutral_solve.py (pure-Python banded Cholesky)", rows)


if __name__ == "__main__":
    main()
