#!/usr/bin/python3
"""Error against run time for the oscillating sector: the same run with 10, 20 and 50
steps per contact (and optionally 10x stiffness), concurrently; prints the heap
asymmetry, the mean fluctuation energy, the final mixing index (binary) and the wall
time of each, and the change relative to the finest step.

Usage: sector_timestep_study.py --out DIR [--spc 10,20,50] [--stiff] [sector key=value ...]
"""
import argparse
import csv
import os
import sys

import fcrit  # noqa: E402
from drycoat.params import Param, ParamError, ParamSet
from drycoat.fileio import atomic_open, read_json, run_stage
HERE = os.path.dirname(os.path.abspath(__file__))

PARAMS = ParamSet("dt-study", [
    Param("jobs", fcrit.sector.CORES, "-", "runs at once (one core each; at most the cores)", (1, fcrit.sector.CORES)),
])
SECTOR_PARAMS = fcrit.sector.PARAMS.without("steps_per_contact")


def main(argv=None):
    import sector_diagnostics  # numpy: imported where used, so that the scene loads before setup
    ap = argparse.ArgumentParser(description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter)
    ap.add_argument("--out", required=True)
    ap.add_argument("--spc", default="10,20,50")
    ap.add_argument("--stiff", action="store_true", help="add a run at 10x stiffness (20 steps per contact)")
    ap.add_argument("--skip-cycles", type=int, default=1)
    ap.add_argument("params", nargs="*", help="jobs=N and sector parameters (bed=..., f=...)")
    a = ap.parse_args(argv)
    try:
        mine = PARAMS.parse([x for x in a.params if x.partition("=")[0] in PARAMS])
        q = SECTOR_PARAMS.parse([x for x in a.params if x.partition("=")[0] not in PARAMS])
        fcrit.sector.check(dict(q, steps_per_contact=10))
    except ParamError as e:
        print(f"sector-dt: {e}", file=sys.stderr)
        return 2
    a.jobs = mine["jobs"]
    a.params = SECTOR_PARAMS.args(q)
    os.makedirs(a.out, exist_ok=True)
    cases = [(f"spc{n}", [f"steps_per_contact={n}"]) for n in (int(x) for x in a.spc.split(","))]
    if a.stiff:
        cases.append(("stiff10x", ["steps_per_contact=20", "stiffness_scale=10"]))
    tasks = [(os.path.join(a.out, name), extra + a.params) for name, extra in cases]
    codes = fcrit.run_many(a.jobs, tasks)
    rows = []
    for (name, _), (out, _) in zip(cases, tasks):
        if codes[out] != 0:
            rows.append({"case": name, "status": f"FAILED (exit {codes[out]}), see {out}.log"})
            continue
        try:
            s = sector_diagnostics.analyse(out, skip_cycles=a.skip_cycles, plots=False)
        except sector_diagnostics.SectorRunError as e:
            rows.append({"case": name, "status": f"FAILED: {e}"})
            continue
        rec = read_json(os.path.join(out, "sector.json"))
        rows.append({"case": name, "status": "ok", "dt_s": rec["dt"], "wall_s": rec["wall_s"],
                     "asymmetry_deg": s["asymmetry_deg"], "mean_e_trans": s["mean_e_trans"],
                     "conc_std_end": s.get("conc_std_end"), "particle_steps_per_s": rec["particle_steps_per_s"]})
    ok = [r for r in rows if r["status"] == "ok" and r["case"].startswith("spc")]
    ref = min(ok, key=lambda r: r["dt_s"]) if ok else None
    if ref is None:
        print("sector-dt: no run finished; nothing to compare", file=sys.stderr)
        return 3
    # binary beds: the mixing curve (mean large-particle concentration per dump) against
    # the finest step's, as an rms difference over the run
    curves = {}
    for (name, _), (out, _) in zip(cases, tasks):
        ts = os.path.join(out, "report", "timeseries.csv")
        if os.path.exists(ts):
            with open(ts) as fh:
                curves[name] = [float(r["conc_mean"]) for r in csv.DictReader(fh) if r.get("conc_mean")]
    for r in rows:
        mine, finest = curves.get(r["case"]), curves.get(ref["case"])
        if r["status"] == "ok" and mine and finest:
            n = min(len(mine), len(finest))
            r["mixing_curve_rms_diff"] = (sum((x - y) ** 2 for x, y in zip(mine[:n], finest[:n])) / n) ** 0.5
    print(f"{'case':10s} {'dt (s)':>10} {'wall (s)':>9} {'A (deg)':>9} {'dA':>8} {'E_fluct':>10} {'dE/E':>7}  status")
    for r in rows:
        if r["status"] != "ok":
            print(f"{r['case']:10s} {r['status']}")
            continue
        dA = r["asymmetry_deg"] - ref["asymmetry_deg"]
        dE = (r["mean_e_trans"] - ref["mean_e_trans"]) / ref["mean_e_trans"]
        r.update(dA_deg=dA, dE_rel=dE)
        mix = f"  mixing curve rms diff {r['mixing_curve_rms_diff']:.4f}" if "mixing_curve_rms_diff" in r else ""
        print(f"{r['case']:10s} {r['dt_s']:10.3g} {r['wall_s']:9.0f} {r['asymmetry_deg']:9.3f} {dA:8.3f} "
              f"{r['mean_e_trans']:10.4g} {dE:7.3f}  ok{mix}")
    with atomic_open(os.path.join(a.out, "timestep_study.csv"), newline="") as fh:
        keys = sorted({k for r in rows for k in r})
        w = csv.DictWriter(fh, fieldnames=keys)
        w.writeheader()
        w.writerows(rows)
    return 0 if all(r["status"] == "ok" for r in rows) else 3


if __name__ == "__main__":
    sys.exit(run_stage(main))
