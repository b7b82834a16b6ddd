#!/usr/bin/python3
"""A tank at rest (cases/stability_resting_tank_2d.toml, docs/stability.md "A tank at rest"): water
0.25 m deep in a 0.5 m tank with the dam breaks' settings (water's viscosity, no gravity ramp,
hydrostatic start, dt_max 5e-3). Exactly at rest every velocity stays 0, so max|v| is what the
solver sets in motion by itself. Prints one row per run (method, wall model, h/dx, dx): exit
status, steps, rejected steps, max|v| over the run and at its end, both over sqrt(g H), and the
largest density error. Prints figures, asserts nothing (the tank is a known miss, see the doc).

usage: /usr/bin/python3 bench/resting_tank.py [--unisph PATH] [--work DIR] [--threads N]
           [--dx 0.02,0.01,0.005] [--methods iisph,dfsph,iisph-ric] [--walls mirror,extrapolate]
           [--h 1.0] [--end T]
"""
import argparse
import math
import sys
from pathlib import Path

import numpy as np

REPO = Path(__file__).resolve().parent.parent
sys.path.insert(0, str(REPO / "tests" / "stability"))
import sphrun  # noqa: E402

H = 0.25


def main():
    ap = argparse.ArgumentParser(description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter)
    ap.add_argument("--unisph")
    ap.add_argument("--work", default="out/resting_tank")
    ap.add_argument("--threads", type=int, default=1)
    ap.add_argument("--dx", default="0.02,0.01,0.005")
    ap.add_argument("--methods", default="iisph,dfsph,iisph-ric")
    ap.add_argument("--walls", default="mirror,extrapolate")
    ap.add_argument("--h", default="1.0", help="h/dx values (comma-separated)")
    ap.add_argument("--end", type=float, default=0.3)
    a = ap.parse_args()
    unisph = sphrun.unisph_binary(a.unisph)
    case = REPO / "cases" / "stability_resting_tank_2d.toml"
    scale = math.sqrt(sphrun.G * H)
    print("| method | wall model | h/dx | dx | status | steps | rejected | max|v| / sqrt(gH) | end max|v| / sqrt(gH) "
          "| max density error |")
    print("|---|---|---:|---:|---|---:|---:|---:|---:|---:|")
    for method in a.methods.split(","):
        for wall in a.walls.split(","):
            for h in a.h.split(","):
                for dx in a.dx.split(","):
                    out = Path(a.work) / f"{method}_{wall}_h{h}_dx{dx}"
                    sets = [f"solver.method={method}", f"solver.boundary_pressure={wall}",
                            f"particles.h_over_dx={h}", f"particles.spacing={dx}"]
                    run = sphrun.run_case(unisph, case, out, sets, end_time=a.end, threads=a.threads)
                    v = run.steps.get("max_speed", np.array([np.nan]))
                    s = run.summary
                    print(f"| {method} | {wall} | {h} | {dx} | {run.status} | {s.get('steps', 0)} "
                          f"| {s.get('rejected_steps', '-')} | {np.nanmax(v) / scale:.3g} | {v[-1] / scale:.3g} "
                          f"| {s.get('max_density_error', float('nan')):.3g} |", flush=True)


if __name__ == "__main__":
    main()
