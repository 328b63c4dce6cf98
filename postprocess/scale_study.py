#!/usr/bin/python3
"""Scale study of the air field at constant blade-tip speed (thesis section 5.4): the
device with every length multiplied by `scale` (0.2x, 1x, 5x by default), the rotor speed
set so that U_tip = Omega R_tip is the 1x device's (openfoam-cases/airflow.rpm_for_scale),
the mesh sizes fractions of the casing radius (the same cells per length relative to size).

For each case (written by openfoam-cases/airflow.py) it reads the latest radial line
samples (radial_mid_depth: between two blades at mid depth; radial_front: in front of the
hub) and compares, in normalised coordinates,

  s / L                position along the cut over the cut's length (the cuts scale too)
  |U| / U_tip          speed
  p / U_tip^2          kinematic pressure (simpleFoam's p, relative to the reference point)
  I = sqrt(2k/3)/U_tip turbulence intensity

with the 1x case: the largest and the rms difference along each cut, and the pitot
quantities (postprocess/pitot.py) over U_tip. Also reported per case: the Reynolds number
Re = U_tip R_tip / nu, and y+ of the first cell on each wall patch (k-epsilon standard
wall functions are built for 30 < y+ < 300; outside, the wall shear they give departs
from the log law's, which is where scale effects enter a RANS model at constant tip speed:
at fixed U_tip, Re and y+ grow with the size).

Writes scale_study.csv (profiles), scale_departures.csv, scale_study.json,
scale_profiles.png in --out. Exit status 4 if a case did not converge.
Usage: scale_study.py --out DIR CASE [CASE ...]   (one case must be at scale 1)
"""
import argparse
import csv
import json
import math
import os
import sys

from drycoat.fileio import atomic_open, read_json, run_stage, save_figure

HERE = os.path.dirname(os.path.abspath(__file__))
import pitot  # noqa: E402

CUTS = ("radial_mid_depth", "radial_front")
QUANTITIES = ("speed", "pressure", "intensity")
LABELS = {"speed": "|U| / U_tip", "pressure": "p / U_tip²  (kinematic)", "intensity": "√(2k/3) / U_tip"}


def read_csv_columns(path):
    with open(path) as f:
        head = next(f).strip().split(",")
        rows = [[float(x) for x in line.split(",")] for line in f if line.strip()]
    return {h: [r[i] for r in rows] for i, h in enumerate(head)}


def normalised_profiles(case, tip_speed):
    """{cut: {"s": s/L, "speed", "pressure", "intensity"}} from the latest samples. The
    sets function object leaves out points outside the mesh (inside a blade), so s/L is
    taken from the sample's own distance over the cut's full length."""
    rec = read_json(os.path.join(case, "drycoat-case.json"))
    d = pitot.latest_line_dir(case)
    if d is None:
        raise SystemExit(f"scale_study: {case} has no radial line samples (postProcessing/radialLines)")
    out = {}
    for cut in CUTS:
        a, b = rec["regions"]["radial_cuts"][cut]
        length = math.dist(a, b)
        u = read_csv_columns(os.path.join(d, f"{cut}_U.csv"))
        sc = read_csv_columns(os.path.join(d, f"{cut}_k_p.csv"))
        if u["distance"] != sc["distance"]:
            raise SystemExit(f"scale_study: {case}: the U and k/p samples of {cut} are at different points")
        out[cut] = {"s": [x / length for x in u["distance"]],
                    "speed": [pitot.mag(v) / tip_speed for v in zip(u["U_0"], u["U_1"], u["U_2"])],
                    "pressure": [p / tip_speed ** 2 for p in sc["p"]],
                    "intensity": [math.sqrt(2 * max(k, 0.0) / 3) / tip_speed for k in sc["k"]]}
    return out


def spacing(xs):
    """The profile's sample spacing (the smallest step between samples)."""
    return min((b - a for a, b in zip(xs, xs[1:]) if b > a), default=0.0)


def interp(xs, ys, x, h=None):
    """Linear interpolation of the sampled profile at x; None outside its range or inside a
    gap (two neighbouring samples more than 1.5 sample spacings h apart: points the sets
    function object left out because they lie in a solid, a blade). h: spacing(xs)."""
    if not xs or x < xs[0] or x > xs[-1]:
        return None
    if len(xs) == 1:
        return ys[0]
    h = spacing(xs) if h is None else h
    for i in range(1, len(xs)):
        if xs[i] >= x:
            if xs[i] - xs[i - 1] > 1.5 * h:
                return None
            w = (x - xs[i - 1]) / (xs[i] - xs[i - 1]) if xs[i] > xs[i - 1] else 0.0
            return ys[i - 1] + w * (ys[i] - ys[i - 1])
    return ys[-1]


def departure(ref, other):
    """Largest and rms difference of other - ref at ref's sample positions where both exist."""
    h = spacing(other["s"])
    diffs = [v - r for x, r in zip(ref["s"], ref["q"]) if (v := interp(other["s"], other["q"], x, h)) is not None]
    if not diffs:
        return float("nan"), float("nan")
    return max(diffs, key=abs), math.sqrt(sum(d * d for d in diffs) / len(diffs))


def case_record(case):
    """What the case's own records say (no field read): scale, rpm, tip speed, Re, y+."""
    conv = read_json(os.path.join(case, "convergence.json"))
    rec = read_json(os.path.join(case, "drycoat-case.json"))
    u_tip = rec["tip_speed_m_per_s"]
    r_tip = rec["regions"]["tip_radius"]
    return {"case": case, "scale": rec["geometry"]["scale"], "rpm": rec["air"]["rpm"], "tip_speed": u_tip,
            "tip_radius": r_tip, "reynolds": u_tip * r_tip / rec["air"]["nu_air"], "cells": conv["cells"],
            "status": conv["status"], "iterations": conv["iterations"], "wall_s": conv["solver_wall_s"],
            # fields made before y+ was recorded have none: `airflow.py --reanalyse` adds it
            "y_plus": conv.get("y_plus") or {}}


def check_cases(cases):
    """Refuses a set without a 1x case, or whose tip speeds differ; returns the 1x case."""
    ref = [c for c in cases if c["scale"] == 1.0]
    if not ref:
        raise SystemExit("scale_study: one case must be at scale 1 (the reference the others are compared with); "
                         "scales given: " + ", ".join(f"{c['scale']:g}" for c in cases))
    tips = [c["tip_speed"] for c in cases]
    if max(tips) - min(tips) > 1e-9 * max(tips):
        raise SystemExit("scale_study: the cases' tip speeds differ (" + ", ".join(f"{t:.6g}" for t in tips)
                         + " m/s): this compares cases at constant tip speed")
    return ref[0]


def add_fields(c):
    pit = pitot.evaluate(c["case"])
    c["pitot"] = {f"{r['quantity']} ({r['location']})": r["computed"] / c["tip_speed"] for r in pit["rows"]}
    c["profiles"] = normalised_profiles(c["case"], c["tip_speed"])
    return c


def label(c, ref):
    return "1x remeshed" if c is not ref and abs(c["scale"] - 1.0) < 1e-3 else f"{c['scale']:g}x"


def finite_or_none(x):
    return x if isinstance(x, (int, float)) and math.isfinite(x) else None


def plot(cases, ref, path):
    import matplotlib
    matplotlib.use("Agg")
    import matplotlib.pyplot as plt
    fig, axs = plt.subplots(len(QUANTITIES), len(CUTS), figsize=(10, 9), sharex=True)
    for j, cut in enumerate(CUTS):
        for i, q in enumerate(QUANTITIES):
            ax = axs[i][j]
            for k, c in enumerate(cases):
                pr = c["profiles"][cut]
                ax.plot(pr["s"], pr[q], color=f"C{k}", lw=1.2,
                        label=f"{label(c, ref)}, {c['rpm']:.6g} rpm, Re {c['reynolds']:.2g}")
            ax.set_ylabel(LABELS[q])
            if i == 0:
                ax.set_title(cut.replace("_", " "))
            if i == len(QUANTITIES) - 1:
                ax.set_xlabel("s / L along the cut")
    axs[0][0].legend(fontsize=7)
    fig.suptitle("air field at constant tip speed, normalised (drycoat scale study)")
    fig.tight_layout()
    save_figure(fig, path, dpi=110)
    plt.close(fig)


def main(argv=None):
    ap = argparse.ArgumentParser(description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter)
    ap.add_argument("--out", required=True)
    ap.add_argument("cases", nargs="+")
    a = ap.parse_args(argv)
    os.makedirs(a.out, exist_ok=True)
    cases = sorted((case_record(c) for c in a.cases), key=lambda c: c["scale"])
    ref = check_cases(cases)
    for c in cases:
        add_fields(c)
    with atomic_open(os.path.join(a.out, "scale_study.csv"), newline="") as f:
        w = csv.writer(f)
        w.writerow(["scale", "rpm", "cut", "s_over_L", "speed_over_Utip", "p_over_Utip2", "intensity"])
        for c in cases:
            for cut in CUTS:
                pr = c["profiles"][cut]
                for row in zip(pr["s"], pr["speed"], pr["pressure"], pr["intensity"]):
                    w.writerow([f"{c['scale']:g}", f"{c['rpm']:g}", cut] + [f"{x:.6g}" for x in row])
    deps = []
    for c in cases:
        if c is ref:
            continue
        for cut in CUTS:
            for q in QUANTITIES:
                mx, rms = departure({"s": ref["profiles"][cut]["s"], "q": ref["profiles"][cut][q]},
                                    {"s": c["profiles"][cut]["s"], "q": c["profiles"][cut][q]})
                deps.append({"scale": c["scale"], "case": label(c, ref), "cut": cut, "quantity": q, "max_diff": mx,
                             "rms_diff": rms})
        for k, v in c["pitot"].items():
            r = ref["pitot"][k]
            deps.append({"scale": c["scale"], "case": label(c, ref), "cut": "pitot", "quantity": k, "max_diff": v - r,
                         "rms_diff": abs(v - r), "relative": (v - r) / r if r else float("nan")})
    with atomic_open(os.path.join(a.out, "scale_departures.csv"), newline="") as f:
        w = csv.writer(f)
        w.writerow(["scale", "case", "cut", "quantity", "largest_diff_vs_1x", "rms_diff_vs_1x", "relative"])
        for d in deps:
            w.writerow([f"{d['scale']:.6g}", d["case"], d["cut"], d["quantity"], f"{d['max_diff']:.5g}",
                        f"{d['rms_diff']:.5g}",
                        f"{d['relative']:.4g}" if "relative" in d else ""])
    print(f"{'scale':>6} {'rpm':>7} {'U_tip':>7} {'Re':>9} {'cells':>7} {'it':>5} {'status':>13}  "
          "y+ mean (min-max) per wall")
    for c in cases:
        yp = "; ".join(f"{k} {v['mean']:.1f} ({v['min']:.1f}-{v['max']:.1f})" for k, v in sorted(c["y_plus"].items()))
        yp = yp or "not recorded (airflow.py --reanalyse records it)"
        print(f"{c['scale']:6.6g} {c['rpm']:7.6g} {c['tip_speed']:7.2f} {c['reynolds']:9.3g} {c['cells']:7d} "
              f"{c['iterations']:5d} {c['status']:>13}  {yp}")
    print("\ndeparture from 1x (normalised): largest / rms difference along the cut; pitot quantities over U_tip"
          + ("; '1x remeshed' is what another mesh of the same device gives (the floor)"
             if any(d["case"] == "1x remeshed" for d in deps) else ""))
    for d in deps:
        rel = f"  ({100 * d['relative']:+.1f} %)" if "relative" in d else ""
        print(f"  {d['case']:>11s} {d['cut']:17s} {d['quantity']:44s} {d['max_diff']:+.4f} / {d['rms_diff']:.4f}{rel}")
    deps_json = [{k: finite_or_none(v) if isinstance(v, float) else v for k, v in d.items()} for d in deps]
    summary = {"cases": [{k: v for k, v in c.items() if k != "profiles"} for c in cases], "departures": deps_json}
    with atomic_open(os.path.join(a.out, "scale_study.json")) as f:
        json.dump(summary, f, indent=1)
    plot(cases, ref, os.path.join(a.out, "scale_profiles.png"))
    bad = [c for c in cases if c["status"] != "converged"]
    for c in bad:
        print(f"scale_study: the {c['scale']:g}x case did not converge ({c['status']}): its departures are not a "
              "scale effect alone", file=sys.stderr)
    return 4 if bad else 0


if __name__ == "__main__":
    sys.exit(run_stage(main))
