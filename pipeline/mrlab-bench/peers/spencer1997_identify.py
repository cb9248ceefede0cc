"""The scipy peer of `cargo bench --bench identify` (issue 22 section 4).

The command-dependent Spencer model (normalised Bouc-Wen form, linear command laws, n fixed at
2, the command filter du/dt = -eta (u - c) with its exact zero-order hold) identified on the
record mrlab fits, in the box mrlab searches (both read from target/bench/, written by the Rust
side): differential evolution on the unit cube (log coordinates where mrlab searches on a log
scale), then scipy.optimize.least_squares from its best point, as a scipy user would write it.
The model's right-hand side is compiled with numba (RK4, sub-steps per sample so that the
Bouc-Wen rate times the sub-step stays at most 1), one core.

Usage: spencer1997_identify.py REPO_ROOT  ->  one JSON line
"""

import json
import math
import os
import sys
import time

import numpy as np
from numba import njit
from scipy.optimize import differential_evolution, least_squares

SLOTS = ["alpha", "alpha·u", "c0", "c0·u", "c1", "c1·u", "k0", "k1", "A", "r", "n", "f0"]


@njit  # compiled on each run, outside the timed part (no cache files in the source tree)
def simulate(p, eta, dt, x, v, cmd):
    al_a, al_b, c0a, c0b, c1a, c1b, k0, k1, a, r, n, f0 = p
    nn = x.shape[0]
    # the filtered command at the samples, settled at the first value
    u = np.empty(nn)
    g = math.exp(-eta * dt)
    uu = cmd[0]
    for i in range(nn):
        u[i] = uu
        uu = cmd[i] + (uu - cmd[i]) * g
    beta = 0.5 * a * (1.0 - r)
    gamma = 0.5 * a * (1.0 + r)
    z = 0.0
    y = x[0]
    out = np.empty(nn)
    dz = np.zeros(4)
    dy = np.zeros(4)
    for i in range(nn):
        al = al_a + al_b * u[i]
        c0 = c0a + c0b * u[i]
        c1 = c1a + c1b * u[i]
        yd = (al * z + c0 * v[i] + k0 * (x[i] - y)) / (c0 + c1)
        out[i] = c1 * yd + k1 * x[i] + f0
        if i + 1 == nn:
            break
        vmax = max(abs(v[i]), abs(v[i + 1]))
        m = int(math.ceil(a * max(n, 1.0) * vmax * dt))
        m = min(max(m, 1), 256)
        h = dt / m
        for k in range(m):
            zs = z
            ys = y
            for s in range(4):
                if s == 0:
                    f, zt, yt = 0.0, zs, ys
                elif s == 3:
                    f, zt, yt = 1.0, zs + h * dz[2], ys + h * dy[2]
                else:
                    f, zt, yt = 0.5, zs + 0.5 * h * dz[s - 1], ys + 0.5 * h * dy[s - 1]
                fr = (k + f) / m
                xt = x[i] + (x[i + 1] - x[i]) * fr
                vt = v[i] + (v[i + 1] - v[i]) * fr
                ut = u[i] + (u[i + 1] - u[i]) * fr
                alt = al_a + al_b * ut
                c0t = c0a + c0b * ut
                c1t = c1a + c1b * ut
                ydt = (alt * zt + c0t * vt + k0 * (xt - yt)) / (c0t + c1t)
                w = vt - ydt
                az = abs(zt)
                zn1 = az if n == 2.0 else (az ** (n - 1.0) if az > 0.0 else 0.0)
                dz[s] = a * w - beta * w * az * zn1 - gamma * abs(w) * zt * zn1
                dy[s] = ydt
            z = zs + h / 6.0 * (dz[0] + 2.0 * dz[1] + 2.0 * dz[2] + dz[3])
            y = ys + h / 6.0 * (dy[0] + 2.0 * dy[1] + 2.0 * dy[2] + dy[3])
        if not (math.isfinite(z) and math.isfinite(y)):
            out[i + 1:] = np.nan
            break
    return out


def main():
    root = sys.argv[1]
    d = os.path.join(root, "target", "bench")
    spec = json.load(open(os.path.join(d, "spencer1997_box.json"), encoding="utf-8"))
    train = np.loadtxt(os.path.join(d, "spencer1997_train.csv"), delimiter=",", skiprows=1)
    test = np.loadtxt(os.path.join(d, "spencer1997_test.csv"), delimiter=",", skiprows=1)
    box = spec["box"]
    names = [b["name"] for b in box]
    lo = np.array([b["lo"] for b in box])
    hi = np.array([b["hi"] for b in box])
    log = np.array([b["log"] for b in box])
    fixed = spec["fixed"]
    start = spec["fit_start"]
    dt = train[1, 0] - train[0, 0]

    def natural(q):
        return np.where(log, np.exp(np.log(np.where(log, lo, 1.0)) + q * (np.log(np.where(log, hi, 2.0))
                                                                       - np.log(np.where(log, lo, 1.0)))),
                        lo + q * (hi - lo))

    def params(q):
        nat = natural(q)
        byname = dict(zip(names, nat))
        byname.update(fixed)
        return np.array([byname[s] for s in SLOTS]), byname["eta"]

    def model(q, rec):
        p, eta = params(q)
        return simulate(p, eta, dt, rec[:, 1], rec[:, 2], rec[:, 3])

    scale = np.max(np.abs(train[start:, 4]))
    assert [n for n, _ in spec["published"]] == SLOTS

    def resid(q):
        r = (model(q, train)[start:] - train[start:, 4]) / scale
        # a diverged or runaway simulation: a large finite residual (as mrlab's 1e6 N), no overflow
        return np.clip(np.where(np.isfinite(r), r, 1e3), -1e3, 1e3)

    simulate(np.array([1.0] * 12), 10.0, dt, train[:10, 1], train[:10, 2], train[:10, 3])  # compile
    # the published model on the noisy record: the noise floor, and the cost of one simulation
    p_pub = np.array([v for _, v in spec["published"]])
    sims = []
    for _ in range(5):
        t = time.perf_counter()
        f_pub = simulate(p_pub, 190.0, dt,  # the paper's eta = 190 1/s
                          train[:, 1], train[:, 2], train[:, 3])
        sims.append(time.perf_counter() - t)
    published_nrmse = float(np.sqrt(np.mean((f_pub[start:] - train[start:, 4]) ** 2)) / scale)
    t0 = time.perf_counter()
    de = differential_evolution(lambda q: float(np.sum(resid(q) ** 2)), [(0.0, 1.0)] * len(names), seed=1,
                                maxiter=40, popsize=10, tol=1e-8, polish=False)
    ls = least_squares(resid, de.x, bounds=(0.0, 1.0), method="trf", x_scale="jac")
    wall = time.perf_counter() - t0
    nrmse = float(np.sqrt(np.mean(ls.fun ** 2)))
    f_test = model(ls.x, test)
    ts = start
    err = f_test[ts:] - test[ts:, 4]
    test_rmse = float(np.sqrt(np.mean(err ** 2)))
    test_nrmse = test_rmse / float(np.max(np.abs(test[ts:, 4])))
    print(json.dumps({"case": "spencer1997_identify_37k", "median_s": wall, "nrmse": nrmse, "test_nrmse": test_nrmse,
                      "test_rmse_over_noise": test_rmse / spec["noise_n"], "published_nrmse": published_nrmse,
                      "simulate_s": sorted(sims)[2],
                      "evaluations": int(de.nfev + ls.nfev + ls.njev * len(names)), "de_nfev": int(de.nfev),
                      "ls_nfev": int(ls.nfev), "ls_njev": int(ls.njev)}))


if __name__ == "__main__":
    main()
