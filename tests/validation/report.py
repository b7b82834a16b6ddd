#!/usr/bin/env python3
"""Writes the table of a validation run into docs/validation.md.

  report.py --results DIR --doc docs/validation.md --marker full [--title TEXT]

DIR holds <name>.<method>/result.json files written by the checks (--json). The table goes
between the lines '<!-- validation:<marker>:begin -->' and '<!-- validation:<marker>:end -->'
of the document (appended at the end when the markers are missing). One row per gate and
method: the measured value, the gate of the specification, PASS/MISS, and the run's wall time.
"""
import argparse
import datetime
import json
import platform
import re
import subprocess
from pathlib import Path

ORDER = ["hydrostatic_2d", "hydrostatic_3d", "dam_break_2d", "dam_break_onset_2d", "taylor_green_2d", "taylor_green_stokes",
         "poiseuille_2d", "lid_driven_cavity_2d", "elliptic_drop_2d", "lobovsky_2d", "lobovsky_3d"]
METHODS = ["iisph", "dfsph", "iisph-ric"]


def fmt(v):
    if isinstance(v, bool):
        return "yes" if v else "no"
    if isinstance(v, (int, float)):
        if v == 0:
            return "0"
        a = abs(v)
        return f"{v:.3g}" if 1e-3 <= a < 1e4 else f"{v:.2e}"
    return str(v)


def git_rev(root):
    try:
        rev = subprocess.run(["git", "-C", str(root), "rev-parse", "--short", "HEAD"], capture_output=True,
                             text=True).stdout.strip()
        dirty = subprocess.run(["git", "-C", str(root), "status", "--porcelain"], capture_output=True,
                               text=True).stdout.strip()
        return rev + ("+uncommitted changes" if dirty else "")
    except OSError:
        return "unknown"


def table(results, title):
    runs = {}
    for p in sorted(results.glob("*/result.json")):
        r = json.loads(p.read_text())
        name = p.parent.name.rsplit(".", 1)[0]
        runs[(name, r["method"])] = r
    names = sorted({n for n, _ in runs}, key=lambda n: (ORDER.index(n) if n in ORDER else 99, n))
    lines = [title, ""]
    lines.append("| case | method | particles | run [s] | measured | value | gate | result |")
    lines.append("|---|---|---:|---:|---|---:|---:|---|")
    misses = []
    for n in names:
        for m in METHODS:
            r = runs.get((n, m))
            if r is None:
                continue
            info = r.get("info", {})
            wall = r.get("run_wall_s")
            first = True
            if not r["gates"]:
                lines.append(f"| {n} | {m} | | | run failed (exit {info.get('unisph_exit')}) | | | FAIL |")
            for g in r["gates"]:
                res = "PASS" if g["spec_pass"] else "**MISS**"
                if not g["spec_pass"]:
                    misses.append(f"{n} / {m}: {g['label']} = {fmt(g['value'])} (gate {g['op']} {fmt(g['spec'])})")
                lines.append("| {} | {} | {} | {} | {} | {} | {} {} | {} |".format(
                    n if first else "", m if first else "", info.get("particles", "") if first else "",
                    f"{wall:.1f}" if (first and wall is not None) else "", g["label"].replace("|", "\\|"),
                    fmt(g["value"]), g["op"].replace("<", "&lt;").replace(">", "&gt;"), fmt(g["spec"]), res))
                first = False
    lines.append("")
    return "\n".join(lines), misses


def main():
    ap = argparse.ArgumentParser()
    ap.add_argument("--results", required=True)
    ap.add_argument("--doc", required=True)
    ap.add_argument("--marker", default="full")
    ap.add_argument("--title", default="")
    ap.add_argument("--note", default="")
    a = ap.parse_args()
    root = Path(a.doc).resolve().parent.parent
    stamp = datetime.datetime.now(datetime.timezone.utc).strftime("%Y-%m-%d %H:%M UTC")
    title = a.title or f"Run of {stamp}, commit {git_rev(root)}, {platform.system()} {platform.machine()}."
    body, misses = table(Path(a.results), title + (" " + a.note if a.note else ""))
    n_gates = body.count("| PASS |") + body.count("| **MISS** |")
    body += f"\n{len(misses)} of {n_gates} specification gates missed in this run.\n"
    doc = Path(a.doc)
    text = doc.read_text() if doc.exists() else ""
    begin, end = f"<!-- validation:{a.marker}:begin -->", f"<!-- validation:{a.marker}:end -->"
    block = f"{begin}\n{body}\n{end}"
    if begin in text and end in text:
        text = re.sub(re.escape(begin) + ".*?" + re.escape(end), lambda _: block, text, flags=re.S)
    else:
        text = text.rstrip("\n") + "\n\n" + block + "\n"
    doc.write_text(text)
    print(f"wrote the '{a.marker}' table ({len(misses)} gates missed) into {doc}")


if __name__ == "__main__":
    main()
