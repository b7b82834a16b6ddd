"""stability.pressure_noise: density invariance (IISPH) gives a noisier wall pressure than the
divergence-free stage of DFSPH and the blended constraint of IISPH-RIC at the same tolerance
(validation.md, "Known failure modes"; Bender & Koschier 2015, Cornelis et al. 2018), and the
extrapolated wall pressure (the default, method.md §2.1) is quieter than the mirror wall.

Noise = standard deviation of a wall probe's pressure minus its 0.05 s centred moving average,
sampled every step (sphrun.noise). Asserted on the 2D dam break (cases/stability_dam_break_2d.toml,
dx = 0.05, to 1.2 s), at tolerances 1e-3 and 3e-3:
  - the literature's claim, on the mirror wall (Akinci et al. 2012's pressure mirroring, the
    boundary of the papers above): left-wall probe (under the collapsing column, wet all the
    time) iisph > dfsph, iisph > ric 0.05, iisph > ric 0.2; right-wall probe (the impact,
    t >= 0.6 s), tolerance 1e-3: iisph > dfsph and iisph > ric 0.05;
  - the extrapolated wall: left-wall noise below the mirror wall's for iisph, ric 0.05 and
    ric 0.2, and iisph > ric 0.05, iisph > ric 0.2 there too. Not asserted, because measured
    otherwise: dfsph is not quieter on it at tol 3e-3 (5,776 against 5,237 Pa on the mirror wall;
    at 1e-3 5,270 against 6,511), and iisph > dfsph does not hold on it at tol 3e-3 (4,500
    against 5,776 Pa; at 1e-3 5,668 > 5,270). Both are printed.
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
        for wall in ("mirror", "extrapolate"):
            for label, sets in FORMS:
                r = sphrun.run_case(unisph, dam, work / ("dam_%s_%s_%g" % (wall, label.replace(" ", "_"), tol)),
                                    sets + ["solver.tolerance=%g" % tol, "solver.boundary_pressure=" + wall])
                c.that(r.ok and not r.reporting_problems(),
                       "dam break %s, %s wall, tol %g completes and reports consistently" % (label, wall, tol))
                left[wall, label] = r.pressure_noise("p_left_wall", 0.05)
                right[wall, label] = r.pressure_noise("p_right_wall", 0.05, 0.6)
            c.note("tol %g, %s wall, left-wall noise [Pa]: %s" % (tol, wall, ", ".join(
                "%s %.0f" % (label, left[wall, label]) for label, _ in FORMS)))
            c.note("tol %g, %s wall, right-wall noise [Pa]: %s" % (tol, wall, ", ".join(
                "%s %.0f" % (label, right[wall, label]) for label, _ in FORMS)))
        def iisph_louder(noise, wall, side, others):
            for other in others:
                c.that(noise[wall, "iisph"] > noise[wall, other], "tol %g, %s wall, %s wall: iisph noise %.0f Pa > %s %.0f Pa"
                       % (tol, wall, side, noise[wall, "iisph"], other, noise[wall, other]))

        iisph_louder(left, "mirror", "left", ("dfsph", "ric 0.05", "ric 0.2"))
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
