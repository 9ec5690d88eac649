#!/usr/bin/env python3
"""An explicit DEM for hcpdem's dynamic cases, written from spec/cases-dynamic.md alone (pure
Python, standard library): reads DIR/<id>/case.json files of `hcpdem cases export`, runs each
problem with the specified scheme and writes a results file (`method: dynamic`) with every series
sample and every read-off, for `hcpdem check --results`.

    python3 scripts/dyn_solve.py --out results.json DIR/dyn.*/case.json
"""

import argparse
import json
import math
import sys


def sgn(v):
    return (v > 0) - (v < 0)


def velocities(kind, n, start, c_start, dt):
    """(v_{n+1/2}, omega_{n+1/2}) of a prescribed motion segment that started at step c_start."""
    if kind["kind"] == "translate":
        return kind["velocity_m_per_s"], kind["omega_rad_per_s"]
    c, om = kind["centre_m"], kind["omega_rad_per_s"]

    def at(k):
        a = om * dt * (k - c_start)
        s, co = math.sin(a), math.cos(a)
        r = (start[0] - c[0], start[1] - c[1])
        return (c[0] + co * r[0] - s * r[1], c[1] + s * r[0] + co * r[1])

    a, b = at(n), at(n + 1)
    return ((b[0] - a[0]) / dt, (b[1] - a[1]) / dt), om


def run(p):
    b = p["balls"]
    nb = len(b["x_m"])
    dt, alpha, t = p["dt_s"], p["local_damping"], p["thickness_m"]
    rad = b["radius_m"]
    mass = [b["density_kg_per_m3"][k] * math.pi * rad[k] ** 2 * t for k in range(nb)]
    inertia = [0.5 * mass[k] * rad[k] ** 2 for k in range(nb)]
    x, y = list(b["x_m"]), list(b["y_m"])
    x0, y0 = list(x), list(y)
    th = [0.0] * nb
    vx, vy, w = [0.0] * nb, [0.0] * nb, [0.0] * nb
    for v in p["initial_velocities"]:
        k = v["ball"]
        vx[k], vy[k] = v["velocity_m_per_s"]
        w[k] = v["omega_rad_per_s"]
    links = []
    for c in p["contacts"]:
        links.append(dict(c, fs=0.0, applied=(0.0, 0.0),
                          tf=c["tensile_strength_n"] if c["tensile_strength_n"] is not None else math.inf,
                          sf=c["shear_strength_n"] if c["shear_strength_n"] is not None else math.inf))
    series = {r["name"]: [] for r in p["records"]}
    due = {r["name"]: set(r["steps"]) for r in p["records"]}
    breaks = []
    starts = {}
    for n in range(p["steps"]):
        points = []
        for wl in p["walls"]:
            m = wl["motion"]
            if m is None:
                points.append(wl["point_m"])
            else:
                k = min(n + 1, m["ramp_steps"])
                f = 0.5 * (1.0 - math.cos(math.pi * k / m["ramp_steps"]))
                d = m["displacement_m"]
                points.append((wl["point_m"][0] + d[0] * f, wl["point_m"][1] + d[1] * f))
        prescribed = [None] * nb
        for m in p["motions"]:
            k = m["ball"]
            if m["from_step"] <= n < m["to_step"]:
                key = (k, m["from_step"])
                if key not in starts:
                    starts[key] = (x[k], y[k])
                prescribed[k] = velocities(m["kind"], n, starts[key], m["from_step"], dt)
        for r in p["records"]:
            if n in due[r["name"]]:
                what = r["what"]
                if what["kind"] in ("ball_x", "ball_y", "ball_rotation"):
                    k = what["ball"]
                    series[r["name"]].append({"ball_x": x, "ball_y": y, "ball_rotation": th}[what["kind"]][k])
        fx, fy, mz = [0.0] * nb, [0.0] * nb, [0.0] * nb
        wall_force = [[0.0, 0.0] for _ in p["walls"]]
        wall_fn = {}
        for wc in p["wall_contacts"]:
            wi, k = wc["wall"], wc["ball"]
            m = p["walls"][wi]["normal"]
            gap = (x[k] - points[wi][0]) * m[0] + (y[k] - points[wi][1]) * m[1] - rad[k]
            f = p["walls"][wi]["kn_n_per_m"] * gap
            wall_fn[(wi, k)] = f
            fx[k] -= f * m[0]
            fy[k] -= f * m[1]
            wall_force[wi][0] += f * m[0]
            wall_force[wi][1] += f * m[1]
        for lk in links:
            i, j = lk["i"], lk["j"]
            dx, dy = x[j] - x[i], y[j] - y[i]
            d = math.hypot(dx, dy)
            nx, ny = dx / d, dy / d
            tx, ty = -ny, nx
            gap = d - rad[i] - rad[j]
            ds = ((vx[j] - vx[i]) * tx + (vy[j] - vy[i]) * ty - (rad[i] * w[i] + rad[j] * w[j])) * dt
            if not lk["bonded"] and gap > 0.0:
                lk["fs"], lk["applied"] = 0.0, (0.0, 0.0)
                continue
            fnn = lk["kn_n_per_m"] * gap
            trial = lk["fs"] + lk["ks_n_per_m"] * ds
            f_n, f_s = fnn, trial
            if lk["bonded"]:
                mode = None
                if fnn > lk["tf"]:
                    mode = "tensile_break"
                elif abs(trial) > lk["sf"]:
                    mode = "shear_break"
                if mode is not None:
                    lk["bonded"] = False
                    breaks.append((n, mode))
                    if mode == "shear_break" and fnn < 0.0:
                        cap = lk["friction"] * -fnn
                        if abs(trial) > cap:
                            f_s = math.copysign(cap, trial)
                    else:
                        f_n, f_s = 0.0, 0.0
            else:
                cap = lk["friction"] * -fnn
                if abs(trial) > cap:
                    f_s = math.copysign(cap, trial)
            lk["fs"], lk["applied"] = f_s, (f_n, f_s)
            gx, gy = f_n * nx + f_s * tx, f_n * ny + f_s * ty
            fx[i] += gx
            fy[i] += gy
            fx[j] -= gx
            fy[j] -= gy
            mz[i] += rad[i] * f_s
            mz[j] += rad[j] * f_s
        for k in range(nb):
            if prescribed[k] is not None:
                (vx[k], vy[k]), w[k] = prescribed[k]
            else:
                vx[k] += dt * fx[k] * (1.0 - alpha * sgn(fx[k] * vx[k])) / mass[k]
                vy[k] += dt * fy[k] * (1.0 - alpha * sgn(fy[k] * vy[k])) / mass[k]
                w[k] += dt * mz[k] * (1.0 - alpha * sgn(mz[k] * w[k])) / inertia[k]
            x[k] += dt * vx[k]
            y[k] += dt * vy[k]
            th[k] += dt * w[k]
        for f in p["fixed"]:
            k = f["ball"]
            if f["x"]:
                vx[k], x[k] = 0.0, x0[k]
            if f["y"]:
                vy[k], y[k] = 0.0, y0[k]
            if f["rotation"]:
                w[k], th[k] = 0.0, 0.0
        for r in p["records"]:
            if n not in due[r["name"]]:
                continue
            what = r["what"]
            kind = what["kind"]
            if kind in ("contact_fn", "contact_fs"):
                lk = next(l for l in links if l["i"] == what["i"] and l["j"] == what["j"])
                series[r["name"]].append(lk["applied"][0 if kind == "contact_fn" else 1])
            elif kind == "wall_contact_fn":
                series[r["name"]].append(wall_fn[(what["wall"], what["ball"])])
            elif kind == "wall_load":
                fw, d = wall_force[what["wall"]], what["direction"]
                series[r["name"]].append(-(fw[0] * d[0] + fw[1] * d[1]))
    return series, breaks


def estimate(est, case, series, breaks):
    dt = case["problem"]["dt_s"]
    rec = {r["name"]: r["steps"] for r in case["problem"]["records"]}
    kind = est["kind"]
    if kind == "break_time":
        return next((n * dt for n, mode in breaks if mode == est["mode"]), -1.0)
    steps, s = rec[est["series"]], series[est["series"]]
    if kind == "period":
        cross = [(steps[k - 1] + (steps[k] - steps[k - 1]) * (-s[k - 1]) / (s[k] - s[k - 1])) * dt
                 for k in range(1, len(s)) if steps[k - 1] >= est["from_step"] and s[k - 1] < 0.0 <= s[k]]
        return (cross[-1] - cross[0]) / (len(cross) - 1)
    if kind == "max_abs":
        return max(abs(v) for n, v in zip(steps, s) if n >= est["from_step"])
    if kind == "amplitude_ratio":
        extremes, sign, ext = [], None, 0.0
        for v in s:
            u = v - est["offset"]
            pos = u >= 0.0
            if sign is not None and pos != sign:
                extremes.append(ext)
                ext = abs(u)
            else:
                ext = max(ext, abs(u))
            sign = pos
        m = est["half_cycles"]
        return (extremes[m] / extremes[0]) ** (1.0 / m)
    if kind == "relative_change":
        return s[steps.index(est["to_step"])] / s[steps.index(est["from_step"])] - 1.0
    raise ValueError(kind)


def main():
    ap = argparse.ArgumentParser(description=__doc__.split("\n")[0])
    ap.add_argument("--out", required=True)
    ap.add_argument("cases", nargs="+")
    a = ap.parse_args()
    results = []
    for path in a.cases:
        with open(path) as f:
            case = json.load(f)
        if case.get("schema") != "hcpdem-dynamic-case/1":
            print(f"{path}: not a dynamic case, skipped", file=sys.stderr)
            continue
        p = case["problem"]
        # the IDT case (spec/cases-dynamic.md Sec. 9): segment walls, a velocity drive and contact
        # detection are not implemented here (and 2e8 ball-steps are hours of pure Python)
        if p.get("contact_detection") is not None or any(
                w.get("segment_m") is not None or (w.get("motion") or {}).get("kind") == "velocity"
                for w in p["walls"]):
            print(f"{path}: {case['id']} needs segment walls, a velocity drive or contact detection, "
                  "which this script does not implement: skipped", file=sys.stderr)
            continue
        series, breaks = run(p)
        for r in case["problem"]["records"]:
            for n, v in zip(r["steps"], series[r["name"]]):
                results.append({"case": case["id"], "quantity": f"{r['name']}@{n}", "value": v})
        for ro in case["read_offs"]:
            results.append({"case": case["id"], "quantity": ro["quantity"],
                            "value": estimate(ro["estimator"], case, series, breaks)})
    with open(a.out, "w") as f:
        json.dump({"method": "dynamic", "solver": "scripts/dyn_solve.py", "results": results}, f)


if __name__ == "__main__":
    main()
