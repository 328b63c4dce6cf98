#!/usr/bin/python3
"""The oscillating sector in the lab frame (walls moved by move/mesh riggle) against the
container frame (static walls, fix frame/rotating): the same beds at several frequencies
and seeds; per frequency and frame the mean and scatter over the seeds of the heap
asymmetry A, the swing S, the fluctuation energy and (binary) the final concentration
standard deviation; the two frames agree where the difference of their means is within
twice its standard error from the seeds' scatter. Also the throughput of each frame.

Usage: sector_frame_study.py --out DIR [freqs=1.5,2.6,3.5 seeds=3 jobs=2] [sector key=value ...]
"""
import argparse
import csv
import math
import os
import sys

import fcrit  # noqa: E402
from drycoat.params import Param, ParamError, ParamSet
from drycoat.fileio import atomic_open, run_stage, write_json_atomic
HERE = os.path.dirname(os.path.abspath(__file__))

sector = fcrit.sector
PARAMS = ParamSet("frame-study", [
    Param("freqs", [1.5, 2.6, 3.5], "Hz", "oscillation frequencies", sector.PARAMS.params["f"].range, kind="floats"),
    Param("seeds", 3, "-", "seeds per frequency and frame (the scatter)", (2, 20)),
    Param("jobs", sector.CORES, "-", "runs at once (one core each; at most the cores)", (1, sector.CORES)),
])
SECTOR_PARAMS = sector.PARAMS.without("f", "seed", "frame")
QUANTITIES = ("asymmetry_deg", "swing_deg", "mean_e_trans", "mean_e_trans_rel", "gyration_radius_end_m", "conc_std_end")


def stats(xs):
    xs = [x for x in xs if x is not None]
    if not xs:
        return None, None
    m = sum(xs) / len(xs)
    s = math.sqrt(sum((x - m) ** 2 for x in xs) / (len(xs) - 1)) if len(xs) > 1 else 0.0
    return m, s


def main(argv=None):
    import sector_diagnostics  # numpy: imported where used, so that the scene loads before setup
    ap = argparse.ArgumentParser(description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter)
    ap.add_argument("--out", required=True)
    ap.add_argument("--skip-cycles", type=int, default=1)
    ap.add_argument("params", nargs="*")
    a = ap.parse_args(argv)
    try:
        o = PARAMS.parse([x for x in a.params if x.partition("=")[0] in PARAMS])
        q = SECTOR_PARAMS.parse([x for x in a.params if x.partition("=")[0] not in PARAMS])
        for f in o["freqs"]:
            sector.check(dict(q, f=f, seed=1, frame="lab"))
    except ParamError as e:
        print(f"frame-study: {e}", file=sys.stderr)
        return 2
    args = SECTOR_PARAMS.args(q)
    tasks = []
    for f in o["freqs"]:
        for frame in ("lab", "container"):
            for seed in range(1, o["seeds"] + 1):
                tasks.append((os.path.join(a.out, f"f{f:g}-{frame}-seed{seed}"),
                              [f"f={f:.6g}", f"frame={frame}", f"seed={seed}"] + args))
    os.makedirs(a.out, exist_ok=True)
    codes = fcrit.run_many(o["jobs"], tasks)
    bad = [out for out, c in codes.items() if c != 0]
    if bad:
        print(f"frame-study: {len(bad)} runs failed: {', '.join(bad)} (see their .log)", file=sys.stderr)
        return 3
    res = {}
    for out, targs in tasks:
        s = sector_diagnostics.analyse(out, skip_cycles=a.skip_cycles, plots=False)
        f, frame = float(targs[0][2:]), targs[1][6:]
        res.setdefault((f, frame), []).append(s)
    rows, ok_all = [], True
    print(f"{'f (Hz)':>7} {'quantity':14s} {'lab mean +- sd':>24} {'container mean +- sd':>24} "
          f"{'diff / 2 SE':>12}  verdict")
    for f in o["freqs"]:
        for qn in QUANTITIES:
            lab = stats([s.get(qn) for s in res[(f, "lab")]])
            con = stats([s.get(qn) for s in res[(f, "container")]])
            if lab[0] is None or con[0] is None:
                continue
            se = math.sqrt((lab[1] ** 2 + con[1] ** 2) / o["seeds"])
            ratio = abs(lab[0] - con[0]) / (2 * se) if se > 0 else (0.0 if lab[0] == con[0] else float("inf"))
            ok = ratio <= 1.0
            ok_all &= ok
            rows.append({"f_Hz": f, "quantity": qn, "lab_mean": lab[0], "lab_sd": lab[1], "container_mean": con[0],
                         "container_sd": con[1], "diff_over_2se": ratio, "agree": ok})
            print(f"{f:7g} {qn:14s} {lab[0]:12.5g} +- {lab[1]:<9.3g} {con[0]:12.5g} +- {con[1]:<9.3g} {ratio:12.2f}  "
                  f"{'agree' if ok else 'DIFFER'}")
    rate = {fr: stats([s["particle_steps_per_s"] for (f, fr2), ss in res.items() if fr2 == fr for s in ss])[0]
            for fr in ("lab", "container")}
    print(f"throughput (mean over the runs, one core each, {o['jobs']} at once): lab {rate['lab'] / 1e6:.2f} M, "
          f"container {rate['container'] / 1e6:.2f} M particle-steps/s, ratio {rate['container'] / rate['lab']:.2f}")
    with atomic_open(os.path.join(a.out, "frame_study.csv"), newline="") as fh:
        w = csv.DictWriter(fh, fieldnames=list(rows[0]))
        w.writeheader()
        w.writerows(rows)
    write_json_atomic(os.path.join(a.out, "frame_study.json"),
                      {"rows": rows, "throughput": rate, "all_agree": ok_all}, indent=1)
    differ = [f"{r['quantity']} at {r['f_Hz']:g} Hz" for r in rows if not r["agree"]]
    print(f"frame-study: the frames agree on {len(rows) - len(differ)} of {len(rows)} quantities within twice the "
          f"standard error of {o['seeds']} seeds" + (f"; they DIFFER on {', '.join(differ)}" if differ else ""))
    return 0 if ok_all else 4


if __name__ == "__main__":
    sys.exit(run_stage(main))
