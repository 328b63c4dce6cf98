#!/usr/bin/python3
"""The mixture cases against the air alone (thesis section 5.3): one table and plots.

Each case is a folder written by openfoam-cases/mixture.py (driftFluxFoam, MRF, k-epsilon,
on the castellated mesh), all started from one spun-up air field; the one with particle
fraction 0 is the reference. Everything compared is time-averaged over the case's
averaging window (its last t_avg seconds):
  speeds     |mean U| at the probes: the blade region (mean of the probes between the
             blades), the chamber centre, the pipe (pipe_mid), and their change from the
             air alone
  pressure   the cell range of pMean (Pa; the mixture solver's p = p_rgh + rho_m g.h, its
             level fixed at the chamber centre), its mean on the outer wall (the chamber's
             cells within a cell or two of the casing), and the range over rho_m U_tip^2
  particles  where they gather: alpha.particlesMean over each region's cells (inner, middle,
             blade thirds of the chamber by the geometry's radial zones; the pipe) relative
             to the whole device's mean, and alpha's extremes over the run
  checks     particle-volume drift, alpha's bounds, the steadiness verdict, Courant number,
             steps and solver seconds (error against run time)
Plots: radial profiles of |UMean|/U_tip, pMean and alphaMean/alpha0 on the geometry's radial
cuts; the pipe and blade probes' |U| against time.

Usage: mixture_study.py --out DIR CASE [CASE ...]
Writes DIR/mixture_table.csv, DIR/mixture.md, DIR/mixture.json, DIR/profiles.png,
DIR/probes.png. Exits 4 when a case is flagged (not statistically steady), 3 when one failed.
"""
import argparse
import csv
import glob
import math
import os
import sys

import pitot  # noqa: E402  (latest_line_dir, mag)
from scale_study import read_csv_columns  # noqa: E402
from drycoat.fileio import atomic_open, read_json, run_stage, save_figure, write_json_atomic, write_text_atomic

CUTS = ("radial_mid_depth", "radial_front")
THESIS = ("thesis (section 5.3): velocity contours almost unchanged between 3 % and 10 %; multiphase velocities "
          "about 10 % lower than single phase; pressure range wider and higher at the outer wall for the higher "
          "volume fraction")


def load(case):
    rec = read_json(os.path.join(case, "drycoat-case.json"))
    res = read_json(os.path.join(case, "mixture.json"))
    return {"case": case, "rec": rec, "res": res, "alpha": rec["mixture"]["alpha"]}


def window_means(case, t0, t1):
    """Time-weighted means over [t0, t1] of the probes' U (vectors), p and alpha."""
    from drycoat import caserunner
    out = {}
    for field in ("U", "p", "alpha.particles"):
        ts, rows = caserunner.read_probes(case, field)
        acc, tot = None, 0.0
        for i in range(1, len(ts)):
            if t0 <= ts[i] <= t1 * (1 + 1e-9):
                w = ts[i] - ts[i - 1]
                row = [list(x) for x in rows[i]] if field == "U" else list(rows[i])
                if acc is None:
                    acc = [[0.0] * 3 for _ in row] if field == "U" else [0.0] * len(row)
                for j, x in enumerate(row):
                    if field == "U":
                        for k in range(3):
                            acc[j][k] += w * x[k]
                    else:
                        acc[j] += w * x
                tot += w
        if acc is None or tot <= 0:
            raise SystemExit(f"mixture_study: {case}: no probe samples in the averaging window {t0:g}..{t1:g} s")
        out[field] = [[c / tot for c in x] for x in acc] if field == "U" else [x / tot for x in acc]
    return out


def read_cells(case):
    """The latest foamToVTK internal mesh: cell centres, volumes and the time-averaged fields."""
    import numpy as np
    import vtk
    from vtk.util.numpy_support import vtk_to_numpy
    files = sorted(glob.glob(os.path.join(case, "VTK", "*", "internal.vtu")),
                   key=lambda f: float(os.path.basename(os.path.dirname(f)).rsplit("_", 1)[-1]))
    if not files:
        raise SystemExit(f"mixture_study: {case}/VTK/*/internal.vtu: no VTK output (foamToVTK)")
    r = vtk.vtkXMLUnstructuredGridReader()
    r.SetFileName(files[-1])
    r.Update()
    size = vtk.vtkCellSizeFilter()
    size.SetInputConnection(r.GetOutputPort())
    size.ComputeVolumeOn()
    size.Update()
    cc = vtk.vtkCellCenters()
    cc.SetInputConnection(r.GetOutputPort())
    cc.Update()
    cd = size.GetOutput().GetCellData()
    out = {"centre": vtk_to_numpy(cc.GetOutput().GetPoints().GetData()),
           "volume": np.abs(vtk_to_numpy(cd.GetArray("Volume")))}
    for name in ("UMean", "pMean", "alpha.particlesMean"):
        arr = cd.GetArray(name)
        if arr is None:
            raise SystemExit(f"mixture_study: {files[-1]} has no {name}: the averaging window did not end on a "
                             "written time")
        out[name] = vtk_to_numpy(arr)
    return out


def regions(cells, geo_regions, scaled):
    """Boolean masks of the chamber's inner / middle / blade radial zones and of the pipe."""
    import numpy as np
    c = cells["centre"]
    r = np.hypot(c[:, 0], c[:, 1])
    in_chamber = (r < scaled["casing_radius"]) & (c[:, 2] > 0) & (c[:, 2] < scaled["chamber_depth"])
    out = {name: in_chamber & (r >= lo) & (r < hi) for name, (lo, hi) in geo_regions["radial_zones"].items()}
    out["pipe"] = ~in_chamber
    out["outer_wall"] = in_chamber & (r > scaled["casing_radius"] - 0.02 * scaled["casing_radius"])
    return out


def summarise(c):
    import numpy as np
    rec, res = c["rec"], c["res"]
    p = rec["mixture"]
    t1 = p["t_end"]
    t0 = t1 - p["t_avg"]
    tip = rec["tip_speed_m_per_s"]
    names = res["probe_names"]
    m = window_means(c["case"], t0, t1)
    speed = dict(zip(names, (pitot.mag(u) for u in m["U"])))
    blade = [speed[n] for n in names if n.startswith("blade_region")]
    cells = read_cells(c["case"])
    reg = regions(cells, rec["regions"], rec["scaled"])
    vol = cells["volume"]
    a = cells["alpha.particlesMean"]
    pm = cells["pMean"]
    a_all = float((a * vol).sum() / vol.sum())
    rho_m = p["alpha"] * p["rho_p"] + (1 - p["alpha"]) * p["rho_air"]
    s = {"alpha": p["alpha"], "rho_m": rho_m, "status": res["status"], "steps": res["steps"],
         "solver_wall_s": res["solver_wall_s"], "courant_max": res.get("courant_max"),
         "mass_drift_rel": res.get("mass_drift_rel"), "alpha_min": res.get("alpha_min"),
         "alpha_max": res.get("alpha_max"), "tip_speed": tip, "cells": res.get("cells"),
         "speed_blade": sum(blade) / len(blade), "speed_centre": speed["chamber_centre"],
         "speed_pipe": speed["pipe_mid"], "p_min": float(pm.min()), "p_max": float(pm.max()),
         "p_outer_wall": float((pm * vol)[reg["outer_wall"]].sum() / vol[reg["outer_wall"]].sum()),
         "alpha_mean": a_all, "window_s": [t0, t1], "steady_drift": res.get("probe_drift")}
    s["p_range"] = s["p_max"] - s["p_min"]
    s["p_range_norm"] = s["p_range"] / (rho_m * tip ** 2)
    for name in ("inner", "middle", "blade", "pipe"):
        sel = reg[name]
        s[f"enrich_{name}"] = (float((a * vol)[sel].sum() / vol[sel].sum()) / a_all) if a_all > 0 else None
    i = int(np.argmax(a))
    s["alpha_mean_max"], s["alpha_mean_max_at"] = float(a[i]), [float(x) for x in cells["centre"][i]]
    return s


def read_cut(c, cut):
    """The latest radial-line samples of a mixture case along `cut`: (cut length, the vector
    columns (U, UMean), the scalar columns (alpha, k, p and their means)), both sampled at the
    same points."""
    d = pitot.latest_line_dir(c["case"])
    if d is None:
        raise SystemExit(f"mixture_study: {c['case']} has no radial line samples (postProcessing/radialLines)")
    a, b = c["rec"]["regions"]["radial_cuts"][cut]
    u = read_csv_columns(os.path.join(d, f"{cut}_U_UMean.csv"))
    sc = read_csv_columns(os.path.join(d, f"{cut}_alpha.particles_alpha.particlesMean_k_kMean_p_pMean.csv"))
    if u["distance"] != sc["distance"]:
        raise SystemExit(f"mixture_study: {c['case']}: the vector and scalar samples of {cut} differ in position")
    return math.dist(a, b), u, sc


def mean_speed(u):
    return [pitot.mag(v) for v in zip(u["UMean_0"], u["UMean_1"], u["UMean_2"])]


def profiles(c):
    tip = c["rec"]["tip_speed_m_per_s"]
    a0 = c["rec"]["mixture"]["alpha"]
    out = {}
    for cut in CUTS:
        length, u, sc = read_cut(c, cut)
        out[cut] = {"s": [x / length for x in u["distance"]], "speed": [x / tip for x in mean_speed(u)],
                    "p_kPa": [x / 1e3 for x in sc["pMean"]],
                    "alpha_rel": [x / a0 for x in sc["alpha.particlesMean"]] if a0 > 0 else None}
    return out


def change(x, ref):
    return (x - ref) / ref if ref else float("nan")


def write_table(rows, out):
    ref = next(r for r in rows if r["alpha"] == 0)
    cols = ["alpha", "rho_m", "status", "speed_blade", "d_blade", "speed_centre", "d_centre", "speed_pipe", "d_pipe",
            "p_min", "p_max", "p_range", "p_range_norm", "p_outer_wall", "enrich_inner", "enrich_middle",
            "enrich_blade", "enrich_pipe", "alpha_min", "alpha_max", "mass_drift_rel", "steady_drift",
            "courant_max", "steps", "solver_wall_s"]
    for r in rows:
        r["d_blade"] = change(r["speed_blade"], ref["speed_blade"])
        r["d_centre"] = change(r["speed_centre"], ref["speed_centre"])
        r["d_pipe"] = change(r["speed_pipe"], ref["speed_pipe"])
    with atomic_open(os.path.join(out, "mixture_table.csv"), newline="") as f:
        w = csv.writer(f)
        w.writerow(cols)
        for r in rows:
            w.writerow([r.get(k) for k in cols])

    def pc(x):
        return "—" if x is None or (isinstance(x, float) and math.isnan(x)) else f"{100 * x:+.1f} %"

    def en(x):
        return "—" if x is None else f"{x:.4f}"
    lines = [f"# Mixture cases against the air alone ({ref['cells']} cells, tip speed {ref['tip_speed']:.1f} m/s)", "",
             f"Averaging window: {ref['window_s'][0]:g}–{ref['window_s'][1]:g} s. Speeds are |time-averaged U| at the "
             "probes; Δ from the air alone.", "",
             "| α | ρ_m (kg/m³) | verdict | blade |U| (m/s) | Δ | centre | Δ | pipe | Δ | p range (kPa) | "
             "p range / ρ_m U_tip² | p outer wall (kPa) |",
             "|---|---|---|---|---|---|---|---|---|---|---|---|"]
    for r in rows:
        lines.append(f"| {r['alpha']:g} | {r['rho_m']:.1f} | {r['status']} | {r['speed_blade']:.2f} "
                     f"| {pc(r['d_blade'])} "
                     f"| {r['speed_centre']:.2f} | {pc(r['d_centre'])} | {r['speed_pipe']:.2f} | {pc(r['d_pipe'])} "
                     f"| {r['p_min'] / 1e3:.3g} … {r['p_max'] / 1e3:.3g} | {r['p_range_norm']:.3f} "
                     f"| {r['p_outer_wall'] / 1e3:.3g} |")
    lines += ["", "Where the particles gather: region mean of alphaMean over the device's mean (1 = uniform), and "
              "alpha's extremes over every step:", "",
              "| α | inner | middle | blade | pipe | min α | max α | largest alphaMean at (x, y, z) m | "
              "particle-volume drift | steadiness (drift) | Co max | steps | solver s |",
              "|---|---|---|---|---|---|---|---|---|---|---|---|---|"]
    for r in rows:
        at = "(" + ", ".join(f"{x:.3f}" for x in r["alpha_mean_max_at"]) + ")" if r["alpha"] > 0 else "—"
        lines.append(f"| {r['alpha']:g} | {en(r['enrich_inner'])} | {en(r['enrich_middle'])} | {en(r['enrich_blade'])} "
                     f"| {en(r['enrich_pipe'])} | {r['alpha_min']:.6g} | {r['alpha_max']:.6g} | {at} "
                     f"| {r['mass_drift_rel']:.2e} | {r['steady_drift']:.3g} | {r['courant_max']:.2f} | {r['steps']} "
                     f"| {r['solver_wall_s']:.0f} |")
    lines += ["", THESIS + ".", ""]
    write_text_atomic(os.path.join(out, "mixture.md"), "\n".join(lines) + "\n")
    return lines


def plot(cases, profs, out):
    import matplotlib
    matplotlib.use("Agg")
    import matplotlib.pyplot as plt
    from drycoat import caserunner
    fig, ax = plt.subplots(len(CUTS), 3, figsize=(14, 4 * len(CUTS)), squeeze=False)
    for c, pr in zip(cases, profs):
        lab = f"α = {c['alpha']:g}" + (" (air alone)" if c["alpha"] == 0 else "")
        for i, cut in enumerate(CUTS):
            ax[i][0].plot(pr[cut]["s"], pr[cut]["speed"], label=lab)
            ax[i][1].plot(pr[cut]["s"], pr[cut]["p_kPa"], label=lab)
            if pr[cut]["alpha_rel"]:
                ax[i][2].plot(pr[cut]["s"], pr[cut]["alpha_rel"], label=lab)
    for i, cut in enumerate(CUTS):
        for j, yl in enumerate(("|UMean| / U_tip", "pMean (kPa)", "alphaMean / α at the start")):
            ax[i][j].set_xlabel(f"s / L along {cut}")
            ax[i][j].set_ylabel(yl)
            ax[i][j].grid(alpha=0.3)
        ax[i][0].legend(fontsize=8)
    fig.suptitle("mixture cases: time-averaged radial profiles")
    fig.tight_layout()
    save_figure(fig, os.path.join(out, "profiles.png"), dpi=110)
    plt.close(fig)
    fig, ax = plt.subplots(1, 2, figsize=(12, 4))
    for c in cases:
        ts, U = caserunner.read_probes(c["case"])
        names = c["res"]["probe_names"]
        ip = names.index("pipe_mid")
        ib = [k for k, n in enumerate(names) if n.startswith("blade_region")]
        ax[0].plot(ts, [pitot.mag(row[ip]) for row in U], label=f"α = {c['alpha']:g}")
        ax[1].plot(ts, [sum(pitot.mag(row[k]) for k in ib) / len(ib) for row in U], label=f"α = {c['alpha']:g}")
    for a_, t in zip(ax, ("pipe_mid |U| (m/s)", "blade region, mean |U| (m/s)")):
        a_.set_xlabel("t (s)")
        a_.set_ylabel(t)
        a_.grid(alpha=0.3)
        a_.legend(fontsize=8)
    fig.tight_layout()
    save_figure(fig, os.path.join(out, "probes.png"), dpi=110)
    plt.close(fig)


def main(argv=None):
    ap = argparse.ArgumentParser(description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter)
    ap.add_argument("--out", required=True)
    ap.add_argument("cases", nargs="+")
    a = ap.parse_args(argv)
    cases = [load(c) for c in a.cases]
    if not any(c["alpha"] == 0 for c in cases):
        print("mixture_study: no case with particle fraction 0 (the air alone, the reference)", file=sys.stderr)
        return 2
    failed = [c for c in cases if c["res"]["status"] not in ("steady", "not-steady")]
    if failed:
        for c in failed:
            print(f"mixture_study: {c['case']}: {c['res']['status']} ({c['res'].get('reason')})", file=sys.stderr)
        return 3
    os.makedirs(a.out, exist_ok=True)
    cases.sort(key=lambda c: c["alpha"])
    rows = [summarise(c) for c in cases]
    lines = write_table(rows, a.out)
    profs = [profiles(c) for c in cases]
    plot(cases, profs, a.out)
    write_json_atomic(os.path.join(a.out, "mixture.json"), {"rows": rows, "profiles": profs, "thesis": THESIS},
                      indent=1)
    print("\n".join(lines))
    flagged = [c for c in cases if c["res"]["status"] != "steady"]
    for c in flagged:
        print(f"mixture_study: FLAGGED {c['case']}: {c['res']['reason']}")
    return 4 if flagged else 0


if __name__ == "__main__":
    sys.exit(run_stage(main))
