"""stability.end_step: a short last step (the run loop shortens the last step so that it lands
on time.end) must not kick the fluid.

Density invariance corrects the accumulated density error within one step, so its pressure grows
like (rho0 - rho) / dt^2 and the velocity change like (rho0 - rho) / dt: a step far shorter than
the CFL step turns a 0.1 % density error into a velocity kick. The check runs the 2D dam break
(cases/stability_dam_break_2d.toml, dx = 0.05) to 0.45 s, then reruns it to the time of one of
its steps plus 1e-5 s (runs are deterministic, so the rerun repeats those steps and adds one of
1e-5 s), for iisph, dfsph and iisph-ric (alpha 0.2). Asserted for the rerun:
  - the run completes and reports consistently (when the run loop does not shorten the last
    step, dt >= 1e-4 s, there is no short step and the kick checks are skipped with a note);
  - the fluid is not kicked: max speed after the last step <= 1.1 x the max speed before it
    + g dt (steps.csv max_speed);
  - the wall pressure is not kicked: the last left-wall probe sample is at most 2 x the largest
    |p| of the earlier samples.
usage: check_end_step.py UNISPH WORK_DIR
"""
import sys

import numpy as np

import sphrun

FORMS = [("iisph", ["solver.method=iisph"]), ("dfsph", ["solver.method=dfsph"]),
         ("ric 0.2", ["solver.method=iisph-ric", "solver.alpha=0.2"])]


def main():
    unisph, work = sphrun.check_args(sys.argv)
    c = sphrun.Check("stability.end_step")
    dam = sphrun.REPO / "cases" / "stability_dam_break_2d.toml"
    for label, sets in FORMS:
        name = label.replace(" ", "_")
        a = sphrun.run_case(unisph, dam, work / (name + "_ref"), sets, end_time=0.45)
        if not c.that(a.ok and len(a.steps.get("t", [])) > 10, "%s: reference run to 0.45 s completes" % label):
            continue
        t_k = float(a.steps["t"][-10])  # a step well inside the run, ~10 steps before its end
        b = sphrun.run_case(unisph, dam, work / (name + "_short"), sets, end_time=t_k + 1e-5)
        c.that(b.ok and not b.reporting_problems(), "%s: run to t_k + 1e-5 s = %.10g s completes and reports consistently"
               % (label, t_k + 1e-5))
        dt = b.steps.get("dt", np.array([]))
        if not (len(dt) >= 2 and dt[-1] < 1e-4):
            c.note("%s: the run loop did not shorten the last step (dt = %.3g s): no short step to check"
                   % (label, dt[-1] if len(dt) else float("nan")))
            continue
        c.note("%s: the last step is the short one (dt = %.3g s)" % (label, dt[-1]))
        v = b.steps["max_speed"]
        c.that(v[-1] <= 1.1 * v[-2] + sphrun.G * dt[-1],
               "%s: no velocity kick in the short last step: max speed %.4g m/s after it, %.4g m/s before"
               % (label, v[-1], v[-2]))
        t, p = b.probe("p_left_wall")
        before = float(np.max(np.abs(p[:-1])))
        c.that(abs(p[-1]) <= 2 * before, "%s: no pressure kick: last left-wall sample %.4g Pa, largest before %.4g Pa"
               % (label, p[-1], before))
    c.finish()


if __name__ == "__main__":
    main()
