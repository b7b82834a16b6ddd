#!/usr/bin/python3
"""Stability study of unisph (docs/stability.md): formulation x (omega, time step, tolerance)
on the 2D dam break and a settling column, one factor at a time around the defaults
(omega 0.5, CFL 0.4, tolerance 1e-3).

usage: /usr/bin/python3 bench/study_stability.py [--unisph PATH] [--dx DX] [--work DIR]
           [--csv FILE] [--scenes dam_break,column] [--sweeps formulation,omega,dt,tolerance]
           [--update-doc docs/stability.md [--marker NAME]] [--from-csv]

Every run: `unisph run` with --threads 1 (one simulation at a time). Recorded per run (CSV):
blow-up (exit code 1, the CLI's message), particles past a wall (last frame), non-converged
steps and "did not converge" warnings, iterations per step, volume drift (mean density error
at the end; column: change of the water height), wall-pressure noise (standard deviation of a
probe signal minus its 0.05 s centred moving average), and whether the run reports itself
consistently (sphrun.Run.reporting_problems). Prints markdown tables; --update-doc replaces the
part of the document between <!-- MARKER:begin --> and <!-- MARKER:end --> (MARKER: --marker,
default stability-tables). --from-csv only prints (and writes) the tables of an existing CSV.

Time step sweep: lambda in {0.2, ..., 1.0} sets time.cfl = lambda and time.dt_max =
lambda dx / (4 m/s), so that the whole run's step scales with lambda (with dt_max fixed the CFL
factor would only act above 4 m/s, and never in the resting column).
"""
import argparse
import csv
import math
import sys
import time
from pathlib import Path

import numpy as np

REPO = Path(__file__).resolve().parent.parent
sys.path.insert(0, str(REPO / "tests" / "stability"))
import sphrun  # noqa: E402

FORMULATIONS = [("iisph", "iisph", None), ("dfsph", "dfsph", None)] + [
    ("ric %g" % a, "iisph-ric", a) for a in (0.0, 0.01, 0.05, 0.2, 1.0)]
OMEGAS = [0.3, 0.5, 0.7, 0.9, 1.0]
LAMBDAS = [0.2, 0.4, 0.6, 0.8, 1.0]
TOLERANCES = [1e-2, 3e-3, 1e-3, 3e-4, 1e-4]
DEFAULT = {"omega": 0.5, "lambda": 0.4, "tolerance": 1e-3}
V_REF = 4.0  # m/s: dt_max = lambda dx / V_REF (5e-3 s at lambda 0.4, dx 0.05)

SCENES = {
    # name: case file, noise probes {column: (probe, t0, t1)}, settle time for the column height
    "dam_break": ("cases/stability_dam_break_2d.toml",
                  {"noise_left_Pa": ("p_left_wall", None, None),
                   "noise_right_Pa": ("p_right_wall", 0.6, None)}),
    "column": ("cases/stability_column_2d.toml",
               {"noise_floor_Pa": ("p_floor", 1.5, None)}),
}
COLUMN_H0 = 2.0


def overrides(method, alpha, omega, lam, tol, dx):
    s = ["solver.method=" + method, "solver.omega=%g" % omega, "solver.tolerance=%g" % tol,
         "time.cfl=%g" % lam, "time.dt_max=%g" % (lam * dx / V_REF), "particles.spacing=%g" % dx]
    if alpha is not None:
        s.append("solver.alpha=%g" % alpha)
    return s


def measure(run, scene):
    m = run.metrics()
    for col, (probe, t0, t1) in SCENES[scene][1].items():
        m[col] = run.pressure_noise(probe, 0.05, t0, t1)
    if scene == "column" and "h_center" in run.probes:
        t, h = run.probe("h_center")
        late = t >= t[-1] - 0.5
        m["height_change"] = float(np.mean(h[late]) / COLUMN_H0 - 1) if run.ok else float("nan")
    else:
        m["height_change"] = float("nan")
    return m


def plan(scenes, sweeps):
    """(scene, sweep, formulation label, method, alpha, omega, lambda, tol) without repeats."""
    seen = set()
    out = []
    for scene in scenes:
        for label, method, alpha in FORMULATIONS:
            points = []
            if "formulation" in sweeps:
                points.append(("formulation", DEFAULT["omega"], DEFAULT["lambda"], DEFAULT["tolerance"]))
            if "omega" in sweeps:
                points += [("omega", w, DEFAULT["lambda"], DEFAULT["tolerance"]) for w in OMEGAS]
            if "dt" in sweeps:
                points += [("dt", DEFAULT["omega"], lam, DEFAULT["tolerance"]) for lam in LAMBDAS]
            if "tolerance" in sweeps:
                points += [("tolerance", DEFAULT["omega"], DEFAULT["lambda"], tol) for tol in TOLERANCES]
            for sweep, w, lam, tol in points:
                key = (scene, label, w, lam, tol)
                if key in seen:
                    continue
                seen.add(key)
                out.append((scene, sweep, label, method, alpha, w, lam, tol))
    return out


COLUMNS = ["scene", "sweep", "formulation", "method", "alpha", "omega", "cfl", "dt_max", "tolerance", "dx",
           "exit_code", "status", "steps", "sim_time", "iterations_per_step", "density_mean_it",
           "divergence_mean_it", "blended_mean_it", "max_it", "not_converged", "warnings",
           "mean_density_error", "density_error_end", "height_change", "noise_left_Pa", "noise_right_Pa",
           "noise_floor_Pa", "penetrated", "leaked", "reporting_problems", "wall_time_s", "failure"]


def fmt(v):
    if isinstance(v, float):
        return "" if math.isnan(v) else "%.6g" % v
    return str(v)


def run_all(args):
    unisph = sphrun.unisph_binary(args.unisph)
    rows = []
    todo = plan(args.scenes, args.sweeps)
    t_start = time.time()
    for k, (scene, sweep, label, method, alpha, w, lam, tol) in enumerate(todo):
        case = REPO / SCENES[scene][0]
        out = Path(args.work) / ("%s_%03d" % (scene, k))
        run = sphrun.run_case(unisph, case, out, overrides(method, alpha, w, lam, tol, args.dx))
        m = measure(run, scene)
        max_it = max([v["max_iterations"] for v in run.solves()] or [0])
        row = dict(scene=scene, sweep=sweep, formulation=label, method=method,
                   alpha="" if alpha is None else alpha, omega=w, cfl=lam, dt_max=lam * args.dx / V_REF,
                   tolerance=tol, dx=args.dx, max_it=max_it)
        for c in COLUMNS:
            if c not in row:
                row[c] = m.get(c, float("nan"))
        rows.append(row)
        print("[%3d/%d %5.0fs] %-9s %-11s %-8s w=%.1f lam=%.1f tol=%.0e: rc=%d it=%.1f nc=%d err=%.3f%% %s" % (
            k + 1, len(todo), time.time() - t_start, scene, sweep, label, w, lam, tol, run.exit_code,
            m["iterations_per_step"], m["not_converged"], 100 * m["mean_density_error"], m["failure"][:60]),
            flush=True)
        if not args.keep:
            sphrun.shutil.rmtree(out, ignore_errors=True)
    return rows


def write_csv(rows, path):
    path = Path(path)
    path.parent.mkdir(parents=True, exist_ok=True)
    with open(path, "w", newline="") as f:
        w = csv.writer(f)
        w.writerow(COLUMNS)
        for r in rows:
            w.writerow([fmt(r[c]) for c in COLUMNS])


def read_csv(path):
    with open(path, newline="") as f:
        rows = list(csv.DictReader(f))
    for r in rows:
        for c in COLUMNS:
            if c in ("scene", "sweep", "formulation", "method", "status", "failure"):
                continue
            v = r.get(c, "")
            r[c] = float(v) if v not in ("", None) else float("nan")
    return rows


# ---- markdown -----------------------------------------------------------------------------

def pct(v, digits=2):
    return "—" if v != v else "%.*f %%" % (digits, 100 * v)


def blew_up(r):
    return int(r["exit_code"]) != 0


def cell_failed(r):
    s = "**blow-up** at %.2f s" % r["sim_time"]
    if r["not_converged"] > 0:
        s += " (after %d n.c.)" % r["not_converged"]
    return s


def table_defaults(rows, scene):
    sel = [r for r in rows if r["scene"] == scene and r["omega"] == DEFAULT["omega"]
           and r["cfl"] == DEFAULT["lambda"] and r["tolerance"] == DEFAULT["tolerance"]]
    if not sel:
        return ""
    if scene == "dam_break":
        head = ["formulation", "outcome", "steps", "iterations / step", "non-converged steps",
                "mean density error", "density error at the end", "noise, left wall", "noise, right wall",
                "past a wall (last frame)"]
    else:
        head = ["formulation", "outcome", "steps", "iterations / step", "non-converged steps",
                "mean density error", "density error at the end", "height change", "noise, floor",
                "past a wall (last frame)"]
    lines = ["| " + " | ".join(head) + " |", "|" + "---|" * len(head)]
    for r in sel:
        outcome = cell_failed(r) if blew_up(r) else "completed"
        its = "%.2f" % r["iterations_per_step"]
        if r["method"] == "dfsph" and r["density_mean_it"] == r["density_mean_it"]:
            its += " (%.2f + %.2f)" % (r["density_mean_it"], r["divergence_mean_it"])
        cells = [r["formulation"], outcome, "%d" % r["steps"], its, "%d" % r["not_converged"],
                 pct(r["mean_density_error"], 3), pct(r["density_error_end"], 3)]
        if scene == "dam_break":
            cells += ["%.0f Pa" % r["noise_left_Pa"] if r["noise_left_Pa"] == r["noise_left_Pa"] else "—",
                      "%.0f Pa" % r["noise_right_Pa"] if r["noise_right_Pa"] == r["noise_right_Pa"] else "—"]
        else:
            cells += [pct(r["height_change"], 2),
                      "%.0f Pa" % r["noise_floor_Pa"] if r["noise_floor_Pa"] == r["noise_floor_Pa"] else "—"]
        cells.append("%d" % r["leaked"] if (r["leaked"] >= 0 and not blew_up(r)) else "—")
        lines.append("| " + " | ".join(cells) + " |")
    return "\n".join(lines)


def table_sweep(rows, scene, sweep, key, values, label, cell):
    sel = {(r["formulation"], r[key]): r for r in rows if r["scene"] == scene and
           (r["sweep"] == sweep or (r["omega"] == DEFAULT["omega"] and r["cfl"] == DEFAULT["lambda"]
                                    and r["tolerance"] == DEFAULT["tolerance"]))}
    forms = [f for f, _, _ in FORMULATIONS if any((f, v) in sel for v in values)]
    if not forms:
        return ""
    head = ["formulation"] + [label % v for v in values]
    lines = ["| " + " | ".join(head) + " |", "|" + "---|" * len(head)]
    for f in forms:
        cells = [f]
        for v in values:
            r = sel.get((f, v))
            cells.append("" if r is None else (cell_failed(r) if blew_up(r) else cell(r)))
        lines.append("| " + " | ".join(cells) + " |")
    return "\n".join(lines)


def it_nc(r):
    s = "%.1f it" % r["iterations_per_step"]
    if r["not_converged"] > 0:
        s += ", **%d n.c.**" % r["not_converged"]
    return s


def tol_cell(scene):
    def cell(r):
        noise = r["noise_left_Pa"] if scene == "dam_break" else r["noise_floor_Pa"]
        s = "%.1f it, %s, %.0f Pa" % (r["iterations_per_step"], pct(r["mean_density_error"], 3), noise)
        if r["not_converged"] > 0:
            s += ", **%d n.c.**" % r["not_converged"]
        return s
    return cell


def markdown(rows):
    parts = []
    titles = {"dam_break": "2D dam break (cases/stability_dam_break_2d.toml)",
              "column": "Settling column (cases/stability_column_2d.toml)"}
    dx = rows[0]["dx"] if rows else float("nan")
    parts.append("Generated by `bench/study_stability.py` (dx = %g m, one thread per run). "
                 "n.c. = steps whose solve stopped at max_iterations (100) without reaching the tolerance; "
                 "**blow-up** = exit code 1 (a particle left the grid or a value became non-finite), with the "
                 "simulated time reached; noise = standard deviation of the probe pressure minus its 0.05 s "
                 "moving average." % dx)
    for scene in ("dam_break", "column"):
        if not any(r["scene"] == scene for r in rows):
            continue
        parts.append("#### %s: formulations at the defaults (omega 0.5, CFL 0.4, tolerance 1e-3)" % titles[scene])
        parts.append(table_defaults(rows, scene))
        t = table_sweep(rows, scene, "omega", "omega", OMEGAS, "omega = %g", it_nc)
        if t:
            parts.append("#### %s: relaxation factor omega (iterations per step, non-converged steps)" % titles[scene])
            parts.append(t)
        t = table_sweep(rows, scene, "dt", "cfl", LAMBDAS, "CFL %g", it_nc)
        if t:
            parts.append("#### %s: time step, CFL = lambda and dt_max = lambda dx / (4 m/s)" % titles[scene])
            parts.append(t)
        t = table_sweep(rows, scene, "tolerance", "tolerance", TOLERANCES, "tol %g", tol_cell(scene))
        if t:
            what = "left-wall" if scene == "dam_break" else "floor"
            parts.append("#### %s: tolerance (iterations per step, mean density error, %s noise)" % (titles[scene], what))
            parts.append(t)
    problems = [r for r in rows if r["reporting_problems"] > 0]
    parts.append("Runs that misreport themselves (flags, counts and warnings disagree, or a failure "
                 "without a message): %d of %d." % (len(problems), len(rows)))
    return "\n\n".join(parts) + "\n"


def update_doc(path, text, marker="stability-tables"):
    path = Path(path)
    doc = path.read_text()
    begin, end = "<!-- %s:begin -->" % marker, "<!-- %s:end -->" % marker
    if begin not in doc or end not in doc:
        raise SystemExit("%s has no %s ... %s section" % (path, begin, end))
    head, rest = doc.split(begin, 1)
    _, tail = rest.split(end, 1)
    path.write_text(head + begin + "\n" + text + end + tail)


def main():
    ap = argparse.ArgumentParser(description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter)
    ap.add_argument("--unisph", help="the CLI (default: $UNISPH, else build/release/bin/unisph)")
    ap.add_argument("--dx", type=float, default=0.05, help="particle spacing [m] (default 0.05)")
    ap.add_argument("--work", default=str(REPO / "build" / "study_stability"), help="run directories")
    ap.add_argument("--csv", default=str(REPO / "docs" / "stability.csv"))
    ap.add_argument("--scenes", default="dam_break,column")
    ap.add_argument("--sweeps", default="formulation,omega,dt,tolerance")
    ap.add_argument("--from-csv", action="store_true", help="only print the tables of an existing CSV")
    ap.add_argument("--update-doc", help="write the tables into this markdown file (between the markers)")
    ap.add_argument("--marker", default="stability-tables",
                    help="--update-doc replaces the text between <!-- MARKER:begin --> and <!-- MARKER:end -->")
    ap.add_argument("--keep", action="store_true", help="keep the run directories")
    args = ap.parse_args()
    args.scenes = [s for s in args.scenes.split(",") if s]
    args.sweeps = [s for s in args.sweeps.split(",") if s]
    for s in args.scenes:
        if s not in SCENES:
            raise SystemExit("unknown scene %r; valid: %s" % (s, ", ".join(SCENES)))
    if args.from_csv:
        rows = read_csv(args.csv)
    else:
        rows = run_all(args)
        write_csv(rows, args.csv)
        rows = read_csv(args.csv)
        print("wrote", args.csv)
    text = markdown(rows)
    print(text)
    if args.update_doc:
        update_doc(args.update_doc, text, args.marker)
        print("updated", args.update_doc)


if __name__ == "__main__":
    main()
