#!/usr/bin/python3
"""Speed against accuracy of unisph (docs/speed_accuracy.md): method x tolerance x resolution
on the 2D dam break (cases/stability_dam_break_2d.toml) and its 3D slab
(cases/stability_dam_break_3d.toml), both the Koshizuka & Oka (1996) geometry (a = 1 m, H = 2 m).

usage: /usr/bin/python3 bench/study_speed_accuracy.py [--unisph PATH] [--work DIR]
           [--csv FILE] [--png-dir DIR] [--scenes 2d,3d] [--quick] [--plot-only]

Cost: wall seconds of the whole run (summary.json wall_time_s, one thread, outputs thinned to the
first and last frame) per simulated second. Accuracy:
  - surge-front error: mean of |Z_sim - Z_exp| / Z_exp over the experimental points with
    0 < T <= 3 (Z = x_front / a, T = t sqrt(2 g / a); no time shift);
  - mean density error: summary.json mean_density_error (mean over steps of
    mean_i max(rho_i / rho0 - 1, 0));
  - wall-pressure noise: standard deviation of a wall probe's pressure minus its 0.05 s centred
    moving average, divided by rho0 g H = 19620 Pa; the left-wall probe (under the column, wet
    the whole run) and the right-wall probe (impact, t >= 0.6 s).
max_iterations is raised to 500 so that the tight tolerances are reached rather than cut off;
non-converged steps are still counted. Timings depend on the machine and its load: the CSV
records the load average at the start of each run. Writes the CSV and PNG charts (Debian's
matplotlib) to docs/ by default.
"""
import argparse
import csv
import math
import os
import platform
import sys
import time
from pathlib import Path

import numpy as np

REPO = Path(__file__).resolve().parent.parent
sys.path.insert(0, str(REPO / "tests" / "stability"))
import sphrun  # noqa: E402

METHODS = [("iisph", "iisph", None), ("dfsph", "dfsph", None),
           ("iisph-ric 0.05", "iisph-ric", 0.05), ("iisph-ric 0.2", "iisph-ric", 0.2)]
SCENES = {
    "2d": dict(case="cases/stability_dam_break_2d.toml", end=1.0,
               dx=[0.05, 0.025, 0.02, 0.0125], tol=[1e-2, 3e-3, 1e-3, 3e-4, 1e-4]),
    "3d": dict(case="cases/stability_dam_break_3d.toml", end=1.0,
               dx=[0.1, 0.0625, 0.05], tol=[1e-2, 1e-3, 1e-4]),
}
QUICK = {"2d": dict(dx=[0.05, 0.025], tol=[1e-2, 1e-3, 1e-4]), "3d": dict(dx=[0.1], tol=[1e-2, 1e-3])}
RHO_G_H = 1000.0 * 9.81 * 2.0
REFERENCE = Path("/work/shared/data/dam_break_front_koshizuka_oka_1996.csv")
COLUMNS = ["scene", "method", "alpha", "tolerance", "dx", "particles", "exit_code", "steps", "sim_time",
           "wall_time_s", "cost", "iterations_per_step", "not_converged", "dt_min", "front_error", "front_error_max",
           "front_error_shifted", "front_shift_T",
           "mean_density_error", "noise_left", "noise_right", "load_average", "failure"]


def reference_path():
    for p in (REPO / "tests" / "stability" / "data" / REFERENCE.name, REFERENCE):
        if p.exists():
            return p
    raise SystemExit("experimental data not found: %s" % REFERENCE)


def front_errors(run, T_ref, Z_ref):
    """(mean, max) relative surge-front error over the points 0 < T <= 3 without a time shift,
    and the mean error with the best delay of the simulation in [0, 0.2] in T (validation.md
    accepts up to 0.2 for the experiment's gate-opening lag), with that delay."""
    nan = float("nan")
    mean = sphrun.surge_front_error(run, T_ref, Z_ref)
    if mean != mean:
        return nan, nan, nan, nan
    t, x = run.probe("front")
    T = t * math.sqrt(2 * sphrun.G / 1.0)
    sel = (T_ref > 0) & (T_ref <= 3.0)
    rel = lambda shift: np.abs(np.interp(T_ref[sel] - shift, T, x) - Z_ref[sel]) / Z_ref[sel]
    best = min(((float(np.mean(rel(sh))), sh) for sh in np.arange(0.0, 0.2001, 0.005)))
    return mean, float(np.max(rel(0.0))), best[0], float(best[1])


def run_all(args):
    unisph = sphrun.unisph_binary(args.unisph)
    T_ref, Z_ref = sphrun.read_reference(reference_path())
    todo = []
    for scene in args.scenes:
        spec = dict(SCENES[scene])
        if args.quick:
            spec.update(QUICK[scene])
        for dx in spec["dx"]:
            for label, method, alpha in METHODS:
                for tol in spec["tol"]:
                    todo.append((scene, spec, dx, label, method, alpha, tol))
    rows = []
    t0 = time.time()
    for k, (scene, spec, dx, label, method, alpha, tol) in enumerate(todo):
        sets = ["solver.method=" + method, "solver.tolerance=%g" % tol, "particles.spacing=%g" % dx,
                "solver.max_iterations=500"]
        if alpha is not None:
            sets.append("solver.alpha=%g" % alpha)
        load = os.getloadavg()[0]
        out = Path(args.work) / ("%s_%03d" % (scene, k))
        r = sphrun.run_case(unisph, REPO / spec["case"], out, sets, end_time=spec["end"])
        m = r.metrics()
        nan = float("nan")
        fe, fmax, fshift, shift = front_errors(r, T_ref, Z_ref) if r.ok else (nan, nan, nan, nan)
        dt = r.steps.get("dt", np.array([]))
        row = dict(scene=scene, method=label, alpha="" if alpha is None else alpha, tolerance=tol, dx=dx,
                   particles=r.summary.get("particles", {}).get("fluid", 0), exit_code=r.exit_code,
                   steps=m["steps"], sim_time=m["sim_time"], wall_time_s=m["wall_time_s"], cost=m["cost"],
                   iterations_per_step=m["iterations_per_step"], not_converged=m["not_converged"],
                   front_error=fe, front_error_max=fmax, front_error_shifted=fshift, front_shift_T=shift,
                   dt_min=float(dt.min()) if len(dt) else nan, mean_density_error=m["mean_density_error"],
                   noise_left=r.pressure_noise("p_left_wall", 0.05) / RHO_G_H,
                   noise_right=r.pressure_noise("p_right_wall", 0.05, 0.6) / RHO_G_H,
                   load_average=load, failure=m["failure"])
        rows.append(row)
        print("[%3d/%d %6.0fs] %s dx=%-7g %-15s tol=%.0e: rc=%d cost=%.2f s/s it=%.1f front=%.2f%% rho=%.3f%% "
              "noise L/R=%.2f/%.2f%% %s" % (k + 1, len(todo), time.time() - t0, scene, dx, label, tol, r.exit_code,
                                              row["cost"], row["iterations_per_step"], 100 * fe,
                                              100 * row["mean_density_error"], 100 * row["noise_left"],
                                              100 * row["noise_right"], row["failure"][:50]), flush=True)
        sphrun.shutil.rmtree(out, ignore_errors=True)
    return rows


def write_csv(rows, path):
    path = Path(path)
    path.parent.mkdir(parents=True, exist_ok=True)
    with open(path, "w", newline="") as f:
        f.write("# bench/study_speed_accuracy.py on %s (%s, %d cores), one thread per run; "
                "cost = wall s per simulated s; noise in units of rho0 g H\n"
                % (platform.node() or "?", platform.machine(), os.cpu_count() or 0))
        w = csv.writer(f)
        w.writerow(COLUMNS)
        for r in rows:
            w.writerow(["" if (isinstance(r[c], float) and math.isnan(r[c])) else
                        ("%.6g" % r[c] if isinstance(r[c], float) else r[c]) for c in COLUMNS])


def read_csv(path):
    with open(path, newline="") as f:
        lines = [ln for ln in f if not ln.startswith("#")]
    rows = list(csv.DictReader(lines))
    for r in rows:
        for c in COLUMNS:
            if c in ("scene", "method", "failure"):
                continue
            r[c] = float(r[c]) if r.get(c, "") != "" else float("nan")
    return rows


# ---- charts ---------------------------------------------------------------------------------

COLORS = {"iisph": "tab:red", "dfsph": "tab:blue", "iisph-ric 0.05": "tab:green", "iisph-ric 0.2": "tab:olive"}
MARKERS = ["o", "s", "^", "D", "v", "P"]


MAIN_PANELS = [
    ("front_error_shifted", "surge-front error vs experiment (lower is better)\n"
     "mean |Z - Z_exp| / Z_exp over T <= 3, best delay <= 0.2 in T", False),
    ("mean_density_error", "mean density error (lower is better)\n"
     "mean over steps of mean_i max(rho_i/rho0 - 1, 0)", True),
    ("noise_left", "wall-pressure noise, left-wall probe (lower is better)\n"
     "std(p - 0.05 s moving average) / (rho0 g H)", True)]
DETAIL_PANELS = [
    ("front_error", "surge-front error vs experiment, no time shift\n"
     "mean |Z - Z_exp| / Z_exp over T <= 3", False),
    ("noise_right", "wall-pressure noise, right-wall probe (impact, t >= 0.6 s)\n"
     "std(p - 0.05 s moving average) / (rho0 g H)", True),
    ("iterations_per_step", "pressure iterations per step\n(DFSPH: density + divergence)", True)]


def chart(rows, scene, path, title, panels=MAIN_PANELS):
    import matplotlib
    matplotlib.use("Agg")
    import matplotlib.pyplot as plt

    sel = [r for r in rows if r["scene"] == scene and r["exit_code"] == 0]
    if not sel:
        return False
    dxs = sorted({r["dx"] for r in sel}, reverse=True)
    fig, axes = plt.subplots(1, 3, figsize=(16, 5.2))
    for ax, (key, label, logy) in zip(axes, panels):
        for method, color in COLORS.items():
            for k, dx in enumerate(dxs):
                pts = sorted([r for r in sel if r["method"] == method and r["dx"] == dx], key=lambda r: -r["tolerance"])
                pts = [r for r in pts if r[key] == r[key]]
                if not pts:
                    continue
                x = [r["cost"] for r in pts]
                y = [r[key] for r in pts]
                ax.plot(x, y, "-", color=color, alpha=0.35, lw=1)
                sizes = [18 + 14 * (-math.log10(r["tolerance"]) - 2) for r in pts]
                ax.scatter(x, y, s=sizes, color=color, marker=MARKERS[k % len(MARKERS)], edgecolor="k", lw=0.4,
                           zorder=3)
        ax.set_xscale("log")
        if logy:
            ax.set_yscale("log")
            ax.yaxis.set_major_locator(matplotlib.ticker.LogLocator(subs=(1.0, 2.0, 5.0)))
        if key != "iterations_per_step":
            ax.yaxis.set_major_formatter(matplotlib.ticker.FuncFormatter(lambda v, _: "%g %%" % float("%.3g" % (100 * v))))
        else:
            ax.yaxis.set_major_formatter(matplotlib.ticker.ScalarFormatter())
        ax.yaxis.set_minor_formatter(matplotlib.ticker.NullFormatter())
        ax.set_xlabel("cost: wall seconds per simulated second (1 thread)")
        ax.set_title(label, fontsize=10)
        ax.grid(True, which="both", alpha=0.3)
    handles = [matplotlib.lines.Line2D([], [], color=c, marker="o", ls="-", label=m) for m, c in COLORS.items()]
    handles += [matplotlib.lines.Line2D([], [], color="gray", marker=MARKERS[k % len(MARKERS)], ls="",
                                        label="dx = %g m (%d particles)" % (dx, int(next(r["particles"] for r in sel if r["dx"] == dx))))
                for k, dx in enumerate(dxs)]
    handles.append(matplotlib.lines.Line2D([], [], color="gray", ls="", marker="o", markersize=3,
                                           label="small marker: loose tolerance; large: tight"))
    fig.legend(handles=handles, loc="lower center", ncol=5, fontsize=9, frameon=False)
    fig.suptitle(title, fontsize=12)
    fig.tight_layout(rect=(0, 0.1, 1, 0.95))
    fig.savefig(path, dpi=110)
    plt.close(fig)
    print("wrote", path)
    return True


def summary_table(rows):
    out = []
    for scene in ("2d", "3d"):
        sel = [r for r in rows if r["scene"] == scene]
        if not sel:
            continue
        out.append("\n%s: method, dx, tol -> cost [s/s], it/step, front error, density error, noise L, noise R, n.c." % scene)
        for r in sel:
            out.append("  %-15s dx=%-7g tol=%-7g %s cost=%7.2f it=%6.1f front=%6.2f%% rho=%7.3f%% noiseL=%6.2f%% "
                       "noiseR=%6.2f%% nc=%d" % (r["method"], r["dx"], r["tolerance"],
                                                 "ok  " if r["exit_code"] == 0 else "FAIL", r["cost"],
                                                 r["iterations_per_step"], 100 * r["front_error"],
                                                 100 * r["mean_density_error"], 100 * r["noise_left"],
                                                 100 * r["noise_right"], r["not_converged"]))
    return "\n".join(out)


def main():
    ap = argparse.ArgumentParser(description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter)
    ap.add_argument("--unisph", help="the CLI (default: $UNISPH, else build/release/bin/unisph)")
    ap.add_argument("--work", default=str(REPO / "build" / "study_speed_accuracy"))
    ap.add_argument("--csv", default=str(REPO / "docs" / "speed_accuracy.csv"))
    ap.add_argument("--png-dir", default=str(REPO / "docs"))
    ap.add_argument("--scenes", default="2d,3d")
    ap.add_argument("--quick", action="store_true", help="a few coarse runs (minutes)")
    ap.add_argument("--plot-only", action="store_true", help="charts from an existing CSV")
    args = ap.parse_args()
    args.scenes = [s for s in args.scenes.split(",") if s]
    if not args.plot_only:
        rows = run_all(args)
        write_csv(rows, args.csv)
        print("wrote", args.csv)
    rows = read_csv(args.csv)
    png = Path(args.png_dir)
    png.mkdir(parents=True, exist_ok=True)
    chart(rows, "2d", png / "speed_accuracy.png",
          "2D dam break (a = 1 m, H = 2 m): accuracy against cost — method x tolerance x resolution")
    chart(rows, "2d", png / "speed_accuracy_detail.png",
          "2D dam break: unshifted front error, impact-wall noise and iterations against cost", DETAIL_PANELS)
    chart(rows, "3d", png / "speed_accuracy_3d.png",
          "3D dam-break slab (1 m x 2 m x 0.5 m): accuracy against cost — method x tolerance x resolution")
    print(summary_table(rows))


if __name__ == "__main__":
    main()
