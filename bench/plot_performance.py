#!/usr/bin/python3
"""Charts for docs/performance.md from the CSVs bench/scaling.py writes (Debian matplotlib:
run with /usr/bin/python3).

    bench/plot_performance.py [--docs docs]

  perf_size.csv      -> perf_size.png       wall ms per step and ns / particle / iteration vs particles
  perf_precision.csv -> perf_precision.png  float vs double: ms per step and mean density error
  perf_size.csv      -> perf_phases.png     share of the step per phase at each size
Missing CSVs are skipped.
"""
import argparse, csv, os

import matplotlib

matplotlib.use("Agg")
import matplotlib.pyplot as plt

here = os.path.dirname(os.path.abspath(__file__))
ap = argparse.ArgumentParser()
ap.add_argument("--docs", default=os.path.join(os.path.dirname(here), "docs"))
a = ap.parse_args()


def read(name):
    p = os.path.join(a.docs, name)
    if not os.path.exists(p):
        print("skip", p)
        return None
    with open(p) as f:
        return list(csv.DictReader(f))


PHASES = ["neighbors", "density", "non_pressure", "solve_density", "solve_divergence", "integrate", "output"]

rows = read("perf_size.csv")
if rows:
    fig, ax = plt.subplots(1, 2, figsize=(10, 4))
    for m, mk in (("dfsph", "o-"), ("iisph", "s--")):
        r = sorted((x for x in rows if x["method"] == m), key=lambda x: int(x["fluid"]))
        if not r:
            continue
        n = [int(x["fluid"]) for x in r]
        ax[0].loglog(n, [float(x["ms_per_step"]) for x in r], mk, label=m)
        ax[1].semilogx(n, [float(x["ns_per_particle_iter"]) for x in r], mk, label=m)
    n0 = [int(x["fluid"]) for x in rows]
    if n0:
        lo, hi = min(n0), max(n0)
        ref = [float(x["ms_per_step"]) for x in rows if int(x["fluid"]) == lo][0]
        ax[0].loglog([lo, hi], [ref, ref * hi / lo], ":", color="grey", label="linear")
    ax[0].set_xlabel("fluid particles")
    ax[0].set_ylabel("wall ms per step")
    ax[0].set_title("3D dam break, %s thread(s), %s, first 0.02 s" % (rows[0]["threads"], rows[0]["scalar"]))
    ax[1].set_xlabel("fluid particles")
    ax[1].set_ylabel("ns per particle per solver iteration")
    ax[1].set_ylim(bottom=0)
    for x in ax:
        x.grid(True, which="both", alpha=0.3)
        x.legend()
    fig.tight_layout()
    fig.savefig(os.path.join(a.docs, "perf_size.png"), dpi=110)
    print("wrote perf_size.png")

    fig, ax = plt.subplots(figsize=(10, 4))
    r = sorted(rows, key=lambda x: (x["method"], int(x["fluid"])))
    labels = ["%s\n%dk" % (x["method"], round(int(x["fluid"]) / 1e3)) for x in r]
    bottom = [0.0] * len(r)
    for ph in PHASES:
        key = "t_" + ph
        vals = [100 * float(x.get(key) or 0) / max(1e-12, sum(float(x.get("t_" + q) or 0) for q in PHASES)) for x in r]
        ax.bar(range(len(r)), vals, bottom=bottom, label=ph)
        bottom = [b + v for b, v in zip(bottom, vals)]
    ax.set_xticks(range(len(r)), labels, fontsize=8)
    ax.set_ylabel("% of step time")
    ax.set_title("time per phase (summary.json phase_times_s)")
    ax.legend(fontsize=8, loc="upper left", bbox_to_anchor=(1, 1))
    fig.tight_layout()
    fig.savefig(os.path.join(a.docs, "perf_phases.png"), dpi=110)
    print("wrote perf_phases.png")

rows = read("perf_precision.csv")
if rows:
    fig, ax = plt.subplots(1, 2, figsize=(9, 3.6))
    methods = sorted({x["method"] for x in rows})
    w = 0.38
    for k, sc in enumerate(("float", "double")):
        r = [next((x for x in rows if x["method"] == m and x["scalar"] == sc), None) for m in methods]
        xs = [i + (k - 0.5) * w for i in range(len(methods))]
        ax[0].bar(xs, [float(x["ms_per_step"]) if x else 0 for x in r], w, label=sc)
        ax[1].bar(xs, [100 * float(x["mean_density_error"]) if x else 0 for x in r], w, label=sc)
    for x, t in zip(ax, ("wall ms per step", "mean density error %")):
        x.set_xticks(range(len(methods)), methods)
        x.set_ylabel(t)
        x.set_ylim(0, 1.3 * x.get_ylim()[1])
        x.legend(loc="upper center", ncol=2)
        x.grid(True, axis="y", alpha=0.3)
    fig.suptitle("float vs double, 3D dam break %s particles, %s thread(s)" % (rows[0]["fluid"], rows[0]["threads"]))
    fig.tight_layout()
    fig.savefig(os.path.join(a.docs, "perf_precision.png"), dpi=110)
    print("wrote perf_precision.png")
