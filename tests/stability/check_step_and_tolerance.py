"""stability.step_and_tolerance: iteration counts grow with the time step, and the tolerance
is met or its miss is reported (method.md §2 "Convergence"; validation.md, "Known failure modes").

2D dam break (cases/stability_dam_break_2d.toml, dx = 0.05, to 1.2 s). Asserted:
  - time step: with time.cfl = lambda and time.dt_max = lambda dx / (4 m/s), lambda in
    {0.2, 0.4, 0.8}, the mean iterations per step of iisph, dfsph and iisph-ric (alpha 0.2) grow
    strictly with lambda;
  - tolerance in {1e-2, 1e-3, 1e-4} for iisph and dfsph: the mean density error falls and the
    iterations per step rise as the tolerance falls; the mean density error is at most
    1.5 x tolerance, or the run reports non-converged steps;
  - every run completes, reports itself consistently, and its last frame has no particle past the
    first layer of wall samples (more than dx/2 outside the tank).
usage: check_step_and_tolerance.py UNISPH WORK_DIR
"""
import sys

import sphrun

DX = 0.05
FORMS = {"iisph": ["solver.method=iisph"], "dfsph": ["solver.method=dfsph"],
         "ric 0.2": ["solver.method=iisph-ric", "solver.alpha=0.2"]}


def main():
    unisph, work = sphrun.check_args(sys.argv)
    c = sphrun.Check("stability.step_and_tolerance")
    dam = sphrun.REPO / "cases" / "stability_dam_break_2d.toml"

    def run(name, sets):
        r = sphrun.run_case(unisph, dam, work / name.replace(" ", "_"), sets)
        problems = r.reporting_problems()
        c.that(r.ok, "%s completes (exit %d)" % (name, r.exit_code))
        c.that(not problems, "%s reports itself consistently%s" % (name, (": " + "; ".join(problems)) if problems else ""))
        c.that(r.leaked() == 0, "%s: no particle past the wall samples in the last frame (%d)" % (name, r.leaked()))
        return r

    for label, sets in FORMS.items():
        its = []
        for lam in (0.2, 0.4, 0.8):
            r = run("%s lambda %g" % (label, lam), sets + ["time.cfl=%g" % lam, "time.dt_max=%g" % (lam * DX / 4.0)])
            m = r.metrics()
            its.append(m["iterations_per_step"])
            c.note("%s, lambda %g: %d steps, %.2f iterations per step, %d non-converged"
                   % (label, lam, m["steps"], m["iterations_per_step"], m["not_converged"]))
        c.that(its[0] < its[1] < its[2], "%s: iterations per step grow with the time step: %s"
               % (label, " < ".join("%.2f" % v for v in its)))

    for label in ("iisph", "dfsph"):
        errs, its = [], []
        for tol in (1e-2, 1e-3, 1e-4):
            r = run("%s tol %g" % (label, tol), FORMS[label] + ["solver.tolerance=%g" % tol])
            m = r.metrics()
            errs.append(m["mean_density_error"])
            its.append(m["iterations_per_step"])
            c.note("%s, tol %g: mean density error %.4f %%, %.2f iterations per step, %d non-converged"
                   % (label, tol, 100 * m["mean_density_error"], m["iterations_per_step"], m["not_converged"]))
            c.that(m["mean_density_error"] <= 1.5 * tol or m["not_converged"] > 0,
                   "%s, tol %g: mean density error %.4f %% <= 1.5 tol, or the miss is reported (%d non-converged)"
                   % (label, tol, 100 * m["mean_density_error"], m["not_converged"]))
        c.that(errs[0] > errs[1] > errs[2], "%s: the density error falls with the tolerance: %s"
               % (label, " > ".join("%.4f %%" % (100 * e) for e in errs)))
        c.that(its[0] < its[1] < its[2], "%s: the iterations rise as the tolerance falls: %s"
               % (label, " < ".join("%.2f" % v for v in its)))
    c.finish()


if __name__ == "__main__":
    main()
