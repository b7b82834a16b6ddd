#!/usr/bin/env python3
"""Dam-break onset, 2D (validation.md "Dam-break onset"; cases/dam_break_onset_2d.toml).

A column a wide and H high rests against the wall x = x0 on the floor y = 0 and is released at
t = 0. At t = 0+ the fluid is at rest, so the pressure is harmonic (div a = div g = 0), p = 0 on
the free surfaces (the top y = H and the dam face x = x0 + a), dp/dy = -rho g on the floor and
dp/dx = 0 on the wall. With X = x - x0 - a (the face at X = 0) and k_n = (n + 1/2) pi / H
(Pohle 1950; Stansby, Chegini & Barnes 1998, for a column of finite width):
  p(X, y) = rho g (H - y) - sum_n 2 rho g / (H k_n^2) cos(k_n y) cosh(k_n (X + a)) / cosh(k_n a)
  a_x(X, y) = -(1/rho) dp/dx = sum_n 2 g / (H k_n) cos(k_n y) sinh(k_n (X + a)) / cosh(k_n a)
On the face a_x -> (2 g / pi) ln cot(pi y / (4 H)) as y -> 0: the toe's acceleration is
singular, so the lowest particles of the face move fastest (at y = dx/2, dx = 0.02: 28 m/s^2).
For small t a face particle moves as u = a_x(x(0)) t (at mid-height it has moved dx/30 by
t = 0.02 s; the toe 0.07 dx by 0.01 s and 0.28 dx by 0.02 s, so the toe is gated at 0.01 s).
Gates: the pressure of the first frame (t = 0, the start's pressure) within 2 % of rho g H (RMS
over every particle); the face particles' u_x / t (the outermost particle of each row) against
a_x at their positions, RMS relative error over 0.1 H <= y <= 0.9 H within 5 % at the frames
nearest t = 0.01 and 0.02 s; the toe particle (the lowest row's) within 10 % at 0.01 s.
"""
import numpy as np

import common

TERMS = 4000


def _series(X, y, H, a):
    k = (np.arange(TERMS) + 0.5) * np.pi / H
    X = np.asarray(X, dtype=float)[:, None]
    y = np.asarray(y, dtype=float)[:, None]
    # cosh(k (X + a)) / cosh(k a) and sinh(...) / cosh(k a) without overflow (X <= 0).
    e = np.exp(k * X)
    damp = np.exp(-2 * k * (X + a))
    den = 1 + np.exp(-2 * k * a)
    return k, np.cos(k * y), e * (1 + damp) / den, e * (1 - damp) / den


def p_exact(X, y, H, a, g, rho):
    k, c, ch, _ = _series(X, y, H, a)
    return rho * g * (H - np.asarray(y, dtype=float)) - np.sum(2 * rho * g / (H * k * k) * c * ch, axis=1)


def ax_exact(X, y, H, a, g):
    k, c, _, sh = _series(X, y, H, a)
    return np.sum(2 * g / (H * k) * c * sh, axis=1)


def main():
    args = common.parse_args(__doc__)
    chk = common.Check("dam_break_onset", args)
    chk.run()
    c = chk.case
    g = abs(float(c["gravity"][1]))
    rho = chk.rho0
    b = c["block"][0]
    x0, y0 = float(b["min"][0]), float(b["min"][1])
    a, H = float(b["max"][0]) - x0, float(b["max"][1]) - y0
    dx = chk.dx
    chk.measure("column width a [m]", a)
    chk.measure("column height H [m]", H)

    frames = chk.frames()
    t0, path0 = frames[0]
    f0 = chk.frame(path0)
    P = f0["points"]
    err = (f0["pressure"] - p_exact(P[:, 0] - x0 - a, P[:, 1] - y0, H, a, g, rho)) / (rho * g * H)
    chk.measure("floor-centre pressure / (rho g H), exact", float(p_exact([-a / 2], [dx / 2], H, a, g, rho)[0] / (rho * g * H)))
    i_mid = int(np.argmin((P[:, 0] - x0 - a / 2) ** 2 + (P[:, 1] - y0 - dx / 2) ** 2))
    chk.measure("floor-centre pressure / (rho g H), start", float(f0["pressure"][i_mid] / (rho * g * H)))
    chk.measure("start pressure, largest |error| / (rho g H)", float(np.abs(err).max()))
    chk.gate(f"start pressure (t = {t0:g} s), RMS error / (rho g H)", float(np.sqrt(np.mean(err ** 2))), "<", 0.02)

    start = {int(i): k for k, i in enumerate(f0["id"])}  # id -> row in the first frame
    times = np.array([t for t, _ in frames])
    for t_want, gate_toe in ((0.01, True), (0.02, False)):
        j = int(np.argmin(np.abs(times - t_want)))
        t = float(times[j])
        if not (t > 0 and abs(t - t_want) <= 0.005):
            chk.gate_bool(f"a frame near t = {t_want} s", False, note=f"nearest {t}")
            continue
        f = chk.frame(frames[j][1])
        P, V = f["points"], f["velocity"]
        rows = {}
        for i in range(len(P)):
            r = int(round((P[i, 1] - y0 - dx / 2) / dx))
            if 0 <= r < int(round(H / dx)) and (r not in rows or P[i, 0] > P[rows[r], 0]):
                rows[r] = i
        idx = np.array([rows[r] for r in sorted(rows)])
        # The exact acceleration at each particle's start: u(t) = integral of a along its path,
        # a(x(0)) t to first order (the toe moves 0.07 dx by 0.01 s, 0.28 dx by 0.02 s).
        P0 = f0["points"][[start[int(i)] for i in f["id"][idx]]]
        y = P0[:, 1] - y0
        sim = V[idx, 0] / t
        th = ax_exact(P0[:, 0] - x0 - a, y, H, a, g)
        sel = (y >= 0.1 * H) & (y <= 0.9 * H)
        rel = float(np.sqrt(np.mean((sim[sel] - th[sel]) ** 2) / np.mean(th[sel] ** 2)))
        mid = int(np.argmin(np.abs(y - H / 4)))
        chk.measure(f"t = {t:.4g} s: face u_x / t at y = {y[mid]:.3g} m [m/s^2], run / exact", sim[mid],
                    note=f"exact {th[mid]:.4g}")
        chk.gate(f"t = {t:.4g} s: face u_x / t, RMS relative error over 0.1-0.9 H", rel, "<", 0.05)
        toe = float(sim[0] / th[0] - 1)
        chk.measure(f"t = {t:.4g} s: toe (y = {y[0]:.3g} m) u_x / t [m/s^2], run", sim[0], note=f"exact {th[0]:.4g}")
        if gate_toe:
            chk.gate(f"t = {t:.4g} s: toe u_x / t, |relative error|", abs(toe), "<", 0.10)
    chk.finish()


if __name__ == "__main__":
    main()
