#!/usr/bin/python3
"""Grid convergence of the air field: Richardson extrapolation and the grid convergence
index (GCI), and the error of each mesh against its run time.

Procedure of Celik et al., "Procedure for estimation and reporting of uncertainty due
to discretization in CFD applications", J. Fluids Eng. 130 (2008) 078001 (Roache's GCI
with safety factor 1.25), for three meshes with representative cell sizes
h = (V / N)^(1/3), h1 < h2 < h3 (1 = fine):

  r21 = h2/h1, r32 = h3/h2, e21 = phi2 - phi1, e32 = phi3 - phi2, s = sign(e32/e21)
  p = |ln|e32/e21| + q(p)| / ln r21,   q(p) = ln((r21^p - s) / (r32^p - s))   (fixed point)
  phi_ext = (r21^p phi1 - phi2) / (r21^p - 1)
  e_a21 = |(phi1 - phi2)/phi1|,  GCI_fine = 1.25 e_a21 / (r21^p - 1)

s < 0 means oscillatory convergence (reported; p is then unreliable).
Usage: grid_convergence.py --out DIR CASE_COARSE CASE_MEDIUM CASE_FINE
"""
import argparse
import csv
import math
import os
import sys

import pitot  # noqa: E402
from drycoat.fileio import atomic_open, read_json, run_stage, save_figure


def apparent_order(h, phi, max_iter=200):
    """h, phi ordered fine -> coarse (h[0] < h[1] < h[2]). Returns dict of GCI results."""
    h1, h2, h3 = h
    f1, f2, f3 = phi
    r21, r32 = h2 / h1, h3 / h2
    e21, e32 = f2 - f1, f3 - f2
    out = {"r21": r21, "r32": r32, "e21": e21, "e32": e32}
    if e21 == 0 or e32 == 0:
        out.update(p=float("nan"), phi_ext=f1, gci_fine=0.0, oscillatory=False, converged_order=False)
        return out
    s = math.copysign(1.0, e32 / e21)
    p = 2.0
    for _ in range(max_iter):
        q = math.log(abs((r21 ** p - s) / (r32 ** p - s))) if (r21 ** p - s) * (r32 ** p - s) > 0 else 0.0
        p_new = abs(math.log(abs(e32 / e21)) + q) / math.log(r21)
        if abs(p_new - p) < 1e-10:
            p = p_new
            break
        p = p_new
    p = max(p, 1e-6)
    phi_ext = (r21 ** p * f1 - f2) / (r21 ** p - 1)
    ea21 = abs((f1 - f2) / f1) if f1 else float("inf")
    gci = 1.25 * ea21 / (r21 ** p - 1)
    out.update(p=p, phi_ext=phi_ext, ea21=ea21, gci_fine=gci, oscillatory=s < 0)
    return out


def main(argv=None):
    ap = argparse.ArgumentParser(description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter)
    ap.add_argument("--out", required=True)
    ap.add_argument("cases", nargs=3, help="coarse, medium, fine case folders")
    a = ap.parse_args(argv)
    os.makedirs(a.out, exist_ok=True)
    info = []
    for c in a.cases:
        conv = read_json(os.path.join(c, "convergence.json"))
        geo_vol = None
        mesh_json = os.path.join(os.path.dirname(c), "mesh-" + os.path.basename(c).split("-")[-1], "geometry.json")
        if os.path.exists(mesh_json):
            geo_vol = read_json(mesh_json)["volumes_m3"]["fluid"]
        res = pitot.evaluate(c)
        vals = {f"{r['quantity']} ({r['location']})": r["computed"] for r in res["rows"]}
        info.append({"case": c, "cells": conv["cells"], "wall_s": conv["solver_wall_s"], "vol": geo_vol,
                     "iterations": conv["iterations"], "status": conv["status"], "values": vals})
    vol = info[0]["vol"] or 1.0
    for i in info:
        i["h"] = (vol / i["cells"]) ** (1 / 3)
    order = sorted(range(3), key=lambda k: info[k]["h"])   # fine first
    fine, med, coarse = (info[k] for k in order)
    rows = []
    print(f"{'quantity':56s} {'coarse':>8} {'medium':>8} {'fine':>8} {'p':>6} {'phi_ext':>8} {'GCI_fine':>9}")
    for q in fine["values"]:
        phi = [fine["values"][q], med["values"][q], coarse["values"][q]]
        g = apparent_order([fine["h"], med["h"], coarse["h"]], phi)
        rows.append((q, phi, g))
        print(f"{q:56s} {phi[2]:8.2f} {phi[1]:8.2f} {phi[0]:8.2f} {g['p']:6.2f} {g['phi_ext']:8.2f} "
              f"{100 * g['gci_fine']:8.2f}%" + ("  (oscillatory)" if g["oscillatory"] else ""))
    with atomic_open(os.path.join(a.out, "gci.csv"), newline="") as f:
        w = csv.writer(f)
        w.writerow(["quantity", "coarse", "medium", "fine", "r21", "r32", "p", "phi_ext", "gci_fine_pct",
                    "oscillatory"])
        for q, phi, g in rows:
            w.writerow([q, f"{phi[2]:.4f}", f"{phi[1]:.4f}", f"{phi[0]:.4f}", f"{g['r21']:.4f}", f"{g['r32']:.4f}",
                        f"{g['p']:.4f}", f"{g['phi_ext']:.4f}", f"{100 * g['gci_fine']:.3f}", g["oscillatory"]])
    # error against run time: relative error of each level w.r.t. the extrapolated value,
    # over the quantities whose extrapolation is credible (monotone, 0.5 <= p <= 4)
    credible = [(q, g) for q, _, g in rows if not g["oscillatory"] and 0.5 <= g["p"] <= 4 and g["phi_ext"]]
    print(f"\nRichardson-credible quantities: {', '.join(q for q, _ in credible) or 'none'}")
    print(f"{'mesh':8s} {'cells':>8} {'iterations':>10} {'wall_s':>8} {'status':>14}  mean |error| vs Richardson")
    with atomic_open(os.path.join(a.out, "error_vs_walltime.csv"), newline="") as f:
        w = csv.writer(f)
        w.writerow(["mesh", "cells", "h_m", "iterations", "solver_wall_s", "status", "mean_rel_error_credible"])
        pts = []
        for lv, i in (("coarse", coarse), ("medium", med), ("fine", fine)):
            errs = [abs(i["values"][q] - g["phi_ext"]) / abs(g["phi_ext"]) for q, g in credible]
            e = sum(errs) / len(errs) if errs else float("nan")
            pts.append((i["wall_s"], e, lv))
            w.writerow([lv, i["cells"], f"{i['h']:.5g}", i["iterations"], f"{i['wall_s']:.1f}", i["status"],
                        f"{e:.5f}"])
            print(f"{lv:8s} {i['cells']:8d} {i['iterations']:10d} {i['wall_s']:8.1f} {i['status']:>14}  {100 * e:.2f}%")
    import matplotlib
    matplotlib.use("Agg")
    import matplotlib.pyplot as plt
    fig, ax = plt.subplots(figsize=(5, 4))
    ax.loglog([p[0] for p in pts], [max(p[1], 1e-6) for p in pts], "o-")
    for t, e, lv in pts:
        ax.annotate(lv, (t, max(e, 1e-6)))
    ax.set_xlabel("solver wall time (s)")
    ax.set_ylabel("mean relative error vs Richardson extrapolation")
    fig.tight_layout()
    save_figure(fig, os.path.join(a.out, "error_vs_walltime.png"), dpi=110)
    return 0


if __name__ == "__main__":
    sys.exit(run_stage(main))
