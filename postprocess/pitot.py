#!/usr/bin/python3
"""Pitot-tube regression of the hybridizer air field against the thesis.

For each case folder (written by openfoam-cases/airflow.py) the computed values are
compared with the reference bands of reference/air_reference.csv (thesis text, 5000 rpm,
full size). At another rotor speed or size the bands are scaled with the blade tip speed
(rpm x tip radius): the thesis states that the air speeds grow linearly with rpm and that
the velocity profiles barely change at constant tip speed (PHYSICS.md section 6).

  quantity            computed as
  max_air_speed       the 99th volume percentile of |U| over the chamber's air (the speed
                      exceeded in 1 % of its volume; the pipe left out): the thesis' "maximum about 50 m/s" is read from
                      contours, and the single largest cell value (reported beside it) is a
                      corner of the outlet port or a blade edge that does not converge with
                      the mesh
  air_speed (blades)  mean |U| of the blade-region probes (mid-depth, between blades)
  mean_air_speed pipe the mean axial velocity over the pipe's cross-section in the middle of
                      its return leg (flow rate / area; the centre-line probe value beside it
                      swings with the skewed profile behind the elbow: 24.8 / 32.1 m/s on the
                      coarse / medium mesh where the section mean is 27.9 / 28.8 m/s)
  near pipe exit      |U| at the chamber-centre probe, in front of the hub

Also reported: |U| percentiles (50, 90, 95, 99, 99.9 %, volume weighted, from the case's
VTK output), whether the air circulates the right way (out of the tangential port, back
into the front-cover centre: U . d > 0 at the pipe probe) and, with several rpm, the fit
speed = a * rpm through the origin (linear scaling) with R^2.

Writes pitot.csv, pitot.json (the summary the regression suite compares), pitot.png,
radial_profiles.png (and rpm_scaling.csv/.png with several rpm) in --out; the last line
printed says pass/fail per band. Exit status 4 if a case did not converge or the air
circulates backwards (a band not met is a finding, reported, not a failure).
"""
import argparse
import csv
import json
import math
import os
import sys
from drycoat.fileio import atomic_open, read_json, run_stage, save_figure

HERE = os.path.dirname(os.path.abspath(__file__))
REFERENCE = os.path.join(HERE, "reference", "air_reference.csv")
REF_RPM = 5000.0
REF_TIP_RADIUS = 0.095        # m, the full-size device the bands were stated for
PERCENTILES = (50, 90, 95, 99, 99.9)


def read_reference(path=REFERENCE):
    rows = []
    with open(path) as f:
        for row in csv.reader(line for line in f if not line.startswith("#")):
            if row:
                rows.append({"quantity": row[0], "location": row[1], "rpm": float(row[2]),
                             "low": float(row[3]), "high": float(row[4]), "source": row[5]})
    return rows


def band_at(ref_row, tip_speed):
    """Reference band scaled with the blade tip speed (thesis: speeds grow linearly with
    rpm; profiles keep their shape at constant tip speed)."""
    f = tip_speed / (2 * math.pi * ref_row["rpm"] / 60 * REF_TIP_RADIUS)
    return ref_row["low"] * f, ref_row["high"] * f


def read_internal(case):
    """Latest VTK output of the case (foamToVTK: VTK/<case>_<time>/internal.vtu, tetrahedra):
    cell centres, cell volumes and cell U."""
    import glob
    import meshio
    import numpy as np
    files = sorted(glob.glob(os.path.join(case, "VTK", "*", "internal.vtu")),
                   key=lambda f: float(os.path.basename(os.path.dirname(f)).rsplit("_", 1)[-1]))
    if not files:
        raise FileNotFoundError(f"{case}/VTK/*/internal.vtu: no VTK output (foamToVTK)")
    m = meshio.read(files[-1])
    P, T = m.points, m.cells_dict["tetra"]
    U = m.cell_data_dict["U"]["tetra"]
    vol = np.abs(np.einsum("ij,ij->i", np.cross(P[T[:, 1]] - P[T[:, 0]], P[T[:, 2]] - P[T[:, 0]]),
                           P[T[:, 3]] - P[T[:, 0]])) / 6
    return P[T].mean(axis=1), vol, U


def speed_percentiles(case, qs=PERCENTILES, internal=None, chamber=None):
    """Volume-weighted percentiles of |U| over the cells; chamber = (casing radius, depth):
    over the chamber's cells only (the pipe is ~14 % of the air's volume)."""
    import numpy as np
    c, vol, U = internal or read_internal(case)
    if chamber:
        sel = (np.hypot(c[:, 0], c[:, 1]) < chamber[0]) & (c[:, 2] > 0) & (c[:, 2] < chamber[1])
        vol, U = vol[sel], U[sel]
    speed = np.linalg.norm(U, axis=1)
    order = np.argsort(speed)
    cum = np.cumsum(vol[order]) / vol.sum()
    out = {f"p{q:g}": float(speed[order][min(np.searchsorted(cum, q / 100), len(cum) - 1)]) for q in qs}
    out["max"] = float(speed.max())
    return out


def pipe_bulk_velocity(internal, centre, direction, radius):
    """Mean axial velocity over the pipe's cross-section at `centre` (the flow rate over
    the area): the volume average of U . d over the cells of a slab of the pipe, |axial
    offset| < radius/3 -- for incompressible flow the flux through every section of the
    slab is the same, so the slab average is the section's mean. A point value (the pitot
    probe) depends on where in the skewed profile behind an elbow it sits."""
    import numpy as np
    c, vol, U = internal
    d = np.asarray(direction, float)
    rel = c - np.asarray(centre, float)
    ax = rel @ d
    rad = np.linalg.norm(rel - np.outer(ax, d), axis=1)
    sel = (np.abs(ax) < radius / 3) & (rad < radius)
    if sel.sum() < 4:
        raise ValueError(f"pipe section at {centre}: only {int(sel.sum())} cells in the slab")
    return float(np.dot(vol[sel], U[sel] @ d) / vol[sel].sum()), int(sel.sum())


def last_data_line(case, name, filename):
    """The last data line of postProcessing/<name>/<start>/<filename> of the latest start time
    that has one: a resumed solver writes a new <start> folder (the time it restarted from),
    and the report must read the end of the run, not the killed run's end in 0/."""
    base = os.path.join(case, "postProcessing", name)
    starts = sorted((d for d in os.listdir(base) if os.path.exists(os.path.join(base, d, filename))),
                    key=lambda d: float(d), reverse=True) if os.path.isdir(base) else []
    for start in starts:
        last = None
        with open(os.path.join(base, start, filename)) as f:
            for line in f:
                if line.strip() and not line.startswith("#"):
                    last = line
        if last is not None:
            return last
    raise ValueError(f"{base}: no {filename} with data in any start-time folder")


def read_max_speed(case):
    """Max |U| and its location from fieldMinMax (last line of the run). Line layout:
    time field min (x y z) [proc] max (x y z) [proc]"""
    return parse_minmax_line(last_data_line(case, "speedRange", "fieldMinMax.dat"))


def parse_minmax_line(line):
    import re
    m = re.match(r"\s*(\S+)\s+(\S+)\s+(\S+)\s+\(([^)]*)\)\s*(?:\S+\s+)?(\S+)\s+\(([^)]*)\)", line)
    if not m:
        raise ValueError(f"unexpected fieldMinMax line: {line!r}")
    return float(m.group(5)), tuple(float(v) for v in m.group(6).split())


def read_probe_vectors(case):
    """The probes' last U (the end of the run, over restarts)."""
    last = last_data_line(case, "probes", "U")
    nums = [float(x) for x in last.replace("(", " ").replace(")", " ").split()]
    row = nums[1:]
    return [row[i:i + 3] for i in range(0, len(row), 3)]


def mag(v):
    return math.sqrt(sum(c * c for c in v))


def evaluate(case, ref=None):
    """Computed quantities of one case with reference bands and verdicts."""
    ref = ref or read_reference()
    conv = read_json(os.path.join(case, "convergence.json"))
    rec = read_json(os.path.join(case, "drycoat-case.json"))
    rpm, tip = conv["rpm"], rec["tip_speed_m_per_s"]
    names = conv["probe_names"]
    U = dict(zip(names, read_probe_vectors(case)))
    blade = [mag(U[n]) for n in names if n.startswith("blade_region")]
    umax, where = read_max_speed(case)
    internal = read_internal(case)
    reg = rec["regions"]
    pct = speed_percentiles(case, internal=internal, chamber=(reg["casing_radius"], reg["chamber_depth"]))
    bulk, n_bulk = pipe_bulk_velocity(internal, reg["probes"]["pipe_mid"], reg["pipe_mid_direction"],
                                      reg["pipe_exit"]["radius"])
    computed = {
        ("max_air_speed", "chamber (near blades / outer wall)"): pct["p99"],
        ("air_speed", "chamber (blade region)"): sum(blade) / len(blade),
        ("mean_air_speed", "recirculation pipe (pitot)"): bulk,
        ("air_speed", "near pipe exit into chamber"): mag(U["chamber_centre"]),
    }
    how = {"max_air_speed": "99th volume percentile of |U| over the chamber",
           "mean_air_speed": "mean axial velocity over the pipe's section at mid return leg"}
    rows = []
    for r in ref:
        key = (r["quantity"], r["location"])
        if key not in computed:
            continue
        lo, hi = band_at(r, tip)
        v = computed[key]
        rows.append({"rpm": rpm, "quantity": r["quantity"], "location": r["location"], "computed": v,
                     "low": lo, "high": hi, "pass": lo <= v <= hi, "source": r["source"],
                     "computed_as": how.get(r["quantity"], "probe")})
    d = conv["pipe_direction"]
    along = sum(a * b for a, b in zip(U["pipe_mid"], d))
    return {"case": case, "rpm": rpm, "tip_speed": tip, "status": conv["status"], "iterations": conv["iterations"],
            "solver_wall_s": conv.get("solver_wall_s"), "cells": conv.get("cells"), "rows": rows,
            "pipe_axial_velocity": along, "circulates_forward": along > 0 and bulk > 0, "speed_percentiles": pct,
            "pipe_bulk_velocity": bulk, "pipe_bulk_cells": n_bulk, "pipe_centre_probe_speed": mag(U["pipe_mid"]),
            "max_cell_speed": umax, "max_location": where}


SHORT = {"max_air_speed": "max (p99)", "air_speed": "blade region", "mean_air_speed": "pipe"}


def short_name(row):
    return "chamber centre" if "exit" in row["location"] else SHORT[row["quantity"]]


def fit_through_origin(x, y):
    """Least squares y = a x; returns a and R^2 (about the mean)."""
    a = sum(xi * yi for xi, yi in zip(x, y)) / sum(xi * xi for xi in x)
    ybar = sum(y) / len(y)
    ss_res = sum((yi - a * xi) ** 2 for xi, yi in zip(x, y))
    ss_tot = sum((yi - ybar) ** 2 for yi in y) or 1e-300
    return a, 1 - ss_res / ss_tot


def plot(results, path):
    """Each reference quantity: the computed speed (filled: inside the thesis' band, cross:
    outside) on the band scaled with the tip speed (grey)."""
    import matplotlib
    matplotlib.use("Agg")
    import matplotlib.pyplot as plt
    from matplotlib.lines import Line2D
    from matplotlib.patches import Patch
    labels = [short_name(r) for r in results[0]["rows"]]
    fig, ax = plt.subplots(figsize=(9, 5))
    w = 0.8 / len(results)
    for j, res in enumerate(results):
        for i, row in enumerate(res["rows"]):
            x = i + (j - (len(results) - 1) / 2) * w
            ax.add_patch(matplotlib.patches.Rectangle((x - w / 2, row["low"]), w, row["high"] - row["low"],
                                                      color="0.85", zorder=0))
            ax.plot(x, row["computed"], "o" if row["pass"] else "x", color=f"C{j}", ms=9, mew=2)
    ax.set_xticks(range(len(labels)))
    ax.set_xticklabels(labels, fontsize=11)
    ax.set_ylabel("air speed (m/s)", fontsize=11)
    ax.set_title("drycoat's air field against the thesis' pitot statements", fontsize=12)
    handles = [Line2D([], [], color=f"C{j}", marker="o", ls="", ms=8, label=f"{res['rpm']:g} rpm")
               for j, res in enumerate(results)]
    handles += [Patch(color="0.85", label="thesis band (scaled with the tip speed)"),
                Line2D([], [], color="k", marker="o", ls="", label="inside the band"),
                Line2D([], [], color="k", marker="x", ls="", mew=2, label="outside the band")]
    ax.legend(handles=handles, fontsize=10)
    fig.tight_layout()
    save_figure(fig, path, dpi=110)
    plt.close(fig)


def plot_convergence(results, path):
    """Per air field: the initial residual of each equation against the iteration (over
    restarts, caserunner.read_logs) and the probe speeds against the iteration: what
    Debian's OpenFOAM leaves out (no foamLog, no foamMonitor)."""
    import matplotlib
    matplotlib.use("Agg")
    import matplotlib.pyplot as plt
    from drycoat import caserunner
    fig, axs = plt.subplots(len(results), 2, figsize=(11, 3.6 * len(results)), squeeze=False)
    for (ax_r, ax_p), res in zip(axs, results):
        res_hist, _ = caserunner.parse_residuals(caserunner.read_logs(res["case"], "simpleFoam"))
        for k, (field, hist) in enumerate(sorted(res_hist.items())):
            ax_r.semilogy(range(1, len(hist) + 1), hist, color=f"C{k}", label=field)
        ax_r.set_xlabel("iteration")
        ax_r.set_ylabel("initial residual")
        ax_r.set_title(f"{res['rpm']:g} rpm: residuals ({res['status']}, {res['iterations']} it)", fontsize=10)
        ax_r.legend(fontsize=8, ncol=3)
        try:
            its, U = caserunner.read_probes(res["case"])
        except (OSError, ValueError):
            its, U = [], []
        names = list(((case_regions(res["case"]) or {}).get("probes") or {}).keys())
        if U:
            for i in range(len(U[0])):
                ax_p.plot(its, [mag(row[i]) for row in U], color=f"C{i}", lw=1,
                          label=names[i].replace("_", " ") if len(names) == len(U[0]) else f"probe {i + 1}")
        ax_p.set_xlabel("iteration")
        ax_p.set_ylabel("probe |U| (m/s)")
        ax_p.set_title(f"{res['rpm']:g} rpm: probe speeds", fontsize=10)
        if U:
            ax_p.legend(fontsize=7, ncol=2)
    fig.tight_layout()
    save_figure(fig, path, dpi=100)
    plt.close(fig)


def latest_line_dir(case):
    """The folder of the latest radial line samples (postProcessing/radialLines/<time>), or None."""
    base = os.path.join(case, "postProcessing", "radialLines")
    if not os.path.isdir(base) or not os.listdir(base):
        return None
    return os.path.join(base, max(os.listdir(base), key=float))


def read_line(case, name):
    """Latest radial line sample: (distance, |U|) from postProcessing/radialLines."""
    d = latest_line_dir(case)
    if d is None:
        return None
    path = os.path.join(d, f"{name}_U.csv")
    if not os.path.exists(path):
        return None
    dist, speed = [], []
    with open(path) as f:
        next(f)
        for line in f:
            v = [float(x) for x in line.split(",")]
            dist.append(v[0])
            speed.append(mag(v[1:4]))
    return dist, speed


def case_regions(case):
    """The regions the mesh stage recorded for the case (drycoat-case.json), or None."""
    try:
        with open(os.path.join(case, "drycoat-case.json")) as f:
            return json.load(f)["regions"]
    except (OSError, ValueError, KeyError):
        return None


CUT_WHERE = {"radial_mid_depth": "mid depth, between two blades", "radial_front": "in front of the hub (front gap)"}


def plot_profiles(results, path):
    """|U| along the radial cuts against the radius r (mid depth between blades; in front of
    the hub), with the hub and blade-tip radii marked and the thesis' blade-region band of
    each rpm (ch. 8: 30-50 m/s at 5000 rpm, scaled with the tip speed)."""
    import matplotlib
    matplotlib.use("Agg")
    import matplotlib.pyplot as plt
    fig, axs = plt.subplots(1, 2, figsize=(11, 4.5))
    for ax, name in zip(axs, ("radial_mid_depth", "radial_front")):
        marked = False
        for j, res in enumerate(results):
            line = read_line(res["case"], name)
            reg = case_regions(res["case"])
            if not line:
                continue
            x, label = line[0], "distance along the cut (m)"
            cut = (reg or {}).get("radial_cuts", {}).get(name)
            if cut:
                (a, b) = cut
                L = math.dist(a, b) or 1.0
                x = [math.hypot(a[0] + s * (b[0] - a[0]) / L, a[1] + s * (b[1] - a[1]) / L) for s in line[0]]
                label = "radius r (m)"
            ax.plot(x, line[1], color=f"C{j}", label=f"{res['rpm']:g} rpm")
            band = [r for r in res["rows"] if r["quantity"] == "air_speed"]
            if band:
                ax.axhspan(band[0]["low"], band[0]["high"], color=f"C{j}", alpha=0.12,
                           label=f"thesis blade region, {res['rpm']:g} rpm")
            if reg and not marked and cut:
                for key, txt in (("hub_radius", "hub"), ("tip_radius", "blade tip"),
                                 ("casing_radius", "casing")):
                    if key in reg:
                        ax.axvline(reg[key], color="0.5", ls=":", lw=1)
                        ax.text(reg[key], ax.get_ylim()[1] * 0.98, txt, rotation=90, va="top", ha="right",
                                fontsize=8, color="0.3")
                marked = True
            ax.set_xlabel(label, fontsize=10)
        ax.set_ylabel("|U| (m/s)", fontsize=10)
        ax.set_title(f"{name.replace('_', ' ')}: {CUT_WHERE.get(name, '')}", fontsize=10)
        ax.legend(fontsize=8)
    fig.tight_layout()
    save_figure(fig, path, dpi=110)
    plt.close(fig)


def main(argv=None):
    ap = argparse.ArgumentParser(description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter)
    ap.add_argument("--out", required=True)
    ap.add_argument("cases", nargs="+")
    a = ap.parse_args(argv)
    os.makedirs(a.out, exist_ok=True)
    results = [evaluate(c) for c in a.cases]
    ok = True
    with atomic_open(os.path.join(a.out, "pitot.csv"), newline="") as f:
        w = csv.writer(f)
        w.writerow(["case", "rpm", "quantity", "location", "computed_m_per_s", "ref_low", "ref_high", "pass"])
        for res in results:
            for r in res["rows"]:
                w.writerow([os.path.basename(res["case"]), f"{r['rpm']:g}", r["quantity"], r["location"],
                            f"{r['computed']:.3f}", f"{r['low']:.3f}", f"{r['high']:.3f}", r["pass"]])
    print(f"{'rpm':>6} {'quantity':16s} {'location':36s} {'computed':>9} {'band':>15}  verdict")
    for res in results:
        for r in res["rows"]:
            print(f"{r['rpm']:6g} {r['quantity']:16s} {r['location']:36s} {r['computed']:9.2f} "
                  f"{r['low']:6.1f} - {r['high']:5.1f}  {'pass' if r['pass'] else 'FAIL'}")
        pc = res["speed_percentiles"]
        print(f"{res['rpm']:6g} |U| volume percentiles: " + ", ".join(f"{k} {v:.1f}" for k, v in pc.items())
              + f" m/s (tip speed {res['tip_speed']:.1f}); largest cell {res['max_cell_speed']:.1f} m/s at "
              + "(" + ", ".join(f"{x:.4f}" for x in res["max_location"]) + ")")
        print(f"{res['rpm']:6g} convergence: {res['status']} ({res['iterations']} it); pipe section mean "
              f"{res['pipe_bulk_velocity']:.2f} m/s over {res['pipe_bulk_cells']} cells, centre-line probe "
              f"{res['pipe_axial_velocity']:.2f} m/s along the pipe "
              f"({'forward' if res['circulates_forward'] else 'BACKWARDS'})")
        ok &= res["status"] == "converged" and res["circulates_forward"]
    n_pass = sum(r["pass"] for res in results for r in res["rows"])
    n_all = sum(len(res["rows"]) for res in results)
    summary = {"cases": [{k: v for k, v in res.items() if k != "case"} | {"case": os.path.basename(res["case"])}
                         for res in results], "bands_met": n_pass, "bands": n_all}
    with atomic_open(os.path.join(a.out, "pitot.json")) as f:
        json.dump(summary, f, indent=1)
    print("pitot: " + "; ".join(f"{res['rpm']:g} rpm: " + ", ".join(
        f"{short_name(r)} {r['computed']:.1f} {'pass' if r['pass'] else 'FAIL'}" for r in res["rows"])
        for res in results) + f" -- {n_pass} of {n_all} reference bands met")
    plot(results, os.path.join(a.out, "pitot.png"))
    plot_profiles(results, os.path.join(a.out, "radial_profiles.png"))
    plot_convergence(results, os.path.join(a.out, "convergence.png"))
    if len({r["rpm"] for r in results}) > 1:      # a speed sweep, not a mesh study
        scaling(results, a.out)
    return 0 if ok else 4


def scaling(results, out):
    """Speed vs rpm for each quantity: linear fit through the origin and R^2."""
    rpms = [r["rpm"] for r in results]
    q = [(row["quantity"], row["location"]) for row in results[0]["rows"]]
    lines = []
    with atomic_open(os.path.join(out, "rpm_scaling.csv"), newline="") as f:
        w = csv.writer(f)
        w.writerow(["quantity", "location"] + [f"{x:g}" for x in rpms] + ["slope_m_per_s_per_krpm", "R2"])
        for i, key in enumerate(q):
            ys = [res["rows"][i]["computed"] for res in results]
            a, r2 = fit_through_origin(rpms, ys)
            w.writerow(list(key) + [f"{y:.3f}" for y in ys] + [f"{a * 1000:.4f}", f"{r2:.5f}"])
            lines.append((key, ys, a, r2))
            print(f"scaling {key[0]:16s} {key[1]:36s} " + " ".join(f"{y:7.2f}" for y in ys)
                  + f"  slope {a * 1000:.3f} m/s per 1000 rpm, R2 {r2:.4f}")
    import matplotlib
    matplotlib.use("Agg")
    import matplotlib.pyplot as plt
    fig, ax = plt.subplots(figsize=(6, 4.5))
    for j, (key, ys, a, r2) in enumerate(lines):
        ax.plot(rpms, ys, "o", color=f"C{j}", label=f"{key[0]} ({key[1]}), R²={r2:.3f}")
        ax.plot([0, max(rpms)], [0, a * max(rpms)], "-", color=f"C{j}", lw=0.8)
    ax.set_xlabel("rotor speed (rpm)")
    ax.set_ylabel("air speed (m/s)")
    ax.legend(fontsize=7)
    fig.tight_layout()
    save_figure(fig, os.path.join(out, "rpm_scaling.png"), dpi=110)
    plt.close(fig)


if __name__ == "__main__":
    sys.exit(run_stage(main))
