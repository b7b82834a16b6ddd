"""stability.pressure_noise: density invariance (IISPH) gives a noisier wall pressure than the
divergence-free stage of DFSPH and the blended constraint of IISPH-RIC at the same tolerance
(validation.md, "Known failure modes"; Bender & Koschier 2015, Cornelis et al. 2018), and the
extrapolated wall pressure (the default, method.md §2.1) is quieter than the mirror wall.

Noise = standard deviation of a wall probe's pressure minus its 0.05 s centred moving average,
sampled every step (sphrun.noise). The dam break is a chaotic flow: one run's noise moves by
+-20 % with any change of its trajectory (IISPH's left-wall noise read 5,264 / 8,658 / 5,707 Pa
from the hydrostatic / Poisson / zero start), so each noise here is the mean over an ensemble of
five runs at time.cfl = 0.38, 0.39, 0.40, 0.41, 0.42 (printed with its standard error). Asserted
on the 2D dam break (cases/stability_dam_break_2d.toml, dx = 0.05, to 1.2 s), at tolerances 1e-3
and 3e-3, on the ensemble means:
  - the literature's claim, on the mirror wall (Akinci et al. 2012's pressure mirroring, the
    boundary of the papers above): left-wall probe (under the collapsing column, wet all the
    time) iisph > ric 0.05, iisph > ric 0.2, and iisph > dfsph at tol 3e-3; right-wall probe
    (the impact, t >= 0.6 s), tolerance 1e-3: iisph > dfsph and iisph > ric 0.05;
  - the extrapolated wall: left-wall noise below the mirror wall's for iisph, ric 0.05 and
    ric 0.2, and iisph > ric 0.05, iisph > ric 0.2 there too.
Printed, not asserted, because the ensemble does not separate them (2026-12-22): iisph against
dfsph on the mirror wall's left probe at tol 1e-3 (8,087 against 7,795 Pa, standard errors
~600 Pa), on the extrapolated wall (6,242 / 5,138 Pa at 1e-3, 6,560 / 5,909 at 3e-3), and
dfsph's extrapolated against mirror wall (5,138 / 7,795 at 1e-3, 5,909 / 5,531 at 3e-3).
The settling column's floor probe is printed, not asserted: there the ordering depends on the
tolerance (docs/stability.md has the sweep), so the literature claim does not hold in general.
usage: check_pressure_noise.py UNISPH WORK_DIR
"""
import math
import sys

import numpy as np

import sphrun

CFLS = (0.38, 0.39, 0.40, 0.41, 0.42)  # the ensemble: five trajectories of one flow

FORMS = [("iisph", ["solver.method=iisph"]), ("dfsph", ["solver.method=dfsph"]),
         ("ric 0.05", ["solver.method=iisph-ric", "solver.alpha=0.05"]),
         ("ric 0.2", ["solver.method=iisph-ric", "solver.alpha=0.2"])]


def mean_and_error(values):
    """Mean and standard error of the mean (nan if any value is nan)."""
    v = np.asarray(values, dtype=float)
    return float(v.mean()), float(v.std(ddof=1) / math.sqrt(len(v)))


def main():
    unisph, work = sphrun.check_args(sys.argv)
    c = sphrun.Check("stability.pressure_noise")
    dam = sphrun.REPO / "cases" / "stability_dam_break_2d.toml"
    col = sphrun.REPO / "cases" / "stability_column_2d.toml"

    for tol in (1e-3, 3e-3):
        left, right = {}, {}
        err_l, err_r = {}, {}
        for wall in ("mirror", "extrapolate"):
            for label, sets in FORMS:
                ls, rs, ok = [], [], True
                for cfl in CFLS:
                    r = sphrun.run_case(unisph, dam, work / ("dam_%s_%s_%g_%g" % (wall, label.replace(" ", "_"), tol, cfl)),
                                        sets + ["solver.tolerance=%g" % tol, "solver.boundary_pressure=" + wall,
                                                "time.cfl=%g" % cfl])
                    ok = ok and r.ok and not r.reporting_problems()
                    ls.append(r.pressure_noise("p_left_wall", 0.05))
                    rs.append(r.pressure_noise("p_right_wall", 0.05, 0.6))
                c.that(ok, "dam break %s, %s wall, tol %g: the %d runs complete and report consistently"
                       % (label, wall, tol, len(CFLS)))
                left[wall, label], err_l[wall, label] = mean_and_error(ls)
                right[wall, label], err_r[wall, label] = mean_and_error(rs)
            c.note("tol %g, %s wall, left-wall noise [Pa], ensemble mean +- standard error: %s" % (tol, wall, ", ".join(
                "%s %.0f +- %.0f" % (label, left[wall, label], err_l[wall, label]) for label, _ in FORMS)))
            c.note("tol %g, %s wall, right-wall noise [Pa], ensemble mean +- standard error: %s" % (tol, wall, ", ".join(
                "%s %.0f +- %.0f" % (label, right[wall, label], err_r[wall, label]) for label, _ in FORMS)))
        def iisph_louder(noise, wall, side, others):
            for other in others:
                c.that(noise[wall, "iisph"] > noise[wall, other], "tol %g, %s wall, %s wall: iisph noise %.0f Pa > %s %.0f Pa"
                       % (tol, wall, side, noise[wall, "iisph"], other, noise[wall, other]))

        iisph_louder(left, "mirror", "left", ("dfsph", "ric 0.05", "ric 0.2") if tol == 3e-3 else ("ric 0.05", "ric 0.2"))
        if tol == 1e-3:
            c.note("tol %g, mirror wall, left wall, iisph vs dfsph: %.0f vs %.0f Pa (not separated by the ensemble; "
                   "not asserted)" % (tol, left["mirror", "iisph"], left["mirror", "dfsph"]))
        iisph_louder(left, "extrapolate", "left", ("ric 0.05", "ric 0.2"))
        c.note("tol %g, extrapolated wall, left wall, iisph vs dfsph: %.0f vs %.0f Pa (not asserted)"
               % (tol, left["extrapolate", "iisph"], left["extrapolate", "dfsph"]))
        c.note("tol %g, dfsph: left-wall noise, extrapolated wall %.0f Pa, mirror wall %.0f Pa (not asserted)"
               % (tol, left["extrapolate", "dfsph"], left["mirror", "dfsph"]))
        for label in ("iisph", "ric 0.05", "ric 0.2"):
            c.that(left["extrapolate", label] < left["mirror", label],
                   "tol %g, %s: left-wall noise, extrapolated wall %.0f Pa < mirror wall %.0f Pa"
                   % (tol, label, left["extrapolate", label], left["mirror", label]))
        if tol == 1e-3:
            iisph_louder(right, "mirror", "right", ("dfsph", "ric 0.05"))
            c.note("tol %g, mirror wall, right wall, ric 0.2 vs iisph: %.0f vs %.0f Pa (not asserted)"
                   % (tol, right["mirror", "ric 0.2"], right["mirror", "iisph"]))

    floor = {}
    for label, sets in FORMS[:3]:
        r = sphrun.run_case(unisph, col, work / ("column_" + label.replace(" ", "_")), sets)
        c.that(r.ok and not r.reporting_problems(), "column %s completes and reports consistently" % label)
        floor[label] = r.pressure_noise("p_floor", 0.05, 1.5)
    c.note("settling column, tol 1e-3, floor noise after 1.5 s [Pa]: %s (documented, not asserted)"
           % ", ".join("%s %.0f" % kv for kv in floor.items()))
    c.finish()


if __name__ == "__main__":
    main()
