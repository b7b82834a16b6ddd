#!/usr/bin/env python3
"""2D dam break (validation.md): the surge front vs Koshizuka & Oka 1996 and Martin & Moyce 1952.

The case's surge_front probe (largest x of fluid within 2 dx of the floor, plus dx/2) gives
Z = x / a against T = t sqrt(2 g / a), a the column width. Gate: within 10 % of Koshizuka &
Oka at each of their points with 0 < T <= 3 (Z_sim linearly interpolated in time).
Two figures are gated: without a time shift, and with the best shift delta in [0, 0.2] of T
(Z_sim(T - delta) against the experiment at T: the experiment's gate-opening lag; accepted
practice, validation.md). Martin & Moyce (both column widths, T <= 3) and the dimensional
a = 1 m series of Koshizuka & Oka are reported. The run goes to the case's end, past the impact on the
right wall: no particle may leak through a wall (every frame is checked).
The smoothness of the right-wall pressure probe is reported: the known IISPH noise.
"""
import math

import numpy as np

import common

# Measured levels (the full-resolution case dam_break_2d.toml, dx = 0.02, to t = 1 s, which
# CI runs: 5000 particles, seconds), asserted where the specification gate is missed:
#   max relative error vs Koshizuka & Oka, T <= 3, gate 10 %:
#     no shift:        iisph 21.3 %, dfsph 21.4 %, iisph-ric 21.4 %
#     best shift <= 0.2: iisph 11.6 %, dfsph 11.7 %, iisph-ric 11.7 %
#   (the simulated front runs ahead of the experiment from T = 1.5 on; the error grows with T)
# On the CI variant (dam_break_2d_ci.toml, dx = 0.05): 18.2 % / 9.0 % (iisph).
BOUNDS = {
    ("noshift", "dam_break_2d.toml"): 0.25,
    ("shift", "dam_break_2d.toml"): 0.14,
    ("noshift", "dam_break_2d_ci.toml"): 0.22,
    ("shift", "dam_break_2d_ci.toml"): 0.12,
}


def front_error(T, Z, Tref, Zref, shift):
    zs = np.interp(Tref - shift, T, Z)
    return np.abs(zs - Zref) / Zref


def main():
    args = common.parse_args(__doc__)
    chk = common.Check("dam_break", args)
    chk.run()
    c = chk.case
    g = float(np.linalg.norm(c["gravity"][:2]))
    a = float(c["block"][0]["max"][0] - c["wall"][0]["min"][0])
    pr = chk.probes()
    T = pr["t"] * math.sqrt(2 * g / a)
    Z = pr["front"] / a
    chk.measure("column width a [m]", a)
    chk.measure("simulated T range", T[-1])

    ko = common.read_table(common.data_file("dam_break_front_koshizuka_oka_1996.csv"))
    sel = (ko["T"] > 0) & (ko["T"] <= 3.0)
    Tk, Zk = ko["T"][sel], ko["Z"][sel]
    if T[-1] < Tk.max():
        chk.gate_bool("run reaches T = 3", False)

    e0 = front_error(T, Z, Tk, Zk, 0.0)
    shifts = np.linspace(0.0, 0.2, 41)
    errs = [front_error(T, Z, Tk, Zk, s).max() for s in shifts]
    k = int(np.argmin(errs))
    print("   T_KO   Z_KO   Z_sim  rel.err (no shift)")
    for tk, zk, e in zip(Tk, Zk, e0):
        print(f"  {tk:5.3f}  {zk:5.3f}  {np.interp(tk, T, Z):5.3f}  {e:+.3f}")
    key = args.case.split("/")[-1]
    ci = args.level == "ci"
    chk.gate("front vs Koshizuka & Oka, T <= 3, max rel. error (no shift)", float(e0.max()), "<", 0.10,
             bound=BOUNDS.get(("noshift", key)) if ci else None)
    chk.gate(f"front vs Koshizuka & Oka, T <= 3, max rel. error (best shift {shifts[k]:.3f} in T)",
             float(errs[k]), "<", 0.10, bound=BOUNDS.get(("shift", key)) if ci else None)
    chk.info["best_shift_T"] = float(shifts[k])

    mm = common.read_table(common.data_file("dam_break_front_martin_moyce_1952.csv"))
    for series in sorted(set(mm["series"])):
        m = np.array([s == series for s in mm["series"]]) & (mm["T"] <= 3.0)
        e = front_error(T, Z, mm["T"][m], mm["Z"][m], 0.0)
        chk.measure(f"front vs Martin & Moyce ({series}), T <= 3, max rel. error", float(e.max()))
    dim_ko = common.read_table(common.data_file("dam_break_front_koshizuka_oka_1996_a1m.csv"))
    m = dim_ko["t_s"] * math.sqrt(2 * g / a) <= 3.0
    e = np.abs(np.interp(dim_ko["t_s"][m], pr["t"], pr["front"]) - dim_ko["x_front_m"][m]) / dim_ko["x_front_m"][m]
    chk.measure("front vs Koshizuka & Oka a = 1 m series (DualSPHysics), T <= 3, max rel. error", float(e.max()))

    # Leakage. The tank's wall surfaces are the domain bounds; the first wall-sample layer lies
    # dx/2 beyond them. A particle centre past the surface is counted and reported (case.hpp
    # calls leaving the domain an error; the solver does not flag it, see docs/validation.md);
    # one past the first sample layer has leaked through the wall: gate 0.
    lo, hi = np.array(c["wall"][0]["min"][:2]), np.array(c["wall"][0]["max"][:2])
    dx = chk.dx
    frames = chk.frames()
    n0 = chk.frame(frames[0][1])["points"].shape[0]
    worst_out, worst_depth, leaked, lost = 0, 0.0, 0, 0
    for t, path in frames:
        x = chk.frame(path)["points"][:, :2]
        depth = np.max(np.maximum(lo - x, x - hi), axis=1)
        worst_out = max(worst_out, int((depth > 0).sum()))
        worst_depth = max(worst_depth, float(depth.max()))
        leaked = max(leaked, int((depth > 0.5 * dx).sum()))
        lost = max(lost, n0 - x.shape[0])
    chk.measure("most particle centres beyond the wall surface in one frame", worst_out, fmt="d")
    chk.measure("deepest wall penetration / dx", max(worst_depth, 0.0) / dx)
    if "max_outside_domain" in chk.summary:
        chk.measure("most fluid particles outside the domain after a step (summary.json)",
                    int(chk.summary["max_outside_domain"]), fmt="d")
    chk.gate("particles leaked through the wall (past the first sample layer) or lost", float(leaked + lost),
             "<=", 0.0, fmt=".0f")

    # Pressure noise at the right wall after impact: RMS of the step-to-step change relative
    # to the mean (the probe is sampled every probes.every seconds).
    if "p_right_wall" in pr:
        p = pr["p_right_wall"]
        hit = np.nonzero(p > 0)[0]
        if hit.size > 4:
            q = p[hit[0]:]
            rough = float(np.sqrt(np.mean(np.diff(q) ** 2)) / max(np.mean(np.abs(q)), 1e-12))
            chk.measure("right-wall pressure after impact: RMS step change / mean", rough)
            chk.measure("right-wall pressure after impact: max [Pa]", float(q.max()))
    chk.finish()


if __name__ == "__main__":
    main()
