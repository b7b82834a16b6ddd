"""Shared plumbing of the validation checks (tests/validation/check_*.py).

A check runs `unisph run` on a case of cases/ for one formulation, reads what the run wrote
(probes.csv, steps.csv, summary.json, the VTK frames) and compares it with its reference. It
prints every measured number next to its gate and exits 1 when an asserted gate is missed.

Two kinds of gate (see docs/validation.md):
  - the gate of the specification (/work/shared/docs/validation.md, copied into
    docs/validation.md): PASS or MISS is always printed;
  - where the method genuinely misses the specification on the CI variant, the check asserts
    the *measured level* instead (a regression bound), with a comment in the check giving the
    specification gate and the number measured when the bound was set. With --strict (used by
    scripts/validate-full.sh) every specification gate is asserted.
Nothing here knows a result: every number is computed from the run's files.
"""
import argparse
import csv
import json
import math
import os
import subprocess
import sys
import time
import tomllib
from pathlib import Path

import numpy as np

sys.path.insert(0, str(Path(__file__).resolve().parent))
import vtp  # noqa: E402

HERE = Path(__file__).resolve().parent
DATA = HERE / "data"
METHODS = ("iisph", "dfsph", "iisph-ric")


def parse_args(description, extra=None):
    ap = argparse.ArgumentParser(description=description)
    ap.add_argument("--unisph", required=True, help="the unisph executable")
    ap.add_argument("--case", required=True, help="case file (cases/*.toml)")
    ap.add_argument("--method", required=True, choices=METHODS)
    ap.add_argument("--out", required=True, help="output directory of the run")
    ap.add_argument("--set", action="append", default=[], metavar="KEY=VALUE",
                    help="extra --set override passed to unisph (repeatable)")
    ap.add_argument("--threads", type=int, default=None,
                    help="OpenMP threads of the run (default: unisph's own default)")
    ap.add_argument("--level", choices=("ci", "full"), default="ci",
                    help="which measured-level bounds apply (ci) or none (full)")
    ap.add_argument("--strict", action="store_true",
                    help="assert every specification gate (no measured-level bounds)")
    ap.add_argument("--json", default=None, help="write the measurements to this file")
    ap.add_argument("--reuse", action="store_true",
                    help="do not run; check the files already in --out (for debugging)")
    if extra:
        extra(ap)
    args = ap.parse_args()
    if args.level == "full":
        args.strict = True
    return args


class Check:
    """Collects gates; prints them; finish() writes JSON and returns the exit code."""

    def __init__(self, name, args):
        self.name = name
        self.args = args
        self.rows = []
        self.info = {}
        self.out = Path(args.out)
        self.run_wall = None

    # ---- running ----------------------------------------------------------------------
    def run(self, *sets):
        """Runs unisph on the case with the method and overrides; returns the output dir."""
        a = self.args
        cmd = [a.unisph, "run", a.case, "-o", str(self.out), "-q", "--set", f"solver.method={a.method}"]
        for s in list(sets) + a.set:
            cmd += ["--set", s]
        if a.threads:
            cmd += ["--threads", str(a.threads)]
        print("run:", " ".join(cmd), flush=True)
        if a.reuse:
            print("(--reuse: not run)")
        else:
            t0 = time.monotonic()
            try:
                proc = subprocess.run(cmd, stdout=subprocess.PIPE, stderr=subprocess.STDOUT, text=True)
            except OSError as e:
                print(f"FAIL: cannot run {a.unisph}: {e}")
                self.info["unisph_exit"] = None
                self.finish(force_fail=True)
            self.run_wall = time.monotonic() - t0
            if proc.stdout.strip():
                print(proc.stdout.rstrip())
            if proc.returncode != 0:
                print(f"FAIL: unisph exited with {proc.returncode}")
                log = self.out / "log.txt"
                if log.exists():
                    print("last lines of log.txt:\n" + "".join(log.read_text().splitlines(True)[-10:]))
                self.info["unisph_exit"] = proc.returncode
                self.finish(force_fail=True)
        self.summary = json.loads((self.out / "summary.json").read_text())
        self.case = tomllib.loads((self.out / "case.resolved.toml").read_text())
        s = self.summary
        iters = ", ".join(f"{v['name']} {v['mean_iterations']:.1f} (not converged {v['not_converged']})"
                          for v in s["solves"])
        print(f"run: {s['particles']['fluid']} fluid particles, {s['steps']} steps to t = {s['sim_time']:.6g} s, "
              f"wall {s['wall_time_s']:.2f} s, {s['threads']} thread(s); mean iterations: {iters}; "
              f"warnings {s['warnings']}")
        if s["status"] != "completed":
            self.gate_bool("run completed", False, note=s["message"])
        self.info.update(particles=s["particles"]["fluid"], steps=s["steps"], sim_time=s["sim_time"],
                         wall_time_s=s["wall_time_s"], warnings=s["warnings"],
                         mean_iterations={v["name"]: v["mean_iterations"] for v in s["solves"]},
                         not_converged={v["name"]: v["not_converged"] for v in s["solves"]})
        return self.out

    # ---- reading ----------------------------------------------------------------------
    def frames(self):
        """[(t, Path)] of the VTK frames of the run."""
        return vtp.read_pvd(self.out / "frames.pvd")

    def frame(self, path):
        return vtp.read_vtp(path)

    def probes(self):
        return read_table(self.out / "probes.csv")

    def steps(self):
        return read_table(self.out / "steps.csv")

    @property
    def dim(self):
        return int(self.case["dimension"])

    @property
    def dx(self):
        return float(self.case["particles"]["spacing"])

    @property
    def h(self):
        p = self.case["particles"]
        return float(p["h_over_dx"]) * float(p["spacing"])

    @property
    def kernel(self):
        return self.case["particles"]["kernel"]

    @property
    def rho0(self):
        return float(self.case["fluid"]["rest_density"])

    # ---- gates ------------------------------------------------------------------------
    def gate(self, label, value, op, spec, bound=None, note="", fmt=".4g"):
        """value `op` spec is the specification gate ('<', '<=', '>', '>='). bound, when given
        and not --strict, is the asserted measured level (same op); else spec is asserted."""
        ok_spec = _cmp(value, op, spec)
        use_bound = bound is not None and not self.args.strict
        asserted = bound if use_bound else spec
        ok = _cmp(value, op, asserted)
        line = f"[{'ok' if ok else 'FAILED'}] {label} = {value:{fmt}}; gate {op} {spec:{fmt}}: {'PASS' if ok_spec else 'MISS'}"
        if use_bound:
            line += f"; asserted {op} {bound:{fmt}} (measured level, spec missed)" if not ok_spec else \
                    f"; asserted {op} {bound:{fmt}}"
        if note:
            line += f"  [{note}]"
        print(line, flush=True)
        self.rows.append(dict(label=label, value=_num(value), op=op, spec=spec, spec_pass=bool(ok_spec),
                              asserted=asserted, asserted_pass=bool(ok), note=note))
        return ok_spec

    def gate_bool(self, label, ok, note=""):
        print(f"[{'ok' if ok else 'FAILED'}] {label}: {'PASS' if ok else 'MISS'}" + (f"  [{note}]" if note else ""))
        self.rows.append(dict(label=label, value=bool(ok), op="==", spec=True, spec_pass=bool(ok),
                              asserted=True, asserted_pass=bool(ok), note=note))
        return ok

    def measure(self, label, value, fmt=".4g", note=""):
        """A reported number without a gate."""
        print(f"[info] {label} = {value:{fmt}}" + (f"  [{note}]" if note else ""), flush=True)
        self.info[label] = _num(value)

    def finish(self, force_fail=False):
        failed = force_fail or any(not r["asserted_pass"] for r in self.rows)
        missed = [r["label"] for r in self.rows if not r["spec_pass"]]
        if self.args.json:
            Path(self.args.json).parent.mkdir(parents=True, exist_ok=True)
            Path(self.args.json).write_text(json.dumps(dict(
                check=self.name, case=self.args.case, method=self.args.method, level=self.args.level,
                strict=self.args.strict, run_wall_s=self.run_wall, info=self.info, gates=self.rows,
                failed=failed), indent=1, default=_num))
        rt = f"{self.run_wall:.1f} s" if self.run_wall is not None else "n/a"
        print(f"{self.name} [{self.args.method}]: {len(self.rows)} gates, spec missed: "
              f"{', '.join(missed) if missed else 'none'}; run {rt}; {'FAILED' if failed else 'passed'}")
        sys.exit(1 if failed else 0)


def _cmp(v, op, ref):
    if v is None or (isinstance(v, float) and math.isnan(v)):
        return False
    return {"<": v < ref, "<=": v <= ref, ">": v > ref, ">=": v >= ref}[op]


def _num(v):
    if isinstance(v, (np.floating, np.integer)):
        return v.item()
    if isinstance(v, np.ndarray):
        return v.tolist()
    return v


# ---- files ---------------------------------------------------------------------------------
def read_table(path):
    """A CSV (lines starting with '#' are comments) as {column: numpy array}; non-numeric
    columns stay lists of strings."""
    with open(path, newline="") as f:
        rows = list(csv.DictReader(line for line in f if not line.startswith("#")))
    out = {}
    for k in rows[0].keys() if rows else []:
        vals = [r[k] for r in rows]
        try:
            out[k] = np.array([float(v) for v in vals])
        except ValueError:
            out[k] = vals
    return out


def data_file(name):
    return DATA / name


# ---- SPH interpolation (same definition as the CLI's probes, apps/unisph/probes.hpp) --------
def kernel_w(kind, dim, r, h):
    q = r / h
    if kind == "cubic_spline":
        sigma = 10.0 / (7.0 * math.pi * h * h) if dim == 2 else 1.0 / (math.pi * h ** 3)
        return sigma * np.where(q < 1, 1 - 1.5 * q * q + 0.75 * q ** 3, np.where(q < 2, 0.25 * (2 - q) ** 3, 0.0))
    if kind == "wendland_c2":
        sigma = 7.0 / (4.0 * math.pi * h * h) if dim == 2 else 21.0 / (16.0 * math.pi * h ** 3)
        t = np.clip(1 - q / 2, 0, None)
        return sigma * t ** 4 * (2 * q + 1)
    raise ValueError(kind)


def shepard(points, frame, field, kind, h, period=None):
    """Shepard-normalised SPH interpolation of frame[field] at points (k x dim):
    sum_j V_j q_j W / sum_j V_j W, V_j = 1 / rho_j (equal masses). period: per-axis period
    (None or 0 = not periodic) for the minimum image."""
    dim = points.shape[1]
    x = frame["points"][:, :dim]
    v = 1.0 / frame["density"]
    q = frame[field]
    out = []
    for p in points:
        d = x - p
        if period is not None:
            for a, L in enumerate(period):
                if L:
                    d[:, a] -= L * np.round(d[:, a] / L)
        w = v * kernel_w(kind, dim, np.linalg.norm(d, axis=1), h)
        s = w.sum()
        out.append((w[:, None] * (q if q.ndim > 1 else q[:, None])).sum(0) / s if s > 0 else np.zeros(
            q.shape[1] if q.ndim > 1 else 1))
    out = np.array(out)
    return out if q.ndim > 1 else out[:, 0]


def polygon_hull_area(p):
    """Area of the convex hull of 2D points (Andrew's monotone chain)."""
    pts = sorted(set(map(tuple, np.round(p[:, :2], 12))))
    if len(pts) < 3:
        return 0.0

    def cross(o, a, b):
        return (a[0] - o[0]) * (b[1] - o[1]) - (a[1] - o[1]) * (b[0] - o[0])

    lower, upper = [], []
    for pt in pts:
        while len(lower) >= 2 and cross(lower[-2], lower[-1], pt) <= 0:
            lower.pop()
        lower.append(pt)
    for pt in reversed(pts):
        while len(upper) >= 2 and cross(upper[-2], upper[-1], pt) <= 0:
            upper.pop()
        upper.append(pt)
    hull = np.array(lower[:-1] + upper[:-1])
    x, y = hull[:, 0], hull[:, 1]
    return 0.5 * abs(np.dot(x, np.roll(y, 1)) - np.dot(y, np.roll(x, 1)))


def line_fit(x, y):
    """Least-squares y = c0 + c1 x; returns (c0, c1, R^2)."""
    A = np.vstack([np.ones_like(x), x]).T
    (c0, c1), *_ = np.linalg.lstsq(A, y, rcond=None)
    r2 = 1 - ((y - c0 - c1 * x) ** 2).sum() / ((y - y.mean()) ** 2).sum()
    return c0, c1, r2


def env_threads():
    v = os.environ.get("OMP_NUM_THREADS")
    return int(v) if v and v.isdigit() else None
