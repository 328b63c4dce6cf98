#!/usr/bin/python3
"""The reduced hybridizer's settled state and its coating coverage, from a run's dumps
(dem/reduced_chamber.py: dump.chamber, whose per-particle columns f_events[1..3] are fix
contact/events' cumulative particle-particle events, particle-wall events and share of the
ended particle-particle contacts' area). Thesis ch. 3 and 5: light particles stabilise after
about 0.2 s, heavy ones settle within 0.2-0.5 s; the thesis reports the settled rates.
PHYSICS.md section 4 states the definitions below.

windows    the run cut into `windows` equal spans of the dumps; per window: the
           particle-particle and particle-wall event rates per particle and second, the
           exit-zone re-entries per second, the shares of the particles in the Blade region
           (with air: beyond the air profile's Blade edge, as chamber_zones; without: the
           outer third of the blade span), in the outermost of 7 equal-volume zones and in
           the tip gap (r > R_out - gap: beyond the blade tips), the mean speed, each from the
           cumulative counts at the window's first and last dump (rates) or averaged over its
           dumps (shares, speed).
settled    a quantity is settled from window k on if every window from k to the last lies
           within its tolerance of their mean: 10 % for a rate, or, if larger, three Poisson
           standard deviations of the window's count (sqrt(count)); 0.03 for a share; 10 %
           for the mean speed. The run is settled from the latest such k over the judged
           quantities (event rates and shares), if at least `min_settled` windows remain; the
           settled values are the means over those windows. Otherwise: "not settled". The
           drift the tolerance lets through is reported: the change from the first to the
           second half of the settled windows.
coverage   each particle-particle contact leaves a spot of its contact circle's area pi a^2
           on both partners (a^2 = 2 delta_max R*, fix contact/events; each partner's column
           holds half of it, so the spots on a host sum to 2 x its column). Spots placed at
           random on the host's surface S = 4 pi r^2 (a Boolean model; exact in expectation
           for small spots) cover 1 - exp(-A / S) of it with A the host's summed spot area.
           Reported over time: the coverage distribution across the hosts (5th, 50th, 95th
           percentiles, the share covered to 90 %), and the time until 95 % of the hosts are
           90 % covered: measured if the run gets there; otherwise extrapolated from each
           host's settled spot-area rate (A grows linearly in the settled state, so host i
           reaches 90 % at t_settle + (S ln 10 - A_i(t_settle)) / rate_i), the 95th percentile
           of those times. The spread (coating uniformity) is the coefficient of variation of
           the hosts' settled spot-area rates. The thesis' own coating time (every contact on a
           new spot, Sum pi a^2 = N S; chamber_zones.coating_time) is kept beside it.

Usage: chamber_settled.py RUN_DIR [--windows 10] [--min-settled 3]; prints and returns the
summary (settled.json when --out is given).
"""
import argparse
import math
import os
import sys

import numpy as np

from drycoat.fileio import read_json, run_stage, write_json_atomic
from drycoat.liggghts_dump import DumpError, read_dump

RATE_TOL = 0.10        # relative, for rates and the mean speed
SHARE_TOL = 0.03       # absolute, for shares
COVERED = 0.90         # a host "covered": 90 % of its surface
HOSTS = 0.95           # ... for 95 % of the hosts


def coverage_fraction(spot_area, radius):
    """The covered fraction of a sphere of `radius` by spots of total area spot_area placed
    at random (1 - exp(-A / 4 pi r^2))."""
    return 1.0 - np.exp(-np.asarray(spot_area, dtype=float) / (4 * math.pi * np.asarray(radius, dtype=float) ** 2))


def host_spot_area(frame):
    """Per particle, the summed area of the contact spots on its surface (2 x its share)."""
    return 2.0 * frame["f_events[3]"]


def by_id(frame, key):
    """frame[key] ordered by particle id (dumps are sorted by id already; kept robust)."""
    order = np.argsort(frame["id"])
    return frame[key][order]


def window_rows(frames, dt, p, windows, region_edges=None):
    """Per window (module docstring): rows of t_lo, t_hi, pp_rate, pw_rate, exits_per_s,
    blade_share, outer_share, gap_share, mean_speed, pp_count, pw_count. The Blade region
    begins at region_edges[1] (a run with air: its air speed profile's, chamber_zones and
    air_regions.py), else at two thirds of the blade span; the tip gap is r > R_out - gap."""
    if len(frames) < windows + 1:
        raise ValueError(f"windows={windows}: the run has {len(frames)} dumps; at least windows + 1 are needed")
    r_in, r_out, gap = p["inner_radius"], p["outer_radius"], p["blade_tip_gap"]
    span = r_out - gap - r_in
    blade_edge = region_edges[1] if region_edges else r_in + 2 * span / 3
    gap_edge = r_out - gap
    # the outermost of 7 equal-volume zones (chamber_zones.zone_radii)
    outer_edge = math.sqrt(r_out ** 2 - (r_out ** 2 - r_in ** 2) / 7)
    edges = np.linspace(0, len(frames) - 1, windows + 1).round().astype(int)
    rows = []
    for w in range(windows):
        a, b = edges[w], edges[w + 1]
        (sa, fa), (sb, fb) = frames[a], frames[b]
        T = (sb - sa) * dt
        n = len(fb["x"])
        pp = (fb["f_events[1]"].sum() - fa["f_events[1]"].sum()) / 2      # each pp event counts at both
        pw = fb["f_events[2]"].sum() - fa["f_events[2]"].sum()
        ex = (fb["f_exit"].sum() - fa["f_exit"].sum()) if "f_exit" in fb else 0.0
        blade, outer, in_gap, speed = [], [], [], []
        for _, fr in frames[a:b + 1]:
            rc = np.hypot(fr["x"], fr["y"])
            blade.append(float((rc > blade_edge).mean()))
            outer.append(float((rc > outer_edge).mean()))
            in_gap.append(float((rc > gap_edge).mean()))
            speed.append(float(np.sqrt(fr["vx"] ** 2 + fr["vy"] ** 2 + fr["vz"] ** 2).mean()))
        rows.append({"window": w + 1, "t_lo": sa * dt, "t_hi": sb * dt, "pp_count": float(pp), "pw_count": float(pw),
                     "pp_rate": 2 * pp / n / T, "pw_rate": pw / n / T, "exits_per_s": ex / T,
                     "blade_share": float(np.mean(blade)), "outer_share": float(np.mean(outer)),
                     "gap_share": float(np.mean(in_gap)),
                     "mean_speed": float(np.mean(speed))})
    return rows


def settled_from(values, tols):
    """The first window k such that every value from k on lies within its tolerance of their
    mean (values and tols per window)."""
    values, tols = np.asarray(values, float), np.asarray(tols, float)
    for k in range(len(values)):
        mean = values[k:].mean()
        if np.all(np.abs(values[k:] - mean) <= tols[k:]):
            return k
    return len(values) - 1


def judge(rows, min_settled):
    """{quantity: {from_window, t_settle, mean}} and the run's settled start (module
    docstring); t_settle None if fewer than min_settled windows are settled."""
    out = {}
    for key, count in (("pp_rate", "pp_count"), ("pw_rate", "pw_count")):
        v = [r[key] for r in rows]
        tol = [max(RATE_TOL * abs(r[key]), 3 * math.sqrt(max(r[count], 1.0)) * (r[key] / r[count] if r[count] else 0))
               for r in rows]
        out[key] = settled_from(v, tol)
    for key in ("blade_share", "outer_share", "gap_share"):
        out[key] = settled_from([r[key] for r in rows], [SHARE_TOL] * len(rows))
    out["mean_speed"] = settled_from([r["mean_speed"] for r in rows], [RATE_TOL * r["mean_speed"] for r in rows])
    judged = ("pp_rate", "pw_rate", "blade_share", "outer_share", "gap_share")
    k = max(out[q] for q in judged)
    res = {"judged": list(judged), "windows": len(rows)}
    for q, kq in out.items():
        res[q] = {"from_window": kq + 1, "t_from": rows[kq]["t_lo"],
                  "mean": float(np.mean([r[q] for r in rows[k:]])) if len(rows) - k >= min_settled else None}
    res["settled"] = len(rows) - k >= min_settled
    res["t_settle"] = rows[k]["t_lo"] if res["settled"] else None
    res["settled_windows"] = len(rows) - k if res["settled"] else 0
    # what the tolerance lets through: the change between the first and the second half of
    # the settled windows (relative for rates, absolute for shares)
    if res["settled"]:
        half = (len(rows) - k) // 2
        for q in ("pp_rate", "pw_rate", "blade_share", "outer_share", "gap_share", "mean_speed"):
            a = np.mean([r[q] for r in rows[k:k + half]])
            b = np.mean([r[q] for r in rows[len(rows) - half:]])
            res[q]["drift"] = float(b - a) if q.endswith("share") else (float(b / a - 1) if a else None)
    return res


def coverage_rows(frames, dt):
    """Per dump: t and the hosts' coverage percentiles (5, 50, 95) and share >= COVERED."""
    out = []
    for step, fr in frames:
        c = coverage_fraction(host_spot_area(fr), fr["radius"])
        out.append({"t": step * dt, "p5": float(np.percentile(c, 5)), "p50": float(np.percentile(c, 50)),
                    "p95": float(np.percentile(c, 95)), "covered_share": float((c >= COVERED).mean())})
    return out


def settled_spot_rates(frames, dt, t_settle):
    """Per host (ids in both frames), from the settled start to the last dump: (its spot area
    then, its spot-area rate, its radius, the last dump's time); None without a settled span."""
    if t_settle is None:
        return None
    k0 = next(i for i, (s, _) in enumerate(frames) if s * dt >= t_settle - 1e-12)
    (s0, f0), (s1, f1) = frames[k0], frames[-1]
    if s1 <= s0:
        return None
    ids0, ids1 = np.sort(f0["id"]), np.sort(f1["id"])
    common = np.intersect1d(ids0, ids1)
    a0 = by_id_area(f0)[np.searchsorted(ids0, common)]
    a1 = by_id_area(f1)[np.searchsorted(ids1, common)]
    rad = by_id(f1, "radius")[np.searchsorted(ids1, common)]
    return a1, (a1 - a0) / ((s1 - s0) * dt), rad, s1 * dt


def time_to_cover(frames, dt, t_settle):
    """The time until HOSTS of the hosts are COVERED covered: measured (the first dump where
    the HOSTS-quantile of the coverage reaches COVERED, interpolated from the dump before),
    else extrapolated from the settled spot-area rates (module docstring); and the hosts'
    settled spot-area rates' mean and coefficient of variation (the coating's uniformity).
    {} without area columns."""
    if "f_events[3]" not in frames[-1][1]:
        return {}
    out = {}
    rates = settled_spot_rates(frames, dt, t_settle)
    if rates is not None:
        a1, rate, rad, t1 = rates
        mean = float(rate.mean())
        out.update(spot_rate_mean_m2_per_s=mean, spot_rate_cv=float(rate.std() / mean) if mean > 0 else None,
                   hosts_without_spots_share=float((rate <= 0).mean()))
    q = 100 * (1 - HOSTS)
    prev = None
    for step, fr in frames:
        c = np.percentile(coverage_fraction(host_spot_area(fr), fr["radius"]), q)
        if c >= COVERED:
            t = step * dt
            if prev is not None and prev[1] < COVERED:
                t = prev[0] + (COVERED - prev[1]) / (c - prev[1]) * (t - prev[0])
            return dict(out, t_cover_s=t, t_cover_extrapolated=False)
        prev = (step * dt, c)
    if rates is None:
        return dict(out, t_cover_s=None, t_cover_extrapolated=None, why="not settled: no rate to extrapolate")
    need = 4 * math.pi * rad ** 2 * math.log(1.0 / (1.0 - COVERED))
    never = 1e300          # a host without spots is never covered (inf would make the quantile nan)
    t_i = np.where(rate > 0, t1 + np.maximum(need - a1, 0.0) / np.where(rate > 0, rate, 1.0), never)
    # the first time by which HOSTS of the hosts are covered (the empirical quantile: a host's
    # own time, not an interpolation between it and a never-covered one)
    t = float(np.percentile(t_i, 100 * HOSTS, method="inverted_cdf"))
    return dict(out, t_cover_s=None if t >= 1e299 else t, t_cover_extrapolated=True)


def by_id_area(frame):
    return host_spot_area(frame)[np.argsort(frame["id"])]


def analyse(run, windows=10, min_settled=3):
    rec = read_json(os.path.join(run, "chamber.json"))
    p, dt = rec["params"], rec["dt"]
    frames = read_dump(os.path.join(run, "dump.chamber"))
    edges = (rec.get("radial_regions") or {}).get("edges")
    rows = window_rows(frames, dt, p, windows, edges)
    j = judge(rows, min_settled)
    cov = time_to_cover(frames, dt, j["t_settle"])
    crow = coverage_rows(frames, dt) if "f_events[3]" in frames[-1][1] else []
    return {"run": run, "n": p["n"], "rpm": p["rpm"], "particles": p["particles"], "t_end": frames[-1][0] * dt,
            "windows": rows, "settled": j, "coverage": cov, "coverage_series": crow}


def main(argv=None):
    ap = argparse.ArgumentParser(description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter)
    ap.add_argument("run")
    ap.add_argument("--windows", type=int, default=10)
    ap.add_argument("--min-settled", type=int, default=3)
    ap.add_argument("--out")
    a = ap.parse_args(argv)
    if not 2 <= a.windows <= 1000:
        print(f"chamber_settled: --windows={a.windows}: accepted 2..1000", file=sys.stderr)
        return 2
    if not 1 <= a.min_settled <= a.windows:
        print(f"chamber_settled: --min-settled={a.min_settled}: accepted 1..windows ({a.windows})", file=sys.stderr)
        return 2
    try:
        s = analyse(a.run, a.windows, a.min_settled)
    except (DumpError, ValueError) as e:
        print(f"chamber_settled: {e}", file=sys.stderr)
        return 3
    if a.out:
        write_json_atomic(a.out, s, indent=1)
    j = s["settled"]
    print(f"chamber_settled: {s['n']} {s['particles']} particles, {s['rpm']:g} rpm, {s['t_end']:.4g} s: "
          + (f"settled from {j['t_settle']:.3g} s ({j['settled_windows']} of {j['windows']} windows); "
             f"pp {j['pp_rate']['mean']:.4g}, pw {j['pw_rate']['mean']:.4g} events/(particle s), Blade share "
             f"{j['blade_share']['mean']:.3f}, outer zone {j['outer_share']['mean']:.3f}"
             if j["settled"] else "not settled")
          + (f"; 95 % of hosts 90 % covered at {s['coverage']['t_cover_s']:.4g} s"
             + (" (extrapolated)" if s["coverage"].get("t_cover_extrapolated") else "")
             if s["coverage"].get("t_cover_s") else ""))
    return 0


if __name__ == "__main__":
    sys.exit(run_stage(main))
