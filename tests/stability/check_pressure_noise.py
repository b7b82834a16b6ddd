"""stability.pressure_noise: density invariance (IISPH) gives a noisier wall pressure than the
divergence-free stage of DFSPH and the blended constraint of IISPH-RIC at the same tolerance
(validation.md, "Known failure modes"; Bender & Koschier 2015, Cornelis et al. 2018).

Noise = standard deviation of a wall probe's pressure minus its 0.05 s centred moving average,
sampled every step (sphrun.noise). Asserted on the 2D dam break (cases/stability_dam_break_2d.toml,
dx = 0.05, to 1.2 s), at tolerances 1e-3 and 3e-3:
  - left-wall probe (under the collapsing column, wet all the time): iisph > dfsph, iisph > ric 0.05,
    iisph > ric 0.2;
  - right-wall probe (the impact, t >= 0.6 s), tolerance 1e-3: iisph > dfsph and iisph > ric 0.05.
The settling column's floor probe is printed, not asserted: there the ordering depends on the
tolerance (docs/stability.md has the sweep), so the literature claim does not hold in general.
usage: check_pressure_noise.py UNISPH WORK_DIR
"""
import sys

import sphrun

FORMS = [("iisph", ["solver.method=iisph"]), ("dfsph", ["solver.method=dfsph"]),
         ("ric 0.05", ["solver.method=iisph-ric", "solver.alpha=0.05"]),
         ("ric 0.2", ["solver.method=iisph-ric", "solver.alpha=0.2"])]


def main():
    unisph, work = sphrun.check_args(sys.argv)
    c = sphrun.Check("stability.pressure_noise")
    dam = sphrun.REPO / "cases" / "stability_dam_break_2d.toml"
    col = sphrun.REPO / "cases" / "stability_column_2d.toml"

    for tol in (1e-3, 3e-3):
        left, right = {}, {}
        for label, sets in FORMS:
            r = sphrun.run_case(unisph, dam, work / ("dam_%s_%g" % (label.replace(" ", "_"), tol)),
                                sets + ["solver.tolerance=%g" % tol])
            c.that(r.ok and not r.reporting_problems(), "dam break %s, tol %g completes and reports consistently" % (label, tol))
            left[label] = r.pressure_noise("p_left_wall", 0.05)
            right[label] = r.pressure_noise("p_right_wall", 0.05, 0.6)
        c.note("tol %g, left-wall noise [Pa]: %s" % (tol, ", ".join("%s %.0f" % kv for kv in left.items())))
        c.note("tol %g, right-wall noise [Pa]: %s" % (tol, ", ".join("%s %.0f" % kv for kv in right.items())))
        for other in ("dfsph", "ric 0.05", "ric 0.2"):
            c.that(left["iisph"] > left[other], "tol %g, left wall: iisph noise %.0f Pa > %s %.0f Pa"
                   % (tol, left["iisph"], other, left[other]))
        if tol == 1e-3:
            for other in ("dfsph", "ric 0.05"):
                c.that(right["iisph"] > right[other], "tol %g, right wall: iisph noise %.0f Pa > %s %.0f Pa"
                       % (tol, right["iisph"], other, right[other]))
            c.note("tol %g, right wall, ric 0.2 vs iisph: %.0f vs %.0f Pa (not asserted)"
                   % (tol, right["ric 0.2"], right["iisph"]))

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
