#!/usr/bin/python3
"""The reduced hybridizer's study (thesis ch. 3, section 3.5; PHYSICS.md section 4):
chamber-dem over loadings x rotor speeds, one table and plots, beside the trends the
thesis states for its DEM without air:

  T1  particle-boundary collisions far exceed particle-particle ones
      (here: particle-wall / particle-particle contact events, per particle and second);
  T2  doubling the rotor speed (5000 -> 10000 rpm) raises the collisions by about 16-19 %
      (here: the ratio of the total event rate at the highest to the lowest rpm, per
      loading, scaled to a doubling as (ratio)^(1 / log2(rpm_hi / rpm_lo)), i.e. assuming
      a power law in the speed between the two);
      the scene's default speeds are 5000 and 8000 rpm and its default kn 5000 N/m: at
      10000 rpm a light particle meeting the casing at its speed (78.5 m/s) would overlap
      it by 0.55 d with the thesis' kn = 2000 N/m, which dem/contacts.py refuses, and at
      8000 rpm with 2000 N/m a particle thrown off a blade tip passed through the casing
      (measured: 500 particles, 1.1 ms; PHYSICS.md section 4); 5000 N/m keeps the worst
      rebound impact at 8000 rpm below d/2 (4890 N/m). Contact forces of a linear spring
      scale as sqrt(kn) at a given impact speed: 1.58 x the thesis' stiffness's;
  T3  heavy particles settle into the gap between the blade tips and the casing within
      0.2-0.5 s, light ones stay spread (here: the share of the particles in the
      outermost equal-volume zone at the end, and in the Blade region).
  T4  mean normal contact force ~1e-2 N, nearly independent of rpm and loading; T5 mean
      tangential force ~1e-3 N, rising with loading and rpm (here: over every contact
      sampled, particle-particle and particle-wall, chamber_zones.py).

The thesis ran 1-2 s of 1000-1500 particles; a run here covers t_end (the scene's
default 0.02 s: 1.7 rotor turns at 5000 rpm), so T3 in particular is a statement about the start, and the
table says so. With air_fields (one ./Allrun air run folder per rpm, e.g. the device at
scale 0.75, whose casing is the reduced model's 0.075 m) every run is made without and with
fix air/drag (the field's mid-depth plane, frozen MRF rotor zone in the rotor frame), and
the thesis' statements on air (section 5.2) are judged from the pairs:
  A1  fewer particle-boundary collisions with air; A2 contact forces about an order of
      magnitude higher; A3 about 90 % of the particles in the blade region, independent of
      loading and rpm.

Each run is `dem/reduced_chamber.py` + `postprocess/chamber_zones.py` in its own folder
(n<N>-rpm<R>), `jobs` at a time, one core each; a run finished with the same parameters
is reused. Writes study.csv, study.json, study.md (the table and the trends) and
study.png.

Usage: chamber_study.py --out DIR [loadings=500,1000 rpms=5000,8000 jobs=2] [chamber-dem key=value ...]
"""
import argparse
import csv
import math
import os
import re
import sys

from drycoat import concurrent_runs
from drycoat import contacts
from drycoat import reduced_chamber
from drycoat.params import Param, ParamError, ParamSet
from drycoat.fileio import (atomic_open, read_json, read_text, run_stage, save_figure, write_json_atomic,
                            write_text_atomic)
HERE = os.path.dirname(os.path.abspath(__file__))
ROOT = os.path.dirname(HERE)

CORES = os.cpu_count() or 1
N_RANGE = reduced_chamber.PARAMS.params["n"].range
RPM_RANGE = reduced_chamber.PARAMS.params["rpm"].range


def kn_guidance(rpm=10000.0, particles="light"):
    """The least kn the reduced chamber's check accepts at rpm (thesis contacts otherwise),
    worded for --help: reduced_chamber.kn_needed, so that the help says what the check does."""
    p = dict(reduced_chamber.DEFAULTS, rpm=rpm, particles=particles)
    exact, mesh = reduced_chamber.kn_needed(p, contacts.DEFAULTS)
    return (f"the {particles} set at {rpm:g} rpm needs kn >= {math.ceil(exact):.0f} N/m with walls=analytic, "
            f">= {math.ceil(mesh):.0f} with mesh walls")


KN_GUIDANCE = kn_guidance()
PARAMS = ParamSet("chamber-study", [
    Param("loadings", [500.0, 1000.0], "-", "numbers of particles (thesis 500-1500)", N_RANGE, kind="floats"),
    Param("rpms", [5000.0, 8000.0], "rpm", "rotor speeds (thesis 5000-10000; " + KN_GUIDANCE + "; checked "
          "before any run)", RPM_RANGE, kind="floats"),
    Param("jobs", min(2, CORES), "-", "runs at once (one core each; at most the cores)", (1, CORES)),
    Param("air_fields", "none", "-", "none (DEM only), or one air field per rpm (run folders of ./Allrun air, "
          "comma-separated in the order of rpms): every run is then made without and with air drag", kind=str),
])
CHAMBER_PARAMS = reduced_chamber.PARAMS.without("n", "rpm", "air_field")
THESIS_RPM_DOUBLING = (1.16, 1.19)      # thesis section 3.5: collisions +16-19 % from 5000 to 10000 rpm


def air_fields(o):
    """{rpm: air field run folder} (empty without air)."""
    if o["air_fields"] == "none":
        return {}
    names = [x for x in o["air_fields"].split(",") if x]
    if len(names) != len(o["rpms"]):
        raise ParamError(f"air_fields={o['air_fields']}: {len(names)} field(s) for {len(o['rpms'])} rpms "
                         f"({','.join(f'{r:g}' for r in o['rpms'])}): give one air field per rpm, in that order")
    return dict(zip(o["rpms"], names))


def check(p):
    """Every (loading, rpm[, air field]) combination of the study, as reduced_chamber checks
    it, before any run (p: the study's, the chamber's and the contacts' parameters)."""
    for n in p["loadings"]:
        if not float(n).is_integer():
            raise ParamError(f"loadings={','.join(f'{x:g}' for x in p['loadings'])}: each must be a whole number "
                             "of particles")
    fields = air_fields(p)
    for n in p["loadings"]:
        for rpm in p["rpms"]:
            reduced_chamber.check(dict(p, n=int(n), rpm=rpm, air_field="none"))
            if fields:
                reduced_chamber.check(dict(p, n=int(n), rpm=rpm, air_field=fields[rpm]))


def parse(pairs):
    """(study params, chamber-dem params without n, rpm and air_field, contact params), each
    checked, and every combination checked (check) before any run."""
    mine = [x for x in pairs if x.partition("=")[0] in PARAMS]
    theirs = [x for x in pairs if x.partition("=")[0] in contacts.PARAMS]
    rest = [x for x in pairs if x.partition("=")[0] not in PARAMS and x.partition("=")[0] not in contacts.PARAMS]
    for x in rest:
        if x.partition("=")[0] in ("n", "rpm", "air_field"):
            raise ParamError(f"{x.partition('=')[0]} is what the study varies; give loadings / rpms / air_fields "
                             "instead")
    o, q, c = PARAMS.parse(mine), CHAMBER_PARAMS.parse(rest), contacts.PARAMS.parse(theirs)
    check(dict(o, **q, **c))
    return o, q, c


def run_name(n, rpm, air=False):
    return f"n{int(n)}-rpm{rpm:g}" + ("-air" if air else "")


def doubling_factor(rate_lo, rate_hi, rpm_lo, rpm_hi):
    """The rate ratio between two speeds, scaled to a doubling of the speed as for a power
    law rate ~ rpm^a: (rate_hi / rate_lo)^(1 / log2(rpm_hi / rpm_lo)) (= the ratio itself
    for rpm_hi = 2 rpm_lo)."""
    return (rate_hi / rate_lo) ** (1.0 / math.log2(rpm_hi / rpm_lo))


def trends(rows, rpms):
    """The thesis' trends T1-T3 from the table rows: a list of (id, statement, drycoat,
    thesis, verdict)."""
    out = []
    ratios = [r["pw_over_pp"] for r in rows if r["pw_over_pp"] is not None]
    no_pp = sum(1 for r in rows if r["pw_over_pp"] is None and r["pw_events_per_particle_per_s"])
    if ratios or no_pp:
        text = f"{min(ratios):.3g} .. {max(ratios):.3g}" if ratios else ""
        if no_pp:
            text += ("; " if text else "") + f"no particle-particle event in {no_pp} run(s)"
        ok = not ratios or min(ratios) > 10
        out.append(("T1", "particle-wall events / particle-particle events", text, "far above 1 (judged: > 10)",
                    "consistent" if ok else "DIFFERS"))
    lo, hi = min(rpms), max(rpms)
    if hi > lo:
        for n in sorted({r["n"] for r in rows}):
            a = next(r for r in rows if r["n"] == n and r["rpm"] == lo)
            b = next(r for r in rows if r["n"] == n and r["rpm"] == hi)
            ra, rb, which = event_rate(a), event_rate(b), "settled"
            if ra is None or rb is None:
                ra, rb, which = a["events_per_particle_per_s"], b["events_per_particle_per_s"], "whole run"
            if ra and rb:
                fac = doubling_factor(ra, rb, lo, hi)
                ok = THESIS_RPM_DOUBLING[0] - 0.05 <= fac <= THESIS_RPM_DOUBLING[1] + 0.05
                out.append(("T2", f"total event rate per rpm doubling, {n} particles ({lo:g} -> {hi:g} rpm; "
                            f"{which})", f"x{fac:.3f}",
                            f"x{THESIS_RPM_DOUBLING[0]:.2f} .. x{THESIS_RPM_DOUBLING[1]:.2f}",
                            ("consistent" if ok else "DIFFERS") + ("" if which == "settled" else
                                                                   " (start-up: not settled)")))
    loads = sorted({r["n"] for r in rows})
    if len(loads) > 1:
        for rpm in sorted(set(rpms)):
            a = next((r for r in rows if r["n"] == loads[0] and r["rpm"] == rpm), None)
            b = next((r for r in rows if r["n"] == loads[-1] and r["rpm"] == rpm), None)
            if not (a and b):
                continue
            ra, rb = event_rate(a), event_rate(b)
            if ra and rb:
                out.append(("T6", f"settled event rate per particle, {loads[-1]} against {loads[0]} particles "
                            f"({rpm:g} rpm)", f"x{rb / ra:.3f}", "rises with loading (issue 21's reading of ch. 3; "
                            "not among SPEC's reported results)", "consistent" if rb > ra else "DIFFERS"))
            else:
                out.append(("T6", f"event rate per particle against loading ({rpm:g} rpm)", "-",
                            "rises with loading", "not judged (not settled)"))
    fn = [r["mean_normal_force_N"] for r in rows if r["mean_normal_force_N"]]
    ft = [r["mean_tangential_force_N"] for r in rows if r["mean_tangential_force_N"]]
    if fn:
        spread = max(fn) / min(fn)
        out.append(("T4", "mean normal contact force over all contacts (N), its max/min over the runs",
                    f"{min(fn):.3g} .. {max(fn):.3g} (x{spread:.2f})", "~1e-2 N, nearly independent of rpm and loading",
                    "consistent" if 3e-3 <= min(fn) and max(fn) <= 3e-2 and spread < 1.5 else "DIFFERS"))
    if ft:
        ft_lo = {n: next((r["mean_tangential_force_N"] for r in rows if r["n"] == n and r["rpm"] == lo), None)
                 for n in {r["n"] for r in rows}}
        ft_hi = {n: next((r["mean_tangential_force_N"] for r in rows if r["n"] == n and r["rpm"] == hi), None)
                 for n in {r["n"] for r in rows}}
        rising = all(ft_hi[n] and ft_lo[n] and ft_hi[n] > ft_lo[n] for n in ft_lo) if hi > lo else None
        loads = sorted({r["n"] for r in rows})
        by_load = None
        if len(loads) > 1:
            def ft_at(n, rpm):
                return next((r["mean_tangential_force_N"] for r in rows if r["n"] == n and r["rpm"] == rpm), None)
            by_load = all((ft_at(loads[-1], rpm) or 0) > (ft_at(loads[0], rpm) or 0) for rpm in rpms)
        said = [] if rising is None else [f"{'rises' if rising else 'does not rise'} with rpm at every loading"]
        said += [] if by_load is None else [f"{'rises' if by_load else 'does not rise'} with loading at every rpm"]
        out.append(("T5", "mean tangential contact force (N), against rpm and loading",
                    f"{min(ft):.3g} .. {max(ft):.3g}" + "".join("; " + x for x in said),
                    "~1e-3 N, rising with loading and rpm",
                    "consistent" if 3e-4 <= min(ft) and max(ft) <= 3e-3 and rising is not False and by_load is not False
                    else "DIFFERS"))
    out.append(settling_trend(rows))
    return out


def event_rate(r):
    """The settled total event rate per particle and second of a run row, None if not settled."""
    if not r.get("settled") or r.get("pp_rate_settled") is None:
        return None
    return r["pp_rate_settled"] + r["pw_rate_settled"]


def settling_trend(rows):
    """T3 (thesis ch. 3): heavy particles settle into the gap between the blade tips and the
    casing within 0.2-0.5 s, light ones stay spread. Judged on runs of at least 0.2 s that
    reached a settled state (chamber_settled.py): heavy: settled by 0.5 s and concentrated in
    the gap (r > R_out - gap, beyond the blade tips), i.e. its share at least twice the gap's
    share of the chamber's volume; light: below that."""
    t_end = max(r["t_end"] for r in rows)
    sets = sorted({r["particles"] for r in rows})
    if t_end < 0.2:
        shares = [r["outer_zone_share_end"] for r in rows]
        return ("T3", f"share in the outermost zone (tip gap) at t = {t_end:g} s", f"{min(shares):.2f} .. "
                f"{max(shares):.2f}", "heavy: settled there within 0.2-0.5 s; light: spread",
                "not judged (run shorter than 0.2 s)")
    said, ok = [], True
    for r in rows:
        if not r.get("settled"):
            said.append(f"{r['particles']} n={r['n']} {r['rpm']:g} rpm: not settled by {r['t_end']:g} s")
            ok = False
            continue
        share, ts, lim = r["gap_share_settled"], r["t_settle_s"], 2 * r["gap_volume_share"]
        said.append(f"{r['particles']} n={r['n']} {r['rpm']:g} rpm: {share:.2f} in the tip gap (twice its volume: "
                    f"{lim:.2f}), settled from {ts:.2g} s")
        ok = ok and (share >= lim and ts <= 0.5 if r["particles"] == "heavy" else share < lim)
    return ("T3", f"settled share in the tip gap (beyond the blade tips), {'/'.join(sets)} particles",
            "; ".join(said), "heavy: settled there within 0.2-0.5 s; light: spread (judged: twice the gap's volume "
            "share)", "consistent" if ok else "DIFFERS")


def air_trends(rows):
    """The thesis' statements on its DEM with air drag (section 5.2) from pairs of runs
    without / with air at the same loading and rpm: A1 fewer particle-boundary collisions,
    A2 contact forces about an order of magnitude higher, A3 about 90 % of the particles in
    the blade region, independent of loading and rpm."""
    pairs = [(a, b) for a in rows if not a["air"] for b in rows
             if b["air"] and b["n"] == a["n"] and b["rpm"] == a["rpm"]]
    if not pairs:
        return []
    out = []
    pw = [b["pw_events_per_particle_per_s"] / a["pw_events_per_particle_per_s"] for a, b in pairs
          if a["pw_events_per_particle_per_s"]]
    if pw:
        out.append(("A1", "particle-wall event rate with / without air", f"x{min(pw):.2f} .. x{max(pw):.2f}",
                    "fewer with air", "consistent" if max(pw) < 1 else "DIFFERS"))
    fn = [b["mean_normal_force_N"] / a["mean_normal_force_N"] for a, b in pairs
          if a["mean_normal_force_N"] and b["mean_normal_force_N"]]
    if fn:
        out.append(("A2", "mean normal contact force with / without air", f"x{min(fn):.2f} .. x{max(fn):.2f}",
                    "about x10", "consistent" if min(fn) >= 3 else "DIFFERS"))

    def blade(r):
        return r["blade_share_settled"] if r.get("settled") else r["blade_region_share_end"]
    share = [blade(b) for _, b in pairs]
    without = [blade(a) for a, _ in pairs]
    ok = min(share) >= 0.8 and max(share) - min(share) <= 0.1
    # the thesis' number is for its runs with air; if the runs without air have it too, the air
    # is not what makes it (the check then says so rather than crediting the air)
    moved = max(abs(x - y) for x, y in zip(share, without))
    out.append(("A3", "Blade-region share with air (without air)", f"{min(share):.2f} .. {max(share):.2f} "
                f"({min(without):.2f} .. {max(without):.2f})", "about 0.90, independent of loading and rpm",
                ("consistent" if ok else "DIFFERS") + ("" if moved > 0.05 else
                                                       "; the same without air: not an effect of the air")))
    return out


def air_outside_pct(rec):
    """The share of particle-steps with no air (outside the field: in its hub or blades, or
    beyond its mesh), from fix air/drag's summary line; None without air."""
    line = (rec.get("air") or {}).get("summary") or ""
    m = re.search(r"outside the field \(([0-9.eE+-]+) %\)", line)
    return float(m.group(1)) if m else None


def settled_fields(out, windows=10):
    """The run's settled state and coverage (chamber_settled.py): {settled, t_settle_s, the
    pp/pw rates settled and their drift, the Blade, outer-zone and tip-gap shares settled (and
    the gap's share of the volume), t_cover_s (95 % of hosts 90 % covered), its extrapolated
    flag, the hosts' spot-rate spread}; None where the run is not settled or has too few
    dumps."""
    import chamber_settled
    rec = read_json(os.path.join(out, "chamber.json"))["params"]
    r_in, r_out, gap = rec["inner_radius"], rec["outer_radius"], rec["blade_tip_gap"]
    base = {"gap_volume_share": (r_out ** 2 - (r_out - gap) ** 2) / (r_out ** 2 - r_in ** 2)}
    keys = ("t_settle_s", "pp_rate_drift", "pw_rate_drift", "pp_rate_settled", "pw_rate_settled",
            "blade_share_settled", "outer_share_settled", "gap_share_settled", "t_cover_s", "t_cover_extrapolated",
            "spot_rate_cv")
    try:
        s = chamber_settled.analyse(out, windows=windows)
    except ValueError:          # fewer dumps than windows: no judgement
        return dict(base, settled=False, **{k: None for k in keys})
    j, c = s["settled"], s["coverage"]
    write_json_atomic(os.path.join(out, "report", "settled.json"), s, indent=1)
    mean = (lambda q: j[q]["mean"]) if j["settled"] else (lambda q: None)
    drift = (lambda q: j[q].get("drift")) if j["settled"] else (lambda q: None)
    return dict(base, settled=j["settled"], t_settle_s=j["t_settle"],
                pp_rate_drift=drift("pp_rate"), pw_rate_drift=drift("pw_rate"),
                pp_rate_settled=mean("pp_rate"), pw_rate_settled=mean("pw_rate"),
                blade_share_settled=mean("blade_share"), outer_share_settled=mean("outer_share"),
                gap_share_settled=mean("gap_share"), t_cover_s=c.get("t_cover_s"),
                t_cover_extrapolated=c.get("t_cover_extrapolated"), spot_rate_cv=c.get("spot_rate_cv"))


def analyse_run(out):
    import chamber_zones  # numpy: imported where used, so that the scene loads before setup
    s = chamber_zones.analyse(out, os.path.join(out, "report"))
    rec = read_json(os.path.join(out, "chamber.json"))
    n, T = s["n"], s["t_end"]
    pp = s.get("pp_events_per_particle_per_s")
    pw = s.get("pw_events_per_particle_per_s")
    dens = s["number_density_last"]
    return {"n": n, "rpm": s["rpm"], "air": "air" in rec, "particles": s["particles"], "t_end": T,
            "pp_events_per_particle_per_s": pp, "pw_events_per_particle_per_s": pw,
            "events_per_particle_per_s": (pp or 0) + (pw or 0) if pp is not None else None,
            "pw_over_pp": pw / pp if pp else None,
            "steps_per_pp_contact": s["pp_contact_steps"] / s["pp_events"] if s.get("pp_events") else None,
            "steps_per_pw_contact": s["pw_contact_steps"] / s["pw_events"] if s.get("pw_events") else None,
            "blade_region_share_end": s["blade_region_share_last"],
            "outer_zone_share_end": dens[-1] / sum(dens) if sum(dens) > 0 else 0.0,
            "reentries_per_s": s.get("reentries", 0) / T if T > 0 else None,
            "mean_normal_force_N": s.get("mean_normal_force_N"),
            "mean_tangential_force_N": s.get("mean_tangential_force_N"),
            "max_overlap_pw_d": s.get("max_overlap_pw_d"), "rebound_overlap_d": rec.get("rebound_overlap_over_d"),
            "outside_field_pct": air_outside_pct(rec),
            "tip_overlap_d": rec.get("tip_speed_overlap_over_d"),
            "particle_steps_per_s": s["particle_steps_per_s"], "wall_s": rec.get("wall_s"), "lost": s["lost"],
            "coating_time_s": s.get("coating_time_s"), **settled_fields(out)}


COLUMNS = [("n", "{:d}", "n"), ("rpm", "{:g}", "rpm"), ("air", "{}", "air"),
           ("pp_events_per_particle_per_s", "{:.4g}", "pp ev/(p s)"),
           ("pw_events_per_particle_per_s", "{:.4g}", "pw ev/(p s)"), ("pw_over_pp", "{:.3g}", "pw/pp"),
           ("steps_per_pp_contact", "{:.1f}", "steps/pp"), ("steps_per_pw_contact", "{:.1f}", "steps/pw"),
           ("blade_region_share_end", "{:.2f}", "Blade share"), ("outer_zone_share_end", "{:.2f}", "zone 7 share"),
           ("reentries_per_s", "{:.4g}", "exits/s"), ("mean_normal_force_N", "{:.3g}", "<F_n> (N)"),
           ("mean_tangential_force_N", "{:.3g}", "<F_t> (N)"), ("max_overlap_pw_d", "{:.2f}", "max pw overlap/d"),
           ("outside_field_pct", "{:.2f}", "no air (% p-steps)"), ("particle_steps_per_s", "{:.3g}", "p-steps/s"),
           ("wall_s", "{:.0f}", "wall s"), ("t_settle_s", "{:.3g}", "settled from (s)"),
           ("pp_rate_settled", "{:.4g}", "pp ev/(p s) settled"), ("pw_rate_settled", "{:.4g}", "pw ev/(p s) settled"),
           ("pp_rate_drift", "{:+.1%}", "pp drift (2nd/1st half)"), ("pw_rate_drift", "{:+.1%}", "pw drift"),
           ("blade_share_settled", "{:.2f}", "Blade share settled"),
           ("outer_share_settled", "{:.2f}", "zone 7 share settled"),
           ("gap_share_settled", "{:.2f}", "tip-gap share settled"),
           ("coating_time_s", "{:.3g}", "coating time (s, thesis)"),
           ("t_cover_s", "{:.3g}", "95 % hosts 90 % covered (s)"), ("spot_rate_cv", "{:.2f}", "coverage spread (cv)")]


def fmt(v, f):
    if isinstance(v, bool):
        return "yes" if v else "no"
    return "-" if v is None else f.format(v)


def write_outputs(out, rows, tr, o, q):
    with atomic_open(os.path.join(out, "study.csv"), newline="") as fh:
        w = csv.DictWriter(fh, fieldnames=list(rows[0]))
        w.writeheader()
        w.writerows(rows)
    write_json_atomic(os.path.join(out, "study.json"),
                      {"rows": rows, "trends": [dict(zip(("id", "statement", "drycoat", "thesis", "verdict"), t))
                                                for t in tr],
                       "params": dict(q, loadings=o["loadings"], rpms=o["rpms"], air_fields=o["air_fields"])}, indent=1)
    air = "without and with air (" + o["air_fields"] + ")" if o["air_fields"] != "none" else "no air"
    lines = [f"# chamber-dem study: {q['particles']} particles, {q['frame']} frame, t_end = {q['t_end']:g} s, "
             f"{air}", "", "| " + " | ".join(h for _, _, h in COLUMNS) + " |",
             "|" + "---|" * len(COLUMNS)]
    for r in rows:
        lines.append("| " + " | ".join(fmt(r[k], f) for k, f, _ in COLUMNS) + " |")
    lines += ["", "Events are contacts that begin (fix contact/events), per particle and simulated second; "
              "steps/pp and steps/pw are the mean contact durations in time steps.", "",
              "| trend | drycoat | thesis (ch. 3) | verdict |", "|---|---|---|---|"]
    for t in tr:
        lines.append(f"| {t[0]}: {t[1]} | {t[2]} | {t[3]} | {t[4]} |")
    write_text_atomic(os.path.join(out, "study.md"), "\n".join(lines) + "\n")
    import matplotlib
    matplotlib.use("Agg")
    import matplotlib.pyplot as plt
    fig, ax = plt.subplots(1, 2, figsize=(11, 4))
    for n in sorted({r["n"] for r in rows}):
        sel = sorted((r for r in rows if r["n"] == n), key=lambda r: r["rpm"])
        for air in (False, True):
            sub = [r for r in sel if r["air"] == air]
            if not sub:
                continue
            tag = f"{n}{' air' if air else ''}"
            rpm = [r["rpm"] for r in sub]
            ax[0].plot(rpm, [r["pw_events_per_particle_per_s"] or 0 for r in sub], "o-", label=f"{tag}: particle-wall")
            ax[0].plot(rpm, [r["pp_events_per_particle_per_s"] or 0 for r in sub], "s--",
                       label=f"{tag}: particle-particle")
            ax[1].plot(rpm, [r["blade_region_share_end"] for r in sub], "o-", label=f"{tag}: Blade region")
            ax[1].plot(rpm, [r["outer_zone_share_end"] for r in sub], "s--", label=f"{tag}: outermost zone")
    ax[0].set_yscale("log")
    ax[0].set_ylabel("events per particle per second")
    ax[1].set_ylabel(f"share of the particles at t = {q['t_end']:g} s")
    for a in ax:
        a.set_xlabel("rotor speed (rpm)")
        a.legend(fontsize=7)
    fig.suptitle(f"reduced hybridizer, {q['particles']} particles: collisions and where the particles are")
    fig.tight_layout()
    save_figure(fig, os.path.join(out, "study.png"), dpi=100)
    plt.close(fig)


def settled_plot(out, runs, q):
    """study_settled.png: per run, the event rates per particle and second over the time
    windows (particle-particle, particle-wall), the shares in the Blade region and the
    outermost zone, and the hosts' coating coverage (5th and 50th percentiles) against time,
    the settled start marked (chamber_settled.py; the runs' report/settled.json)."""
    data = []
    for run in runs:
        path = os.path.join(run, "report", "settled.json")
        if os.path.exists(path):
            data.append((os.path.basename(run), read_json(path)))
    if not data:
        return
    import matplotlib
    matplotlib.use("Agg")
    import matplotlib.pyplot as plt
    fig, ax = plt.subplots(1, 4, figsize=(18, 4))
    for k, (name, s) in enumerate(data):
        col = f"C{k % 10}"
        w = s["windows"]
        t = [0.5 * (r["t_lo"] + r["t_hi"]) for r in w]
        ax[0].plot(t, [r["pp_rate"] for r in w], "o-", color=col, label=name)
        ax[1].plot(t, [r["pw_rate"] for r in w], "o-", color=col, label=name)
        ax[2].plot(t, [r["blade_share"] for r in w], "o-", color=col, label=f"{name}: Blade region")
        ax[2].plot(t, [r["outer_share"] for r in w], "s--", color=col, label=f"{name}: outermost zone")
        c = s.get("coverage_series") or []
        ax[3].plot([r["t"] for r in c], [r["p5"] for r in c], "--", color=col, label=f"{name}: 5th percentile")
        ax[3].plot([r["t"] for r in c], [r["p50"] for r in c], "-", color=col, label=f"{name}: median")
        ts = s["settled"].get("t_settle")
        for a in ax[:3]:
            if ts is not None:
                a.axvline(ts, color=col, lw=0.6, ls=":")
    ax[0].set_ylabel("particle-particle events per particle per s")
    ax[1].set_ylabel("particle-wall events per particle per s")
    ax[2].set_ylabel("share of the particles")
    ax[3].set_ylabel("host surface covered (1 - exp(-A/S))")
    for a in ax:
        a.set_xlabel("t (s)")
        a.legend(fontsize=6)
    fig.suptitle(f"reduced hybridizer, {q['particles']} particles: settling (dotted: settled from) and "
                 "coating coverage")
    fig.tight_layout()
    save_figure(fig, os.path.join(out, "study_settled.png"), dpi=100)
    plt.close(fig)


def main(argv=None):
    ap = argparse.ArgumentParser(description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter)
    ap.add_argument("--out", required=True)
    ap.add_argument("params", nargs="*")
    a = ap.parse_args(argv)
    try:
        o, q, c = parse(a.params)
    except ParamError as e:
        print(f"chamber-study: {e}", file=sys.stderr)
        return 2
    args = CHAMBER_PARAMS.args(q) + contacts.PARAMS.args(c)
    tasks = []
    fields = air_fields(o)
    for n in o["loadings"]:
        for rpm in o["rpms"]:
            tasks.append((os.path.join(a.out, run_name(n, rpm)), [f"n={int(n)}", f"rpm={rpm:g}"] + args))
            if fields:
                tasks.append((os.path.join(a.out, run_name(n, rpm, True)),
                              [f"n={int(n)}", f"rpm={rpm:g}", f"air_field={fields[rpm]}"] + args))
    os.makedirs(a.out, exist_ok=True)

    def done(out, targs):
        mine = reduced_chamber.PARAMS.parse([x for x in targs if x.partition("=")[0] in reduced_chamber.PARAMS])
        if not (concurrent_runs.finished(out, "chamber.json", mine)
                and os.path.exists(os.path.join(out, "dump.chamber"))):
            return False
        rec = read_json(os.path.join(out, "chamber.json"))
        # the same contacts, and the same air field (one made again under the same name is
        # another field: its convergence record differs)
        return rec.get("contacts") == c and (rec.get("air") or {}).get("field_stamp") == \
            reduced_chamber.field_stamp(reduced_chamber.air_source(mine))
    codes = concurrent_runs.run_many(o["jobs"], tasks, os.path.join(ROOT, "dem/reduced_chamber.py"), done)
    bad = [out for out, code in codes.items() if code != 0]
    if bad:
        print(f"chamber-study: {len(bad)} of {len(tasks)} runs failed: {', '.join(bad)} (see their .log)",
              file=sys.stderr)
        return 3
    rows = [analyse_run(out) for out, _ in tasks]
    lost = [r for r in rows if r["lost"]]
    if lost:
        print(f"chamber-study: particles lost in {', '.join(run_name(r['n'], r['rpm'], r['air']) for r in lost)}",
              file=sys.stderr)
        return 3
    tr = trends([r for r in rows if not r["air"]], o["rpms"]) + air_trends(rows)
    write_outputs(a.out, rows, tr, o, q)
    settled_plot(a.out, [out for out, _ in tasks], q)
    print(read_text(os.path.join(a.out, "study.md")))
    print(f"chamber-study: {len(rows)} runs; table and trends in {os.path.join(a.out, 'study.md')}")
    return 0


if __name__ == "__main__":
    sys.exit(run_stage(main))
