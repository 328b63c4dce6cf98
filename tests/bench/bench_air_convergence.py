#!/usr/bin/python3
"""Convergence cost of the air field, measured in one run: the same mesh and rpm solved by
each variant of airflow.py from the same initial fields,

  before    SIMPLE, stopped by the residual targets or max_iter (probe_stop=0)
  after     SIMPLE with the probe-stop rule (the default: probe_stop=0.005)
  simplec   SIMPLEC (algorithm=simplec), stopped as `before`

For every mesh level x rpm it prints each variant's verdict, iterations and solver seconds,
their ratios to the first variant's, and how far its probe speeds lie from the first's
(largest relative difference over the probes, and over the fastest probe's speed). The
goal of the convergence-cost issue: the same probe values within 1 % in at most half the
iterations.

Usage: bench_air_convergence.py --out DIR [levels=coarse,medium] [rpms=5000,15000] [nprocs=2]
        [variants=before,after]
       bench_air_convergence.py --replay CASE [CASE ...]
The replay runs nothing: on finished air fields (their logs and probe files) it finds the
iteration at which the probe-stop rule would first have held, and how far every probe speed
was there from its value at the run's last iteration.
Writes DIR/<level>/mesh, DIR/<level>/<rpm>-<variant> (the cases) and DIR/convergence_cost.json;
an existing case with the same parameters is continued/reused by airflow.py.
"""
import argparse
import os
import subprocess
import sys

ROOT = os.path.dirname(os.path.dirname(os.path.dirname(os.path.abspath(__file__))))
PY = "/usr/bin/python3"
sys.path.insert(0, os.path.join(ROOT, "coupling", "python"))
# the stage scripts it runs import the drycoat package
import drycoat  # noqa: E402
from drycoat.fileio import read_json, write_json_atomic  # noqa: E402
os.environ["PYTHONPATH"] = drycoat.pythonpath()
VARIANTS = {"before": ["algorithm=simple", "probe_stop=0"], "after": ["algorithm=simple", "probe_stop=0.005"],
            "simplec": ["algorithm=simplec", "probe_stop=0"]}


def replay(cases, tol=0.005):
    """The probe-stop rule replayed on recorded runs."""
    import math
    from drycoat import airflow
    from drycoat import caserunner
    print("| case | iterations run | verdict | rule holds at | ratio | largest probe change after it, over the "
          "fastest / over its own |")
    print("|---|---|---|---|---|---|")
    for case in cases:
        v = read_json(os.path.join(case, "convergence.json"))
        res, _ = caserunner.parse_residuals(caserunner.read_logs(case, "simpleFoam"))
        _, U = caserunner.read_probes(case)
        S = [[math.sqrt(sum(c * c for c in u)) for u in row] for row in U]
        n = len(S)
        stop = next((i for i in range(airflow.STOP_WINDOW_MIN + 1, n + 1)
                     if airflow.probes_settled(S[:i], {f: r[:i] for f, r in res.items()}, tol)), None)
        if stop is None:
            print(f"| {case} | {n} | {v['status']} | never | – | – |")
            continue
        fin, here = S[-1], S[stop - 1]
        fast = max(fin)
        d_fast = max(abs(a - b) for a, b in zip(here, fin)) / fast
        d_own = max(abs(a - b) / b for a, b in zip(here, fin))
        print(f"| {case} | {n} | {v['status']} | {stop} | {stop / n:.2f} | "
              f"{100 * d_fast:.2f} % / {100 * d_own:.2f} % |")
    return 0


def main(argv=None):
    ap = argparse.ArgumentParser(description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter)
    ap.add_argument("--out")
    ap.add_argument("--replay", nargs="+", metavar="CASE")
    ap.add_argument("params", nargs="*")
    a = ap.parse_args(argv)
    if a.replay:
        return replay(a.replay)
    if not a.out:
        ap.error("--out DIR (or --replay CASE ...)")
    opt = {"levels": "coarse,medium", "rpms": "5000,15000", "nprocs": "2", "variants": "before,after"}
    for kv in a.params:
        k, _, v = kv.partition("=")
        if k not in opt:
            print(f"bench_air_convergence: unknown parameter {k}; parameters: {', '.join(opt)}", file=sys.stderr)
            return 2
        opt[k] = v
    variants = opt["variants"].split(",")
    bad = [v for v in variants if v not in VARIANTS]
    if bad:
        print(f"bench_air_convergence: variants={opt['variants']}: {bad} unknown; variants: {', '.join(VARIANTS)}",
              file=sys.stderr)
        return 2
    rows = []
    for level in opt["levels"].split(","):
        mesh = os.path.join(a.out, level, "mesh")
        if not os.path.exists(os.path.join(mesh, "geometry.json")):
            subprocess.run([PY, os.path.join(ROOT, "meshes/hybridizer.py"), "--out", mesh, f"mesh={level}"], check=True,
                           stdout=subprocess.DEVNULL)
        for rpm in opt["rpms"].split(","):
            res = {}
            for var in variants:
                case = os.path.join(a.out, level, f"{rpm}-{var}")
                r = subprocess.run([PY, os.path.join(ROOT, "openfoam-cases/airflow.py"), "--mesh", mesh, "--case", case,
                                    "--keep-not-converged", f"rpm={rpm}", f"nprocs={opt['nprocs']}"] + VARIANTS[var],
                                   capture_output=True, text=True)
                v = read_json(os.path.join(case, "convergence.json"))
                res[var] = v
                print(f"{level} {rpm} rpm {var}: {v['status']}, {v['iterations']} iterations, "
                      f"{v['solver_wall_s']:.0f} s (exit {r.returncode})", flush=True)
            base = res[variants[0]]
            for var in variants[1:]:
                v = res[var]
                sb, sv = base.get("probe_speeds", {}), v.get("probe_speeds", {})
                fast = max(sb.values()) if sb else float("nan")
                rel = max(abs(sv[k] - sb[k]) / abs(sb[k]) for k in sb) if sb and sv else float("nan")
                rel_fast = max(abs(sv[k] - sb[k]) for k in sb) / fast if sb and sv else float("nan")
                rows.append({"level": level, "rpm": float(rpm), "cells": base["cells"], "base": variants[0], "new": var,
                             "status": [base["status"], v["status"]],
                             "iterations": [base["iterations"], v["iterations"]],
                             "solver_wall_s": [base["solver_wall_s"], v["solver_wall_s"]],
                             "iteration_ratio": v["iterations"] / base["iterations"],
                             "wall_ratio": v["solver_wall_s"] / base["solver_wall_s"],
                             "probe_rel_diff_max": rel, "probe_diff_over_fastest": rel_fast,
                             "probes": {"base": sb, "new": sv}})
    os.makedirs(a.out, exist_ok=True)
    write_json_atomic(os.path.join(a.out, "convergence_cost.json"), rows, indent=1)
    print("\n| level (cells) | rpm | iterations before / after (ratio) | solver s before / after (ratio) | verdicts | "
          "probe speeds: largest relative difference / over the fastest |")
    print("|---|---|---|---|---|---|")
    for r in rows:
        print(f"| {r['level']} ({r['cells']}) | {r['rpm']:g} | {r['iterations'][0]} / {r['iterations'][1]} "
              f"({r['iteration_ratio']:.2f}) | {r['solver_wall_s'][0]:.0f} / {r['solver_wall_s'][1]:.0f} "
              f"({r['wall_ratio']:.2f}) | {r['status'][0]} / {r['status'][1]} | "
              f"{100 * r['probe_rel_diff_max']:.2f} % / "
              f"{100 * r['probe_diff_over_fastest']:.2f} % |")
    return 0


if __name__ == "__main__":
    sys.exit(main())
