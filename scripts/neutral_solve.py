#!/usr/bin/env python3
"""An independent static solver of hcpdem's neutral case files (spec/cases-export.md), in pure
Python (standard library only): assembles the linear stiffness of the ball lattice and its wall
springs from the documented conventions, factors it with a banded Cholesky, and writes a results
file for `hcpdem check --results`.

    python3 scripts/neutral_solve.py --out results.json CASES_DIR/<id>/case.json [...]

--wrong-shear-sign assembles the shear term with ball j's rotation entering with the wrong sign,
delta_s = (u_j - u_i).t - (R_i w_i - R_j w_j) (a deliberately wrong implementation, to see the
checker fail; flipping both rotation signs would only flip the solved rotations and change no
force). --missing-wall NAME drops that wall's springs (wrong on purpose too). Rotation DOFs are modelled when any contact has
ks > 0; a zero pivot (the force-free counter-rotation of a square lattice with ks > 0) pins that
unknown, which changes no force.
"""

import argparse
import math
import os
import sys

sys.path.insert(0, os.path.dirname(os.path.abspath(__file__)))
import hcpdem_neutral as hn  # noqa: E402


def assemble(case, wrong_shear_sign=False):
    """Lower band of K (dict of dicts), right-hand side f, dofs per ball and contact rows."""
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
    for c in case["contacts"]:
        i, j = c["i"], c["j"]
        nrm, tan = hn.contact_frame(balls["x_m"][i], balls["y_m"][i], balls["x_m"][j], balls["y_m"][j])
        dofs = [i * per, i * per + 1, j * per, j * per + 1]
        # delta_n = (u_j - u_i).n ; delta_s = (u_j - u_i).t - (R_i w_i + R_j w_j), with a = R w
        bn = [-nrm[0], -nrm[1], nrm[0], nrm[1]]
        bs = [-tan[0], -tan[1], tan[0], tan[1]]
        if rot:
            dofs += [i * per + 2, j * per + 2]
            bn += [0.0, 0.0]
            bs += [-1.0, 1.0 if wrong_shear_sign else -1.0]
        for a in range(len(dofs)):
            for b in range(a + 1):
                v = c["kn_n_per_m"] * bn[a] * bn[b] + c["ks_n_per_m"] * bs[a] * bs[b]
                if v != 0.0:
                    add(dofs[a], dofs[b], v)
        rows.append((dofs, bn, bs))
    disp = case["load"]["wall_displacement_m"]
    for wc in case["wall_contacts"]:
        wall = case["walls"][wc["wall"]]
        m, kw = wall["normal"], wall["kn_n_per_m"]
        b = wc["ball"] * per
        # energy kw/2 ((u - d).m)^2
        add(b, b, kw * m[0] * m[0])
        add(b + 1, b + 1, kw * m[1] * m[1])
        add(b + 1, b, kw * m[0] * m[1])
        dm = disp[wc["wall"]][0] * m[0] + disp[wc["wall"]][1] * m[1]
        f[b] += kw * dm * m[0]
        f[b + 1] += kw * dm * m[1]
    return k, f, per, rows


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


def solve(case, wrong_shear_sign=False, missing_wall=None):
    if missing_wall is not None:
        case = dict(case)
        case["wall_contacts"] = [w for w in case["wall_contacts"] if case["walls"][w["wall"]]["name"] != missing_wall]
    k, f, per, rows = assemble(case, wrong_shear_sign)
    x, pinned = band_cholesky_solve(k, f)
    fn, fs = [], []
    for (dofs, bn, bs), c in zip(rows, case["contacts"]):
        dn = sum(b * x[d] for b, d in zip(bn, dofs))
        ds = sum(b * x[d] for b, d in zip(bs, dofs))
        fn.append(c["kn_n_per_m"] * dn)
        fs.append(c["ks_n_per_m"] * ds)
    load = case["load"]
    w = load["measured_wall"]
    wall = case["walls"][w]
    m, kw = wall["normal"], wall["kn_n_per_m"]
    d = load["wall_displacement_m"][w]
    dm = d[0] * m[0] + d[1] * m[1]
    # spring force on each ball along m: kw (d.m - u.m); the balls push back on the wall; "against its
    # motion" is along -sign(d.m) m
    against = 1.0 if dm >= 0.0 else -1.0
    top = 0.0
    for wc in case["wall_contacts"]:
        if wc["wall"] != w:
            continue
        b = wc["ball"] * per
        top += against * kw * (dm - (x[b] * m[0] + x[b + 1] * m[1]))
    return top, fn, fs, pinned


def main():
    p = argparse.ArgumentParser(description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter)
    p.add_argument("cases", nargs="+", help="case.json files of `hcpdem cases export`")
    p.add_argument("--out", required=True, help="results file to write (JSON)")
    p.add_argument("--contacts", action="store_true", help="also write every contact force")
    p.add_argument("--wrong-shear-sign", action="store_true", help="flip the sign of ball j's rotation in the shear (wrong on purpose)")
    p.add_argument("--missing-wall", metavar="NAME", help="drop the springs of this wall (wrong on purpose)")
    args = p.parse_args()
    rows = []
    for path in args.cases:
        case = hn.read_case(path)
        top, fn, fs, pinned = solve(case, args.wrong_shear_sign, args.missing_wall)
        rows += hn.scalar_rows(case, top, fn, fs)
        if args.contacts:
            rows += hn.contact_rows(case["id"], case["contacts"], fn, fs)
        print(f"{case['id']}: top wall force {top:.12e} N, {pinned} unknowns pinned", file=sys.stderr)
    hn.write_results(args.out, "static", "scripts/neutral_solve.py (pure-Python banded Cholesky)", rows)


if __name__ == "__main__":
    main()
