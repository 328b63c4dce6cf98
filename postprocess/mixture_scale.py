#!/usr/bin/python3
"""Scale study of the mixture at constant blade-tip speed (thesis section 5.4 with one
particle fraction): the mixture cases of openfoam-cases/mixture.py at several device scales
(rpm = rpm_1x / scale, every time scaled with the size), compared in normalised coordinates
along the geometry's radial cuts, time-averaged over each case's window:

  s / L                         position along the cut over its length
  |UMean| / U_tip               speed
  pMean / (rho_m U_tip^2)       pressure (Pa over the mixture's dynamic pressure scale)
  sqrt(2 kMean / 3) / U_tip     turbulence intensity
  alphaMean / alpha             particle fraction over its start value (cases with particles)

Each case is compared with the 1x case of the same particle fraction (largest and rms
difference along each cut; scale_study.departure), and its blade-region, centre and pipe
speeds over U_tip with the 1x case's. Cases of fraction 0 (the air alone on the same
castellated mesh, the scene's spin-ups) are compared among themselves the same way.

Usage: mixture_scale.py --out DIR CASE [CASE ...]
Writes DIR/mixture_scale.json, DIR/mixture_scale.md, DIR/mixture_scale.png.
Exits 4 when a case is flagged (not statistically steady), 3 when one failed.
"""
import argparse
import math
import os
import sys

import mixture_study  # noqa: E402
from scale_study import CUTS, departure  # noqa: E402
from drycoat.fileio import run_stage, save_figure, write_json_atomic, write_text_atomic

QUANTITIES = ("speed", "pressure", "intensity", "alpha")
LABELS = {"speed": "|UMean| / U_tip", "pressure": "pMean / (ρ_m U_tip²)", "intensity": "√(2 kMean/3) / U_tip",
          "alpha": "alphaMean / α"}


def normalised(c):
    p = c["rec"]["mixture"]
    tip = c["rec"]["tip_speed_m_per_s"]
    rho_m = p["alpha"] * p["rho_p"] + (1 - p["alpha"]) * p["rho_air"]
    out = {}
    for cut in CUTS:
        length, u, sc = mixture_study.read_cut(c, cut)
        out[cut] = {"s": [x / length for x in u["distance"]], "speed": [x / tip for x in mixture_study.mean_speed(u)],
                    "pressure": [x / (rho_m * tip ** 2) for x in sc["pMean"]],
                    "intensity": [math.sqrt(2 * max(k, 0.0) / 3) / tip for k in sc["kMean"]],
                    "alpha": [x / p["alpha"] for x in sc["alpha.particlesMean"]] if p["alpha"] > 0 else None}
    return out


def main(argv=None):
    ap = argparse.ArgumentParser(description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter)
    ap.add_argument("--out", required=True)
    ap.add_argument("cases", nargs="+")
    a = ap.parse_args(argv)
    cases = [mixture_study.load(c) for c in a.cases]
    failed = [c for c in cases if c["res"]["status"] not in ("steady", "not-steady")]
    for c in failed:
        print(f"mixture_scale: {c['case']}: {c['res']['status']} ({c['res'].get('reason')})", file=sys.stderr)
    if failed:
        return 3
    for c in cases:
        c["scale"] = c["rec"]["geometry"]["scale"]
        c["tip"] = c["rec"]["tip_speed_m_per_s"]
        c["profiles"] = normalised(c)
        c["summary"] = mixture_study.summarise(c)
        c["reynolds"] = c["tip"] * c["rec"]["regions"]["tip_radius"] / c["rec"]["mixture"]["nu_air"]
    tips = [c["tip"] for c in cases]
    if max(tips) - min(tips) > 1e-9 * max(tips):
        print("mixture_scale: the cases' tip speeds differ: this compares cases at constant tip speed", file=sys.stderr)
        return 2
    groups = {}
    for c in sorted(cases, key=lambda c: (c["alpha"], c["scale"])):
        groups.setdefault(c["alpha"], []).append(c)
    rows, lines = [], ["# Mixture scale study at constant tip speed", "",
                       f"U_tip = {tips[0]:.2f} m/s. Departures from the 1x case of the same particle fraction, "
                       "normalised; largest / rms along each cut.", ""]
    for alpha, group in groups.items():
        ref = next((c for c in group if c["scale"] == 1.0), None)
        if ref is None:
            print(f"mixture_scale: no 1x case at particle fraction {alpha:g}", file=sys.stderr)
            return 2
        lines += [f"## α = {alpha:g}", "",
                  "| scale | rpm | Re | cells | steps | solver s | verdict | y+ mean chamber / "
                  "rotor | blade, centre, pipe |U|/U_tip | " + " | ".join(f"{q} {cut}" for cut in CUTS
                                                                         for q in QUANTITIES
                                                                         if alpha > 0 or q != "alpha")
                  + " |", "|" + "---|" * (9 + len(CUTS) * (len(QUANTITIES) - (alpha == 0))) + ""]
        for c in group:
            s = c["summary"]
            yp = c["res"].get("y_plus", {})
            deps = {}
            for cut in CUTS:
                for q in QUANTITIES:
                    if c["profiles"][cut][q] is None:
                        continue
                    deps[f"{q} {cut}"] = departure({"s": ref["profiles"][cut]["s"], "q": ref["profiles"][cut][q]},
                                                   {"s": c["profiles"][cut]["s"], "q": c["profiles"][cut][q]})
            speeds = [s["speed_blade"] / c["tip"], s["speed_centre"] / c["tip"], s["speed_pipe"] / c["tip"]]
            rows.append({"alpha": alpha, "scale": c["scale"], "rpm": c["rec"]["mixture"]["rpm"],
                         "reynolds": c["reynolds"], "cells": s["cells"], "steps": s["steps"],
                         "solver_wall_s": s["solver_wall_s"], "status": s["status"], "y_plus": yp,
                         "speeds_over_tip": speeds, "departures": deps, "case": c["case"]})
            dep = " | ".join("—" if c is ref else f"{mx:+.3f} / {rms:.3f}" for mx, rms in deps.values())
            lines.append(f"| {c['scale']:g} | {rows[-1]['rpm']:.6g} | {c['reynolds']:.3g} | {s['cells']} "
                         f"| {s['steps']} "
                         f"| {s['solver_wall_s']:.0f} | {s['status']} | "
                         f"{yp.get('chamber', {}).get('mean', float('nan')):.0f} / "
                         f"{yp.get('rotor', {}).get('mean', float('nan')):.0f} | "
                         + ", ".join(f"{x:.3f}" for x in speeds) + f" | {dep} |")
        lines.append("")
    os.makedirs(a.out, exist_ok=True)
    write_text_atomic(os.path.join(a.out, "mixture_scale.md"), "\n".join(lines) + "\n")
    write_json_atomic(os.path.join(a.out, "mixture_scale.json"),
                      {"rows": rows, "profiles": {c["case"]: c["profiles"] for c in cases}}, indent=1)
    plot(groups, os.path.join(a.out, "mixture_scale.png"))
    print("\n".join(lines))
    flagged = [c for c in cases if c["res"]["status"] != "steady"]
    for c in flagged:
        print(f"mixture_scale: FLAGGED {c['case']}: {c['res']['reason']}")
    return 4 if flagged else 0


def plot(groups, path):
    import matplotlib
    matplotlib.use("Agg")
    import matplotlib.pyplot as plt
    fig, axs = plt.subplots(len(QUANTITIES), len(CUTS), figsize=(11, 12), sharex=True, squeeze=False)
    k = 0
    for alpha, group in groups.items():
        for c in group:
            for j, cut in enumerate(CUTS):
                for i, q in enumerate(QUANTITIES):
                    pr = c["profiles"][cut]
                    if pr[q] is not None:
                        axs[i][j].plot(pr["s"], pr[q], color=f"C{k}", lw=1.1,
                                       ls="-" if alpha > 0 else "--",
                                       label=f"α {alpha:g}, {c['scale']:g}x, Re {c['reynolds']:.2g}")
            k += 1
    for j, cut in enumerate(CUTS):
        axs[0][j].set_title(cut.replace("_", " "))
        axs[-1][j].set_xlabel("s / L along the cut")
        for i, q in enumerate(QUANTITIES):
            axs[i][0].set_ylabel(LABELS[q])
            axs[i][j].grid(alpha=0.3)
    axs[0][0].legend(fontsize=7)
    fig.suptitle("mixture at constant tip speed, normalised (time-averaged)")
    fig.tight_layout()
    save_figure(fig, path, dpi=110)
    plt.close(fig)


if __name__ == "__main__":
    sys.exit(run_stage(main))
