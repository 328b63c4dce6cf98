#!/usr/bin/python3
"""Error against run time of the mixture cases: the comparison figures of mixture_study.py
at one particle fraction on the reference castellated mesh and time-step limit, on a coarser
mesh, and at half the Courant limit, with each run's steps and solver seconds.

Figures: |mean U| in the blade region, at the chamber centre and in the pipe; the pressure
range and its value over rho_m U_tip^2; the outer-wall pressure; the speed changes from
the air alone (on the reference and on the coarse mesh, each against its own air alone).
A variant's error is its relative departure from the reference: an estimate of the
discretisation error that the reference carries (mesh, time step), against its price.

Usage: mixture_error.py --out DIR --air CASE --ref CASE --coarse-air CASE --coarse CASE --half-co CASE
Writes DIR/error.md, DIR/error.csv, DIR/error.json.
"""
import argparse
import csv
import os
import sys

import mixture_study  # noqa: E402
from drycoat.fileio import atomic_open, run_stage, write_json_atomic, write_text_atomic

FIGURES = (("speed_blade", "blade-region |U| (m/s)"), ("speed_centre", "chamber-centre |U| (m/s)"),
           ("speed_pipe", "pipe |U| (m/s)"), ("p_range", "pressure range (Pa)"),
           ("p_range_norm", "pressure range / ρ_m U_tip²"), ("p_outer_wall", "outer-wall pressure (Pa)"))
CHANGES = (("speed_blade", "Δ blade |U| from the air alone"), ("speed_centre", "Δ centre |U| from the air alone"),
           ("speed_pipe", "Δ pipe |U| from the air alone"))


def main(argv=None):
    ap = argparse.ArgumentParser(description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter)
    ap.add_argument("--out", required=True)
    for k in ("air", "ref", "coarse-air", "coarse", "half-co"):
        ap.add_argument("--" + k, required=True)
    a = ap.parse_args(argv)
    runs = {}
    for k, path in (("air", a.air), ("ref", a.ref), ("coarse_air", a.coarse_air), ("coarse", a.coarse),
                    ("half_co", a.half_co)):
        c = mixture_study.load(path)
        if c["res"]["status"] not in ("steady", "not-steady"):
            print(f"mixture_error: {path}: {c['res']['status']} ({c['res'].get('reason')})", file=sys.stderr)
            return 3
        runs[k] = mixture_study.summarise(c) | {"max_co": c["rec"]["mixture"]["max_co"],
                                                "cells_per_radius": c["rec"]["castellated"]["cells_per_radius"]}
    ref, air = runs["ref"], runs["air"]
    changes = {"ref": {k: mixture_study.change(ref[k], air[k]) for k, _ in CHANGES},
               "coarse": {k: mixture_study.change(runs["coarse"][k], runs["coarse_air"][k]) for k, _ in CHANGES}}
    rows = []
    for k, label in FIGURES:
        rows.append({"figure": label, "reference": ref[k], "coarse": runs["coarse"][k], "half_co": runs["half_co"][k],
                     "err_coarse": mixture_study.change(runs["coarse"][k], ref[k]),
                     "err_half_co": mixture_study.change(runs["half_co"][k], ref[k])})
    for k, label in CHANGES:
        half = mixture_study.change(runs["half_co"][k], air[k])     # the air alone at the reference step
        rows.append({"figure": label, "reference": changes["ref"][k], "coarse": changes["coarse"][k], "half_co": half,
                     "err_coarse": changes["coarse"][k] - changes["ref"][k], "err_half_co": half - changes["ref"][k],
                     "absolute": True})
    os.makedirs(a.out, exist_ok=True)
    with atomic_open(os.path.join(a.out, "error.csv"), newline="") as f:
        w = csv.writer(f)
        w.writerow(["figure", "reference", "coarse", "half_co", "err_coarse", "err_half_co"])
        for r in rows:
            w.writerow([r[k] for k in ("figure", "reference", "coarse", "half_co", "err_coarse", "err_half_co")])

    def cost(r):
        return f"{r['cells']} cells, max_co {r['max_co']:g}: {r['steps']} steps, {r['solver_wall_s']:.0f} s"
    lines = [f"# Mixture error against run time, particle fraction {ref['alpha']:g}", "",
             f"- reference: {cost(ref)} (cells_per_radius {ref['cells_per_radius']})",
             f"- coarse mesh: {cost(runs['coarse'])} (cells_per_radius {runs['coarse']['cells_per_radius']}; its air "
             f"alone {runs['coarse_air']['steps']} steps, {runs['coarse_air']['solver_wall_s']:.0f} s)",
             f"- half max_co: {cost(runs['half_co'])}", "",
             "Solver seconds are the fraction's run after the shared spin-up (the coarse mesh has its own "
             "spin-up).", "",
             "| figure | reference | coarse mesh | error | half max_co | error |", "|---|---|---|---|---|---|"]
    for r in rows:
        if r.get("absolute"):
            lines.append(f"| {r['figure']} | {100 * r['reference']:+.2f} % | {100 * r['coarse']:+.2f} % | "
                         f"{100 * r['err_coarse']:+.2f} points | {100 * r['half_co']:+.2f} % | "
                         f"{100 * r['err_half_co']:+.2f} points |")
        else:
            lines.append(f"| {r['figure']} | {r['reference']:.4g} | {r['coarse']:.4g} | {100 * r['err_coarse']:+.1f} % "
                         f"| {r['half_co']:.4g} | {100 * r['err_half_co']:+.1f} % |")
    lines.append("")
    write_text_atomic(os.path.join(a.out, "error.md"), "\n".join(lines) + "\n")
    write_json_atomic(os.path.join(a.out, "error.json"), {"rows": rows, "runs": runs}, indent=1)
    print("\n".join(lines))
    return 0


if __name__ == "__main__":
    sys.exit(run_stage(main))
