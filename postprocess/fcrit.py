#!/usr/bin/python3
"""Critical frequency of the oscillating sector: the frequency at which the heap is
symmetric and nearly stagnant, where the heap asymmetry A (sector_diagnostics.py)
changes sign.

Search: a sweep over `freqs`, then rounds of refinement inside the bracket where A
changes sign; each round runs `jobs` frequencies at once (runs are independent: one
core each), splitting the bracket into jobs + 1 parts. Reported: f_crit as the linear
interpolation of A = 0 inside the final bracket, with the bracket's half width as the
uncertainty (and the scatter of A per cycle shown in the plot).

Usage: fcrit.py --out DIR [freqs=1.5,2,2.5,3,3.5 rounds=2 jobs=2 skip_cycles=1] [sector key=value ...]
"""
import argparse
import csv
import os
import sys
import time

from drycoat import concurrent_runs
from drycoat import sector
from drycoat.params import Param, ParamError, ParamSet
from drycoat.fileio import atomic_open, run_stage, save_figure, write_json_atomic
HERE = os.path.dirname(os.path.abspath(__file__))
ROOT = os.path.dirname(HERE)

PY = "/usr/bin/python3"
F_RANGE = sector.PARAMS.params["f"].range
PARAMS = ParamSet("fcrit", [
    Param("freqs", [1.5, 2.0, 2.5, 3.0, 3.5], "Hz", "frequencies of the first sweep", F_RANGE, kind="floats",
          min_len=2),
    Param("rounds", 2, "-", "refinement rounds inside the bracket", (0, 20)),
    Param("jobs", sector.CORES, "-", "runs at once (one core each; at most the cores)", (1, sector.CORES)),
    Param("skip_cycles", 1, "-", "first cycles left out of the asymmetry", (0, 100)),
])
SECTOR_PARAMS = sector.PARAMS.without("f")


def parse_params(pairs):
    """fcrit's own key=value and the sector's (without f): two typed dicts."""
    mine = [x for x in pairs if x.partition("=")[0] in PARAMS]
    rest = [x for x in pairs if x.partition("=")[0] not in PARAMS]
    if any(x.startswith("f=") for x in rest):
        raise ParamError("f is what the search varies; give freqs instead")
    q = SECTOR_PARAMS.parse(rest)
    sector.check(dict(q, f=F_RANGE[0]))
    return PARAMS.parse(mine), q


def run_many(jobs, tasks):
    """tasks: list of (out_dir, [sector args]); runs dem/sector.py on them `jobs` at a time,
    reusing a run finished with the same parameters. Returns {out_dir: exit code}."""
    return concurrent_runs.run_many(jobs, tasks, os.path.join(ROOT, "dem/sector.py"),
                                    lambda out, args: concurrent_runs.finished(out, "sector.json",
                                                                               sector.parse_params(args)))


def freq_tag(f):
    """A frequency as its run is given it and its folder is named (6 digits): two frequencies
    with one tag are one run (issue 20: 2.00001 and 2.00004 Hz went to one folder f2.0000 at
    once and both rows reported one run's numbers)."""
    return f"{f:.6g}"


def asymmetry_at(out_root, freqs, jobs, sector_args, skip):
    """{frequency: diagnostics} of one run per distinct frequency (to freq_tag's digits)."""
    import sector_diagnostics  # numpy: imported where used, so that the scene loads before setup
    freqs = sorted({float(freq_tag(f)) for f in freqs})
    tasks = []
    for f in freqs:
        out = os.path.join(out_root, f"f{freq_tag(f)}")
        tasks.append((out, [f"f={freq_tag(f)}"] + sector_args))
    codes = run_many(jobs, tasks)
    res = {}
    for f, (out, _) in zip(freqs, tasks):
        if codes[out] != 0:
            raise RuntimeError(f"sector run at f = {f} failed (exit {codes[out]}); see {out}.log")
        s = sector_diagnostics.analyse(out, skip_cycles=skip, plots=True)
        res[f] = s
    return res


def theta0(o, sector_args):
    """The oscillation amplitude (deg) of the runs: the bed's, or theta0_deg if given."""
    q = SECTOR_PARAMS.parse(sector_args)
    return sector.bed_setup(dict(q, f=1.0))["theta0_deg"]


def bracket(points):
    """Adjacent (f_lo, f_hi) with a sign change of A, lowest first; None if none."""
    fs = sorted(points)
    for a, b in zip(fs, fs[1:]):
        if points[a]["asymmetry_deg"] == 0:
            return a, a
        if points[a]["asymmetry_deg"] * points[b]["asymmetry_deg"] < 0:
            return a, b
    return None


def zero_crossing(fa, Aa, fb, Ab):
    return fa + (fb - fa) * Aa / (Aa - Ab) if Aa != Ab else 0.5 * (fa + fb)


def main(argv=None):
    import sector_diagnostics  # numpy: imported where used, so that the scene loads before setup
    ap = argparse.ArgumentParser(description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter)
    ap.add_argument("--out", required=True)
    ap.add_argument("params", nargs="*", help="freqs=..., rounds=..., jobs=..., and sector parameters (bed=...)")
    a = ap.parse_args(argv)
    try:
        o, q = parse_params(a.params)
    except ParamError as e:
        print(f"fcrit: {e}", file=sys.stderr)
        return 2
    freqs = sorted(o["freqs"])
    sector_args = SECTOR_PARAMS.args(q)
    os.makedirs(a.out, exist_ok=True)
    t0 = time.time()
    try:
        points = asymmetry_at(a.out, freqs, o["jobs"], sector_args, o["skip_cycles"])
        br = bracket(points)
        for _ in range(o["rounds"]):
            if br is None or br[0] == br[1]:
                break
            lo, hi = br
            new = {float(freq_tag(lo + (hi - lo) * (k + 1) / (o["jobs"] + 1))) for k in range(o["jobs"])}
            new -= set(points)
            if not new:
                print(f"fcrit: the bracket [{lo:g}, {hi:g}] Hz is at the frequency resolution (6 digits): refinement "
                      "stops", flush=True)
                break
            points.update(asymmetry_at(a.out, sorted(new), o["jobs"], sector_args, o["skip_cycles"]))
            br = bracket(points)
    except RuntimeError as e:   # a failed run, or sector_diagnostics.SectorRunError (a subclass)
        print(f"fcrit: {e}", file=sys.stderr)
        return 3
    wall = time.time() - t0
    fs = sorted(points)
    with atomic_open(os.path.join(a.out, "fcrit_sweep.csv"), newline="") as fh:
        w = csv.writer(fh)
        w.writerow(["f_Hz", "asymmetry_deg", "asymmetry_sem_deg", "swing_deg", "mean_e_trans", "wall_s",
                    "particle_steps_per_s", "pendulum_length_m", "f_rigid_bed_hz"])
        for f in fs:
            s = points[f]
            w.writerow([f"{f:.5g}", f"{s['asymmetry_deg']:.4f}", f"{s['asymmetry_sem_deg']:.4f}",
                        f"{s['swing_deg']:.4f}",
                        f"{s['mean_e_trans']:.4g}", f"{s['wall_s']:.1f}", f"{s['particle_steps_per_s']:.4g}",
                        f"{s['pendulum_length_m']:.6g}", f"{s['f_rigid_bed_hz']:.4g}"])
    swing = [points[f]["swing_deg"] for f in fs]
    f_still = fs[min(range(len(fs)), key=lambda i: swing[i])]
    result = {"params": a.params, "freqs": fs, "asymmetry_deg": [points[f]["asymmetry_deg"] for f in fs],
              "swing_deg": swing, "f_min_swing": f_still,
              # this invocation's wall time (short when earlier runs were reused) and the
              # runs' own LIGGGHTS wall times summed (core-seconds: the search's real cost)
              "search_wall_s": wall, "runs_wall_s_sum": sum(points[f]["wall_s"] for f in fs)}
    if br is None:
        side = "above" if all(points[f]["asymmetry_deg"] > 0 for f in fs) else "below"
        result.update(f_crit=None, note=f"no sign change of the asymmetry in the sweep: f_crit lies {side} it; "
                                        "widen freqs=")
        print(f"fcrit: no sign change of A over {fs} Hz: f_crit lies {side} the sweep (A "
              f"{'> 0' if side == 'above' else '< 0'} at every frequency); widen freqs=")
    else:
        lo, hi = br
        fz = zero_crossing(lo, points[lo]["asymmetry_deg"], hi, points[hi]["asymmetry_deg"])
        # the rigid-bed estimate from the bracketing runs' own beds (their pendulum length)
        L = 0.5 * (points[lo]["pendulum_length_m"] + points[hi]["pendulum_length_m"])
        f_rigid = sector_diagnostics.rigid_bed_frequency(theta0(o, sector_args), L)
        result.update(f_crit=fz, bracket=[lo, hi], uncertainty=0.5 * (hi - lo), pendulum_length_m=L,
                      f_rigid_bed_hz=f_rigid, f_rigid_bed_lower_bound_hz=points[lo]["f_rigid_bed_lower_bound_hz"])
        print(f"fcrit: f_crit = {fz:.3f} Hz (bracket {lo:.3f}-{hi:.3f} Hz, +- {0.5 * (hi - lo):.3f}); "
              f"rigid-bed estimate {f_rigid:.3f} Hz (pendulum length {1e3 * L:.2f} mm; no bed in the container "
              f"below {points[lo]['f_rigid_bed_lower_bound_hz']:.3f} Hz); "
              f"most stagnant heap (smallest swing, {min(swing):.3g} deg) at {f_still:.3f} Hz; "
              f"{len(fs)} runs in {wall:.0f} s ({result['runs_wall_s_sum']:.0f} core-s of LIGGGHTS)")
    write_json_atomic(os.path.join(a.out, "fcrit.json"), result, indent=1)
    import matplotlib
    matplotlib.use("Agg")
    import matplotlib.pyplot as plt
    fig, ax = plt.subplots(figsize=(5.5, 4))
    ax.errorbar(fs, [points[f]["asymmetry_deg"] for f in fs], yerr=[points[f]["asymmetry_sem_deg"] for f in fs],
                fmt="o-")
    ax.axhline(0, color="0.5", lw=0.7)
    ax2 = ax.twinx()
    ax2.semilogy(fs, [max(x, 1e-5) for x in swing], "s--", color="C2", ms=4, lw=0.8)
    ax2.set_ylabel("heap swing S (deg, log)", color="C2")
    if result.get("f_crit"):
        ax.axvline(result["f_crit"], color="C3", lw=0.8, label=f"f_crit = {result['f_crit']:.2f} Hz")
        ax.legend()
    ax.set_xlabel("frequency (Hz)")
    ax.set_ylabel("heap asymmetry A (deg)")
    ax.set_title("critical-frequency search " + " ".join(sector_args), fontsize=8)
    fig.tight_layout()
    save_figure(fig, os.path.join(a.out, "fcrit_sweep.png"), dpi=110)
    return 0


if __name__ == "__main__":
    sys.exit(run_stage(main))
