#!/usr/bin/env python3
"""A compiled-Python (numba) Newmark of the same 4-DOF model, for the sweep speed comparison.

The issue's reference figure ("a numba Newmark of the same model needs about 200 s for the
200-point omega sweep") measured side by side with `gearscope bench` in one run:

    pip install numba            # numba 0.68, numpy 2.x
    python3 bench/numba_reference.py --every 10     # every 10th sweep point, both programs

It integrates the equations of docs/MODEL.md §2 (as crates/gearscope-core/src/kernel/mod.rs evaluates them) with
Newmark-β average acceleration, the same simplified Newton iteration (the rho = 0 matrix per
contact state, inverted once) and the same tolerance, from rest, for t_end = max(0.1 s, 10 Tc)
at dt = 2.5e-7 s, recording delta's extremes over the last 40 %. Points run in parallel
(numba prange, all cores). By default the loop is written tightly (every state in scalars, no
array in the loop, gearscope's quadratic acceleration predictor): the strongest numba code we
could write; `--simple` runs the straightforward array version. With all 200 points it also
times `gearscope sweep` end to end (all analysis and files) in the same run. It is not part of
the tests.
"""
import argparse
import math
import os
import re
import subprocess
import sys
import tempfile
import time
import tomllib

import numpy as np
from numba import njit, prange

HERE = os.path.dirname(os.path.abspath(__file__))
ROOT = os.path.dirname(HERE)


def load_params(path):
    with open(path, "rb") as f:
        return tomllib.load(f)


def constants(p):
    g, m, s, l, o = p["gear"], p["mesh"], p["support"], p["load"], p["options"]
    return np.array([
        g["m1"], g["m2"], g["J1"], g["J2"], g["rb1"], g["rb2"], g["rho1"], g["rho2"],
        m["km"], m["cm"], m["cm"] if o["mesh_damping_in_backlash"] else 0.0, m["b"],
        s["ks1"], s["ks2"], s["kt1"], s["kt2"], s["cs1"], s["cs2"], s["ct1"], s["ct2"],
        l["g"], 1.0 if o["gravity_at_mass_center"] else 0.0,
        m["e0"], m["er"], m["phie"], l["Tdm"], l["Tdr"], l["phid"], l["Tlm"], l["Tlr"], l["phil"],
        float(g["z1"]), float(g["z2"]),
    ])


@njit(cache=True, fastmath=False)
def accel_s(k, w1, t, q0, q1, q2, q3, v0, v1, v2, v3):
    """`accel` with the state in scalars: returns (a0, a1, a2, a3, delta, contact)."""
    m1, m2, J1, J2, rb1, rb2, rho1, rho2 = k[0], k[1], k[2], k[3], k[4], k[5], k[6], k[7]
    km, cm, cm_gap, b = k[8], k[9], k[10], k[11]
    ks1, ks2, kt1, kt2, cs1, cs2, ct1, ct2 = k[12], k[13], k[14], k[15], k[16], k[17], k[18], k[19]
    g, grav = k[20], k[21]
    e0, er, phie, tdm, tdr, phid, tlm, tlr, phil, z1, z2 = (
        k[22], k[23], k[24], k[25], k[26], k[27], k[28], k[29], k[30], k[31], k[32])
    w2 = w1 * z1 / z2
    wm = z1 * w1
    e = e0 + er * math.sin(wm * t + phie)
    e_dot = er * wm * math.cos(wm * t + phie)
    td = tdm + tdr * math.sin(w1 * t + phid)
    tl = tlm + tlr * math.sin(w2 * t + phil)
    s1, c1 = math.sin(w1 * t + q1), math.cos(w1 * t + q1)
    s2, c2 = math.sin(w2 * t + q3), math.cos(w2 * t + q3)
    pd1 = w1 + v1
    pd2 = w2 + v3
    delta = (q0 + rb1 * q1 - rho1 * s1) - (q2 + rb2 * q3 - rho2 * s2) - e
    delta_dot = (v0 + rb1 * v1 - rho1 * pd1 * c1) - (v2 + rb2 * v3 - rho2 * pd2 * c2) - e_dot
    contact = delta > b or delta < -b
    f = max(delta - b, 0.0) + min(delta + b, 0.0)
    fm = (cm if contact else cm_gap) * delta_dot + km * f
    p1 = -cs1 * v0 - ks1 * q0 - fm - m1 * g
    p2 = -cs2 * v2 - ks2 * q2 + fm - m2 * g
    rc1, rc2 = rho1 * c1, rho2 * c2
    th1 = (td - ct1 * v1 - kt1 * q1 - (rb1 - rc1) * fm + grav * m1 * g * rc1 + rc1 * p1) / J1
    th2 = (-tl - ct2 * v3 - kt2 * q3 + (rb2 - rc2) * fm + grav * m2 * g * rc2 + rc2 * p2) / J2
    return (p1 / m1 + rc1 * th1 - rho1 * s1 * pd1 * pd1, th1,
            p2 / m2 + rc2 * th2 - rho2 * s2 * pd2 * pd2, th2, delta, contact)



@njit(cache=True, fastmath=False)
def accel(k, w1, t, q, v, out):
    """Accelerations into `out`; returns (delta, contact)."""
    out[0], out[1], out[2], out[3], delta, contact = accel_s(
        k, w1, t, q[0], q[1], q[2], q[3], v[0], v[1], v[2], v[3])
    return delta, contact


def newton_inverses(k, dt):
    """The rho = 0 Newton matrices [apart, in contact], inverted (plain numpy, once)."""
    m1, m2, J1, J2, rb1, rb2 = k[0], k[1], k[2], k[3], k[4], k[5]
    w = np.array([1.0, rb1, -1.0, -rb2])
    minv = np.array([1.0 / m1, 1.0 / J1, 1.0 / m2, 1.0 / J2])
    kd = np.array([k[12], k[14], k[13], k[15]])
    cd = np.array([k[16], k[18], k[17], k[19]])
    out = np.zeros((2, 4, 4))
    for c in range(2):
        kmesh = k[8] if c == 1 else 0.0
        cmesh = k[9] if c == 1 else k[10]
        s = np.zeros((4, 4))
        for i in range(4):
            for j in range(4):
                d = 1.0 if i == j else 0.0
                s[i, j] = d + 0.25 * dt * dt * minv[i] * (kd[i] * d + kmesh * w[i] * w[j]) \
                    + 0.5 * dt * minv[i] * (cd[i] * d + cmesh * w[i] * w[j])
        out[c] = np.linalg.inv(s)
    return out


@njit(cache=True)
def run_point(k, inv, w1, dt, t_end, tol):
    n = int(round(t_end / dt))
    start = int(0.6 * n)
    q = np.zeros(4)
    v = np.zeros(4)
    a = np.zeros(4)
    ev = np.zeros(4)
    da = np.zeros(4)
    qn = np.zeros(4)
    vn = np.zeros(4)
    accel(k, w1, 0.0, q, v, a)
    dmax, dmin = -1e300, 1e300
    iters = 0
    scale = np.array([1.0, k[4], 1.0, k[5]])
    bdt2 = 0.25 * dt * dt
    for step in range(1, n + 1):
        t = step * dt
        qb = q + dt * v + 0.25 * dt * dt * a
        vb = v + 0.5 * dt * a
        an = a.copy()
        for it in range(30):
            for i in range(4):
                qn[i] = qb[i] + bdt2 * an[i]
                vn[i] = vb[i] + 0.5 * dt * an[i]
            delta, contact = accel(k, w1, t, qn, vn, ev)
            iters += 1
            c = 1 if contact else 0
            err = 0.0
            for i in range(4):
                d = 0.0
                for j in range(4):
                    d += inv[c, i, j] * (an[j] - ev[j])
                da[i] = d
                err = max(err, abs(bdt2 * d) * scale[i])
            for i in range(4):
                an[i] -= da[i]
            if err <= tol:
                break
        for i in range(4):
            q[i] = qb[i] + bdt2 * an[i]
            v[i] = vb[i] + 0.5 * dt * an[i]
        a[:] = an
        if step >= start:
            dmax = max(dmax, delta)
            dmin = min(dmin, delta)
    return dmax, dmin, n, iters


@njit(cache=True)
def run_point_tight(k, inv, w1, dt, t_end, tol):
    """`run_point` written tightly: every state in scalars, no array in the loop, and the
    quadratic acceleration predictor 3a_n - 3a_(n-1) + a_(n-2) that gearscope uses."""
    n = int(round(t_end / dt))
    start = int(0.6 * n)
    q0 = q1 = q2 = q3 = 0.0
    v0 = v1 = v2 = v3 = 0.0
    a0, a1, a2, a3, _, _ = accel_s(k, w1, 0.0, q0, q1, q2, q3, v0, v1, v2, v3)
    p0, p1, p2, p3 = a0, a1, a2, a3  # a_(n-1)
    r0, r1, r2, r3 = a0, a1, a2, a3  # a_(n-2)
    rb1, rb2 = k[4], k[5]
    dmax, dmin = -1e300, 1e300
    iters = 0
    h = 0.5 * dt
    bdt2 = 0.25 * dt * dt
    delta = 0.0
    for step in range(1, n + 1):
        t = step * dt
        qb0 = q0 + dt * v0 + bdt2 * a0
        qb1 = q1 + dt * v1 + bdt2 * a1
        qb2 = q2 + dt * v2 + bdt2 * a2
        qb3 = q3 + dt * v3 + bdt2 * a3
        vb0, vb1, vb2, vb3 = v0 + h * a0, v1 + h * a1, v2 + h * a2, v3 + h * a3
        n0 = 3.0 * (a0 - p0) + r0
        n1 = 3.0 * (a1 - p1) + r1
        n2 = 3.0 * (a2 - p2) + r2
        n3 = 3.0 * (a3 - p3) + r3
        for it in range(30):
            e0, e1, e2, e3, delta, contact = accel_s(
                k, w1, t, qb0 + bdt2 * n0, qb1 + bdt2 * n1, qb2 + bdt2 * n2, qb3 + bdt2 * n3,
                vb0 + h * n0, vb1 + h * n1, vb2 + h * n2, vb3 + h * n3)
            iters += 1
            c = 1 if contact else 0
            r_0, r_1, r_2, r_3 = n0 - e0, n1 - e1, n2 - e2, n3 - e3
            d0 = inv[c, 0, 0] * r_0 + inv[c, 0, 1] * r_1 + inv[c, 0, 2] * r_2 + inv[c, 0, 3] * r_3
            d1 = inv[c, 1, 0] * r_0 + inv[c, 1, 1] * r_1 + inv[c, 1, 2] * r_2 + inv[c, 1, 3] * r_3
            d2 = inv[c, 2, 0] * r_0 + inv[c, 2, 1] * r_1 + inv[c, 2, 2] * r_2 + inv[c, 2, 3] * r_3
            d3 = inv[c, 3, 0] * r_0 + inv[c, 3, 1] * r_1 + inv[c, 3, 2] * r_2 + inv[c, 3, 3] * r_3
            n0 -= d0
            n1 -= d1
            n2 -= d2
            n3 -= d3
            err = max(abs(d0), abs(rb1 * d1), abs(d2), abs(rb2 * d3)) * bdt2
            if err <= tol:
                break
        q0, q1, q2, q3 = qb0 + bdt2 * n0, qb1 + bdt2 * n1, qb2 + bdt2 * n2, qb3 + bdt2 * n3
        v0, v1, v2, v3 = vb0 + h * n0, vb1 + h * n1, vb2 + h * n2, vb3 + h * n3
        r0, r1, r2, r3 = p0, p1, p2, p3
        p0, p1, p2, p3 = a0, a1, a2, a3
        a0, a1, a2, a3 = n0, n1, n2, n3
        if step >= start:
            dmax = max(dmax, delta)
            dmin = min(dmin, delta)
    return dmax, dmin, n, iters


@njit(parallel=True, cache=True)
def sweep(k, inv, omegas, dt, tol, tight):
    npt = omegas.shape[0]
    out = np.zeros((npt, 4))
    z1, z2 = int(k[31]), int(k[32])
    gcd = math.gcd(z1, z2)
    for i in prange(npt):
        w1 = omegas[i]
        tc = 2.0 * math.pi / w1 * z2 / gcd
        t_end = max(0.1, 10.0 * tc)
        if tight:
            dmax, dmin, n, it = run_point_tight(k, inv, w1, dt, t_end, tol)
        else:
            dmax, dmin, n, it = run_point(k, inv, w1, dt, t_end, tol)
        out[i, 0], out[i, 1], out[i, 2], out[i, 3] = dmax, dmin, n, it
    return out


def gearscope_sweep_s(exe, extra):
    """Wall time of a whole `gearscope sweep` of the reference points, and its files' size."""
    with tempfile.TemporaryDirectory() as tmp:
        out = os.path.join(tmp, "out")
        t0 = time.perf_counter()
        subprocess.run([exe, "sweep", "--from", "200", "--to", "6000", "--points", "200",
                        "--out", out] + extra, capture_output=True, check=True)
        wall = time.perf_counter() - t0
        size = sum(os.path.getsize(os.path.join(out, f)) for f in os.listdir(out))
    return wall, size


def main():
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--every", type=int, default=1,
                    help="run every n-th of the 200 points (compared with `gearscope bench`)")
    ap.add_argument("--rounds", type=int, default=3,
                    help="alternating numba / gearscope rounds for the whole sweep")
    ap.add_argument("--simple", action="store_true",
                    help="the straightforward numba code (arrays, previous acceleration as "
                         "predictor) instead of the tight one")
    ap.add_argument("--gearscope", default=os.path.join(ROOT, "target", "release", "gearscope"))
    args = ap.parse_args()
    p = load_params(os.path.join(ROOT, "assets", "default-params.toml"))
    k = constants(p)
    all_omegas = np.array([200.0 + 5800.0 * i / 199 for i in range(200)])
    omegas = all_omegas[:: args.every].copy()
    dt, tol = 2.5e-7, 1e-11
    tight = not args.simple
    kind = "tight" if tight else "simple"
    inv = newton_inverses(k, dt)
    sweep(k, inv, omegas[:2].copy(), dt, tol, tight)  # compile (cached) outside the timing

    def numba_s():
        t0 = time.perf_counter()
        res = sweep(k, inv, omegas, dt, tol, tight)
        return time.perf_counter() - t0, res

    if args.every != 1:
        # A subset: against the kernel alone (`gearscope bench` on the same points).
        t, res = numba_s()
        out = subprocess.run(
            [args.gearscope, "bench", "--method", "newmark", "--t-sim", "0.0001",
             "--points", str(len(all_omegas)), "--every", str(args.every)],
            capture_output=True, text=True, check=True).stdout
        m = re.search(r"([0-9.]+) s wall", out)
        gs = float(m.group(1)) if m else float("nan")
        print(f"numba ({kind}): {len(omegas)} points {t:.2f} s; gearscope bench {gs:.2f} s; "
              f"ratio {t / gs:.1f}x")
        return 0
    # The whole sweep: numba's kernel against `gearscope sweep` end to end (every analysis
    # and file), in alternating rounds so that both see the same state of a shared machine.
    rows = []
    for r in range(args.rounds):
        t, res = numba_s()
        plain, size = gearscope_sweep_s(args.gearscope, ["--no-lyapunov"])
        lam, _ = gearscope_sweep_s(args.gearscope, [])
        rows.append((t, plain, lam))
        print(f"round {r + 1}: numba ({kind}) {t:.2f} s | gearscope sweep {plain:.2f} s "
              f"({t / plain:.1f}x), with lambda {lam:.2f} s ({t / lam:.1f}x); "
              f"{size / 1e6:.1f} MB of files")
    steps = res[:, 2].sum()
    for i in range(0, len(omegas), max(1, len(omegas) // 4)):
        print(f"  omega {omegas[i]:8.2f} rad/s: delta_max {res[i, 0]:.6e} m, "
              f"delta_min {res[i, 1]:.6e} m")
    print(f"numba: {steps:.3e} steps, {res[:, 3].sum() / steps:.2f} evaluations/step")
    ratios = sorted(t / plain for t, plain, _ in rows)
    print(f"median numba / gearscope sweep: {ratios[len(ratios) // 2]:.1f}x "
          f"(range {ratios[0]:.1f}-{ratios[-1]:.1f}x)")
    return 0

if __name__ == "__main__":
    sys.exit(main())
