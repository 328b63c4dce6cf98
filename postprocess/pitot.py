#!/usr/bin/python3
"""Pitot-tube regression of the hybridizer air field against the thesis.

For each case folder (written by openfoam-cases/airflow.py) the computed values are
compared with the reference bands of reference/air_reference.csv (thesis text,
5000 rpm). At other speeds the bands are scaled by rpm/5000: the thesis states that
the air speeds grow linearly with rpm (constant-tip-speed similarity).

  quantity            computed as
  max_air_speed       max |U| in the domain (fieldMinMax, last iteration)
  air_speed (blades)  mean |U| of the six blade-region probes (mid-depth, between blades)
  mean_air_speed pipe |U| at the pitot probe in the middle of the pipe's return leg
  near pipe exit      |U| at the chamber-centre probe, in front of the hub

It also checks that the air circulates the right way (out of the tangential port,
back into the front-cover centre: U . d > 0 at the pipe probe) and, with several
rpm, fits speed = a * rpm through the origin (linear scaling) and reports R^2.

Writes pitot.csv, pitot.png (and rpm_scaling.csv/.png with several rpm) in --out.
Exit status 4 if a case did not converge or the air circulates backwards.
"""
import argparse
import csv
import json
import math
import os
import sys

HERE = os.path.dirname(os.path.abspath(__file__))
REFERENCE = os.path.join(HERE, "reference", "air_reference.csv")
REF_RPM = 5000.0


def read_reference(path=REFERENCE):
    rows = []
    with open(path) as f:
        for row in csv.reader(line for line in f if not line.startswith("#")):
            if row:
                rows.append({"quantity": row[0], "location": row[1], "rpm": float(row[2]),
                             "low": float(row[3]), "high": float(row[4]), "source": row[5]})
    return rows


def band_at(ref_row, rpm):
    """Reference band scaled linearly with rpm (thesis: speeds grow linearly with rpm)."""
    f = rpm / ref_row["rpm"]
    return ref_row["low"] * f, ref_row["high"] * f


def read_max_speed(case):
    """Max |U| and its location from fieldMinMax (last line). Line layout:
    time field min (x y z) [proc] max (x y z) [proc]"""
    path = os.path.join(case, "postProcessing", "speedRange", "0", "fieldMinMax.dat")
    last = None
    for line in open(path):
        if line.strip() and not line.startswith("#"):
            last = line
    return parse_minmax_line(last)


def parse_minmax_line(line):
    import re
    m = re.match(r"\s*(\S+)\s+(\S+)\s+(\S+)\s+\(([^)]*)\)\s*(?:\S+\s+)?(\S+)\s+\(([^)]*)\)", line)
    if not m:
        raise ValueError(f"unexpected fieldMinMax line: {line!r}")
    return float(m.group(5)), tuple(float(v) for v in m.group(6).split())


def read_probe_vectors(case):
    path = os.path.join(case, "postProcessing", "probes", "0", "U")
    last = None
    for line in open(path):
        if line.strip() and not line.startswith("#"):
            last = line
    nums = [float(x) for x in last.replace("(", " ").replace(")", " ").split()]
    row = nums[1:]
    return [row[i:i + 3] for i in range(0, len(row), 3)]


def mag(v):
    return math.sqrt(sum(c * c for c in v))


def evaluate(case, ref=None):
    """Computed quantities of one case with reference bands and verdicts."""
    ref = ref or read_reference()
    conv = json.load(open(os.path.join(case, "convergence.json")))
    rpm = conv["rpm"]
    names = conv["probe_names"]
    U = dict(zip(names, read_probe_vectors(case)))
    blade = [mag(U[n]) for n in names if n.startswith("blade_region")]
    umax, where = read_max_speed(case)
    computed = {
        ("max_air_speed", "chamber (near blades / outer wall)"): umax,
        ("air_speed", "chamber (blade region)"): sum(blade) / len(blade),
        ("mean_air_speed", "recirculation pipe (pitot)"): mag(U["pipe_mid"]),
        ("air_speed", "near pipe exit into chamber"): mag(U["chamber_centre"]),
    }
    rows = []
    for r in ref:
        key = (r["quantity"], r["location"])
        if key not in computed:
            continue
        lo, hi = band_at(r, rpm)
        v = computed[key]
        rows.append({"rpm": rpm, "quantity": r["quantity"], "location": r["location"], "computed": v,
                     "low": lo, "high": hi, "pass": lo <= v <= hi, "source": r["source"]})
    d = conv["pipe_direction"]
    along = sum(a * b for a, b in zip(U["pipe_mid"], d))
    return {"case": case, "rpm": rpm, "status": conv["status"], "iterations": conv["iterations"],
            "rows": rows, "pipe_axial_velocity": along, "circulates_forward": along > 0,
            "max_location": where, "tip_speed": None}


def fit_through_origin(x, y):
    """Least squares y = a x; returns a and R^2 (about the mean)."""
    a = sum(xi * yi for xi, yi in zip(x, y)) / sum(xi * xi for xi in x)
    ybar = sum(y) / len(y)
    ss_res = sum((yi - a * xi) ** 2 for xi, yi in zip(x, y))
    ss_tot = sum((yi - ybar) ** 2 for yi in y) or 1e-300
    return a, 1 - ss_res / ss_tot


def plot(results, path):
    import matplotlib
    matplotlib.use("Agg")
    import matplotlib.pyplot as plt
    labels = [f"{r['quantity']}\n{r['location']}" for r in results[0]["rows"]]
    fig, ax = plt.subplots(figsize=(10, 5))
    w = 0.8 / len(results)
    for j, res in enumerate(results):
        for i, row in enumerate(res["rows"]):
            x = i + (j - (len(results) - 1) / 2) * w
            ax.add_patch(matplotlib.patches.Rectangle((x - w / 2, row["low"]), w, row["high"] - row["low"],
                                                      color="0.85", zorder=0))
            ax.plot(x, row["computed"], "o" if row["pass"] else "x", color=f"C{j}", ms=8,
                    label=f"{res['rpm']:g} rpm" if i == 0 else None)
    ax.set_xticks(range(len(labels)))
    ax.set_xticklabels(labels, fontsize=7)
    ax.set_ylabel("air speed (m/s)")
    ax.set_title("drycoat air field vs thesis (grey: reference band, scaled with rpm)")
    ax.legend()
    fig.tight_layout()
    fig.savefig(path, dpi=110)
    plt.close(fig)


def read_line(case, name):
    """Latest radial line sample: (distance, |U|) from postProcessing/radialLines."""
    base = os.path.join(case, "postProcessing", "radialLines")
    if not os.path.isdir(base):
        return None
    t = max(os.listdir(base), key=float)
    path = os.path.join(base, t, f"{name}_U.csv")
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


def plot_profiles(results, path):
    """|U| along the radial cuts (mid depth between blades; in front of the hub), scaled
    by the tip speed so that rpm can be compared (the thesis: profiles barely change)."""
    import matplotlib
    matplotlib.use("Agg")
    import matplotlib.pyplot as plt
    fig, axs = plt.subplots(1, 2, figsize=(10, 4))
    for ax, name in zip(axs, ("radial_mid_depth", "radial_front")):
        for j, res in enumerate(results):
            line = read_line(res["case"], name)
            if line:
                ax.plot(line[0], line[1], color=f"C{j}", label=f"{res['rpm']:g} rpm")
        ax.set_xlabel("distance along the cut (m)")
        ax.set_ylabel("|U| (m/s)")
        ax.set_title(name.replace("_", " "))
        ax.legend(fontsize=7)
    fig.tight_layout()
    fig.savefig(path, dpi=110)
    plt.close(fig)


def main(argv=None):
    ap = argparse.ArgumentParser(description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter)
    ap.add_argument("--out", required=True)
    ap.add_argument("cases", nargs="+")
    a = ap.parse_args(argv)
    os.makedirs(a.out, exist_ok=True)
    results = [evaluate(c) for c in a.cases]
    ok = True
    with open(os.path.join(a.out, "pitot.csv"), "w", newline="") as f:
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
        print(f"{res['rpm']:6g} convergence: {res['status']} ({res['iterations']} it); pipe axial velocity "
              f"{res['pipe_axial_velocity']:.2f} m/s ({'forward' if res['circulates_forward'] else 'BACKWARDS'})")
        ok &= res["status"] == "converged" and res["circulates_forward"]
    n_pass = sum(r["pass"] for res in results for r in res["rows"])
    n_all = sum(len(res["rows"]) for res in results)
    print(f"pitot: {n_pass} of {n_all} reference bands met")
    plot(results, os.path.join(a.out, "pitot.png"))
    plot_profiles(results, os.path.join(a.out, "radial_profiles.png"))
    if len({r["rpm"] for r in results}) > 1:      # a speed sweep, not a mesh study
        scaling(results, a.out)
    return 0 if ok else 4


def scaling(results, out):
    """Speed vs rpm for each quantity: linear fit through the origin and R^2."""
    rpms = [r["rpm"] for r in results]
    q = [(row["quantity"], row["location"]) for row in results[0]["rows"]]
    lines = []
    with open(os.path.join(out, "rpm_scaling.csv"), "w", newline="") as f:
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
    fig.savefig(os.path.join(out, "rpm_scaling.png"), dpi=110)
    plt.close(fig)


if __name__ == "__main__":
    sys.exit(main())
