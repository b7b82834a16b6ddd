#!/usr/bin/python3
"""Performance sweeps through the unisph CLI (docs/performance.md). Each point runs
`unisph run CASE --set ... --end-time T --threads N -q` REPEATS times back to back, keeps the
run with the smallest solver_wall_time_s (best of N: the machine is shared) and writes one CSV
row with its summary.json figures and the load average read just before the point.

    bench/scaling.py size      [--spacings 0.045,0.03,...] [--threads 2] [--end 0.02]
    bench/scaling.py threads   [--spacing 0.025] [--end 0.05]        (1 and 2 threads)
    bench/scaling.py precision [--end 0.5]                           (float and double)
    common: [--case cases/peer_dambreak3d.toml] [--methods dfsph,iisph] [--repeats 3]
            [--cli build/native/bin/unisph] [--csv docs/perf_<mode>.csv] [--set KEY=VALUE]...

Prints figures, never fails on timing. Columns: per-phase seconds (phase_times_s), ms per step,
ns per particle per solver iteration (solve time / (fluid particles x total iterations)),
bytes per fluid particle (memory_bytes / fluid particles), mean density error.
"""
import argparse, csv, json, os, subprocess, sys

here = os.path.dirname(os.path.abspath(__file__))
root = os.path.dirname(here)

ap = argparse.ArgumentParser()
ap.add_argument("mode", choices=["size", "threads", "precision"])
ap.add_argument("--case", default=os.path.join(root, "cases", "peer_dambreak3d.toml"))
ap.add_argument("--cli", default=os.path.join(root, "build", "native", "bin", "unisph"))
ap.add_argument("--methods", default="dfsph,iisph")
ap.add_argument("--repeats", type=int, default=3)
ap.add_argument("--spacings", default="0.045,0.03,0.02,0.015,0.012,0.0095")
ap.add_argument("--spacing", type=float, default=None)
ap.add_argument("--threads", default=None)
ap.add_argument("--end", type=float, default=None)
ap.add_argument("--csv", default=None)
ap.add_argument("--out", default=os.path.join(root, "out", "perf_scaling"))
ap.add_argument("--set", action="append", default=[])
a = ap.parse_args()


def loadavg():
    with open("/proc/loadavg") as f:
        return float(f.read().split()[0])


def run_point(label, method, sets, threads, end):
    best = None
    load = loadavg()
    for r in range(a.repeats):
        out = os.path.join(a.out, f"{a.mode}_{label}_{method}_{r}")
        cmd = [a.cli, "run", a.case, "-o", out, "--set", f"solver.method={method}", "--end-time", str(end),
               "--threads", str(threads), "-q"]
        for s in sets + a.set:
            cmd += ["--set", s]
        print("+", " ".join(cmd), flush=True)
        if subprocess.run(cmd).returncode != 0:
            print("  run failed", flush=True)
            continue
        s = json.load(open(os.path.join(out, "summary.json")))
        if best is None or s["solver_wall_time_s"] < best["solver_wall_time_s"]:
            best = s
    if best is None:
        return None
    n = best["particles"]["fluid"]
    ph = best["phase_times_s"]
    solve_t = sum(x["time_s"] for x in best["solves"])
    iters = sum(x["total_iterations"] for x in best["solves"])
    row = {"label": label, "method": method, "scalar": best["scalar"], "threads": threads, "fluid": n,
           "boundary": best["particles"]["boundary"], "steps": best["steps"], "sim_time": best["sim_time"],
           "solver_wall_s": best["solver_wall_time_s"], "ms_per_step": 1e3 * best["solver_wall_time_s"] / best["steps"],
           "wall_per_sim": best["solver_wall_time_s"] / best["sim_time"],
           "it_density": best["solves"][0]["mean_iterations"],
           "it_divergence": best["solves"][1]["mean_iterations"] if len(best["solves"]) > 1 else "",
           "ns_per_particle_iter": 1e9 * solve_t / (n * iters) if iters else "",
           "bytes_per_particle": best["memory_bytes"] / n, "mean_density_error": best["mean_density_error"],
           "load1": load, "repeats": a.repeats}
    for k, v in ph.items():
        row["t_" + k] = v
    print("  {label} {method} threads={threads}: {fluid} fluid, {ms_per_step:.2f} ms/step, "
          "{ns_per_particle_iter} ns/particle/iter, err {mean_density_error:.3e}, load {load1}".format(**row), flush=True)
    return row


rows = []
methods = a.methods.split(",")
if a.mode == "size":
    threads = int(a.threads or 2)
    end = a.end or 0.02
    for sp in [float(x) for x in a.spacings.split(",")]:
        for m in methods:
            r = run_point(f"dx{sp}", m, [f"particles.spacing={sp}"], threads, end)
            if r: rows.append(r)
elif a.mode == "threads":
    end = a.end or 0.05
    sets = [f"particles.spacing={a.spacing}"] if a.spacing else []
    for m in methods:
        for t in [int(x) for x in (a.threads or "1,2").split(",")]:
            r = run_point(f"t{t}", m, sets, t, end)
            if r: rows.append(r)
else:
    threads = int(a.threads or 2)
    end = a.end or 0.5
    sets = [f"particles.spacing={a.spacing}"] if a.spacing else []
    for m in methods:
        for sc in ["float", "double"]:
            r = run_point(sc, m, sets + [f"scalar={sc}"], threads, end)
            if r: rows.append(r)

path = a.csv or os.path.join(root, "docs", f"perf_{a.mode}.csv")
if rows:
    keys = []
    for r in rows:
        keys += [k for k in r if k not in keys]
    with open(path, "w", newline="") as f:
        w = csv.DictWriter(f, fieldnames=keys)
        w.writeheader()
        w.writerows(rows)
    print("wrote", path)
