"""Python peers of the Rust benchmarks (benches/peers.rs), same workloads, one JSON line each.

* statsmodels ols + anova_lm (typ=3) of the full quadratic on Table 4.7
* scipy.optimize.curve_fit of Bingham and Herschel-Bulkley on the same 50-point flow curve
* pyswarms GlobalBestPSO, 100 particles x 1000 iterations, on the Table 4.6 shear stress
"""
import json, os, sys, time, timeit

import numpy as np


def median_time(fn, reps, warm=3):
    for _ in range(warm):
        fn()
    ts = []
    for _ in range(reps):
        t0 = time.perf_counter()
        fn()
        ts.append(time.perf_counter() - t0)
    ts.sort()
    return ts[len(ts) // 2]


root = sys.argv[1]
import pandas as pd
import statsmodels.formula.api as smf
from statsmodels.stats.anova import anova_lm

d = pd.read_csv(f"{root}/datasets/thesis/table_4_7_doe_fluid.csv")
d = d.rename(columns={"gap_mm": "h", "particle_pct": "P", "current_a": "C", "shear_stress_pa": "S"})
out = {}


def doe():
    m = smf.ols("S ~ h + P + C + h:P + h:C + P:C + I(h**2) + I(P**2) + I(C**2)", data=d).fit()
    a = anova_lm(m, typ=3)
    out["f"] = m.fvalue
    return a


print(json.dumps({"case": "doe_quadratic_anova_27", "median_s": median_time(doe, 200), "model_f": out["f"]}))

from scipy.optimize import curve_fit

g = 10 ** (-2 + 4 * np.arange(50) / 49)
noise = np.array([((i * 7919 % 13) - 6) / 6 for i in range(50)])
tau = (1200 + 4 * g ** 0.8) * (1 + 0.01 * noise)
bing = lambda x, ty, eta: ty + eta * x
hb = lambda x, ty, k, n: ty + k * x ** n
res = {}


def fb():
    p, _ = curve_fit(bing, g, tau, p0=[1000, 1])
    res["b"] = p[0]


def fh():
    p, _ = curve_fit(hb, g, tau, p0=[1000, 1, 1], bounds=([0, 1e-12, 0.05], [np.inf, np.inf, 3]))
    res["h"] = p[0]


print(json.dumps({"case": "flow_bingham_50", "median_s": median_time(fb, 500), "tau_y": res["b"]}))
print(json.dumps({"case": "flow_hb_50", "median_s": median_time(fh, 500), "tau_y": res["h"]}))

import pyswarms as ps

c = [44468.49, 2561.72, -3026.73, 108.92, -116.71, -1634.89, 81.46, 934.58, 51.41, 217.35]


def neg_shear(x):
    h, P, C = x[:, 0], x[:, 1], x[:, 2]
    return -(c[0] + c[1] * h + c[2] * P + c[3] * C + c[4] * h * P + c[5] * h * C + c[6] * P * C + c[7] * h * h + c[8] * P * P + c[9] * C * C)


bounds = (np.array([0.25, 25, 0.5]), np.array([1, 35, 2]))
best = {}


def run_pso():
    opt = ps.single.GlobalBestPSO(n_particles=100, dimensions=3, options={"c1": 2.0, "c2": 3.0, "w": 0.5}, bounds=bounds)
    cost, pos = opt.optimize(neg_shear, iters=1000, verbose=False)
    best["v"] = -cost


np.random.seed(7)
print(json.dumps({"case": "pso_100x1000_table46", "median_s": median_time(run_pso, 5, warm=1), "best": best["v"]}))


# --- quarter car (Table 8.5) with the Table 8.3 fuzzy controller and the in-loop MR damper,
# 100 s at 1 kHz output on the class D road written by benches/peers.rs, scipy solve_ivp
# (RK45). The fuzzy controller is evaluated inside the right-hand side (continuous control);
# mrlab holds each command for the 1 ms control interval, so the RMS values agree to ~1 %.
from scipy.integrate import solve_ivp

road = np.loadtxt(f"{root}/target/bench/road_bench.csv", delimiter=",", skiprows=1)
rt, rz = road[:, 0], road[:, 1]
rdt = rt[1] - rt[0]
M1, M2, K1, K2, C2 = 535.0, 40.0, 96000.0, 350000.0, 300.0
C = [150.0, -225.0, 407.15, 336.2]
VS, CV, IMAX, TAU = 0.02, 1000.0, 0.5, 0.010
RULES = np.array([[4, 4, 4, 3, 2], [4, 4, 3, 2, 1], [4, 3, 2, 1, 0], [3, 2, 1, 0, 0], [2, 1, 0, 0, 0]])
MASKS = [RULES == o for o in range(5)]
Y = np.linspace(-0.5, 0.5, 201)
OUT_MF = np.array([np.maximum(0.0, 1.0 - np.abs(Y - (-0.5 + 0.25 * k)) / 0.25) for k in range(5)])


def memberships(x, r):
    x = min(max(x, -r), r)
    h = r / 2.0
    c = -r + h * np.arange(5)
    m = np.maximum(0.0, 1.0 - np.abs(x - c) / h)
    if x <= c[0]:
        m[0] = 1.0
    if x >= c[4]:
        m[4] = 1.0
    return m


def fuzzy(x1, x2):
    w = np.minimum.outer(memberships(x1, 3.0), memberships(x2, 1.0))
    s = np.array([w[mk].max() for mk in MASKS])
    mu = np.max(np.minimum(s[:, None], OUT_MF), axis=0)
    den = mu.sum()
    return float((mu * Y).sum() / den) if den > 0 else 0.0


def force(v, i):
    i = min(max(i, 0.0), IMAX)
    f = ((C[0] * i + C[1]) * i + C[2]) * i + C[3]
    return f * np.tanh(v / VS) + CV * v


def rhs(t, x):
    k = min(int(t / rdt), len(rz) - 2)
    zd = (rz[k + 1] - rz[k]) / rdt
    zr = rz[k] + zd * (t - rt[k])
    vrel = x[2] - x[3]
    u = min(max(fuzzy(vrel, x[2]), 0.0), IMAX)
    fd = force(vrel, x[4])
    fs = K1 * (x[0] - x[1]) + fd
    ft = K2 * (x[1] - zr) + C2 * (x[3] - zd)
    return [x[2], x[3], -fs / M1, (fs - ft) / M2, (u - x[4]) / TAU]


qc = {}


def run_qc():
    sol = solve_ivp(rhs, (0.0, rt[-1]), [rz[0], rz[0], 0.0, 0.0, 0.0], method="RK45", t_eval=rt, max_step=1e-3, rtol=1e-6, atol=1e-9)
    x = sol.y
    acc = -(K1 * (x[0] - x[1]) + np.array([force(v, i) for v, i in zip(x[2] - x[3], x[4])])) / M1
    qc["rms"] = float(np.sqrt(np.mean(acc ** 2)))


print(json.dumps({"case": "quarter_fuzzy_100s_1khz", "median_s": median_time(run_qc, 1, warm=0), "rms_acc": qc["rms"]}))


# ---- Spencer's modified Bouc-Wen over 10 s at 10 kHz (same parameters and input as the Rust side)
from scipy.integrate import solve_ivp
AL, C0, C1, K0, K1, A_BW, R_BW, N_BW = 700.0, 4000.0, 40000.0, 20000.0, 500.0, 3000.0, 0.2, 2.0
BETA, GAMMA = A_BW * (1 - R_BW) / 2, A_BW * (1 + R_BW) / 2
XA, W = 0.01, 2 * np.pi * 2.0


TS = np.arange(100001) / 10000.0
XS, VS_ = XA * np.sin(W * TS), XA * W * np.cos(W * TS)


def spencer_rhs(t, s):
    # the input is a sampled record (as in identification), interpolated linearly like mrlab does
    z, y = s
    x, v = np.interp(t, TS, XS), np.interp(t, TS, VS_)
    yd = (AL * z + C0 * v + K0 * (x - y)) / (C0 + C1)
    wv = v - yd
    zd = A_BW * wv - BETA * wv * abs(z) ** N_BW - GAMMA * abs(wv) * z * abs(z) ** (N_BW - 1)
    return [zd, yd]


sp = {}
ts = np.arange(100001) / 10000.0


def run_spencer():
    sol = solve_ivp(spencer_rhs, (0.0, 10.0), [0.0, 0.0], method="RK45", t_eval=ts, rtol=1e-6, atol=1e-9)
    z, y = sol.y
    x, v = XA * np.sin(W * ts), XA * W * np.cos(W * ts)
    f = C1 * (AL * z + C0 * v + K0 * (x - y)) / (C0 + C1) + K1 * x
    sp["rms"] = float(np.sqrt(np.mean(f ** 2)))
    try:
        import csv as _csv
        ref = np.array([[float(a), float(b)] for a, b in list(_csv.reader(open(os.path.join(root, "target/bench/spencer_bench.csv"))))[1:]])
        sp["nrmse_vs_mrlab"] = float(np.sqrt(np.mean((f[::10][: len(ref)] - ref[:, 1]) ** 2)) / np.max(np.abs(ref[:, 1])))
    except Exception:
        pass


print(json.dumps({"case": "spencer_10s_10khz", "median_s": median_time(run_spencer, 1, warm=0), "rms_force": sp["rms"], **({"nrmse_vs_mrlab": sp["nrmse_vs_mrlab"]} if "nrmse_vs_mrlab" in sp else {})}))


# ---- one per-test Bouc-Wen identification: differential_evolution then least_squares on the
# full parameter vector (c0, k0, alpha, A, r, n, f0), as a scipy user would write it
from scipy.optimize import differential_evolution, least_squares

try:
    bwd = np.loadtxt(os.path.join(root, "target/bench/bw_bench.csv"), delimiter=",", skiprows=1)
    bt, bx, bv, bf = bwd.T
    bdt = bt[1] - bt[0]
    fmax = np.max(np.abs(bf))
    vmax, xmax = np.max(np.abs(bv)), np.max(np.abs(bx))
    sel = slice(int(1.0 / bdt), None)  # after the first cycle, as mrlab's warm-up

    def bw_sim(p):
        c0, k0, al, a, r, n, f0 = p
        be, ga = a * (1 - r) / 2, a * (1 + r) / 2
        z = 0.0
        out = np.empty_like(bv)
        h = bdt / 4
        for i in range(len(bv)):
            out[i] = c0 * bv[i] + k0 * bx[i] + al * z + f0
            if i + 1 < len(bv):
                for k in range(4):
                    vv = bv[i] + (bv[i + 1] - bv[i]) * (k + 0.5) / 4
                    def g(z):
                        return a * vv - be * vv * abs(z) ** n - ga * abs(vv) * z * abs(z) ** (n - 1)
                    k1 = g(z); k2 = g(z + h / 2 * k1); k3 = g(z + h / 2 * k2); k4 = g(z + h * k3)
                    z += h / 6 * (k1 + 2 * k2 + 2 * k3 + k4)
        return out

    lo = [0, -fmax / xmax, 0, 1 / xmax, -0.999, 1, -0.3 * fmax]
    hi = [5 * fmax / vmax, fmax / xmax, 2 * fmax, 3000 / xmax, 0.999, 4, 0.3 * fmax]

    def resid(p):
        # an unstable explicit step at a sharp yield gives inf/NaN: a large residual instead
        r = (bw_sim(p) - bf)[sel] / fmax
        return np.where(np.isfinite(r), r, 1e3)

    bwres = {}

    def run_bw():
        de = differential_evolution(lambda p: float(np.sum(resid(p) ** 2)), list(zip(lo, hi)), seed=1, maxiter=20, popsize=10, tol=1e-8, polish=False)
        ls = least_squares(resid, de.x, bounds=(lo, hi))
        bwres["nrmse"] = float(np.sqrt(np.mean(ls.fun ** 2)))

    print(json.dumps({"case": "bw_identify_per_test", "median_s": median_time(run_bw, 1, warm=0), "nrmse": bwres.get("nrmse")}))
except FileNotFoundError:
    pass
