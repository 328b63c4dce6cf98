#!/usr/bin/python3
"""The recirculation pipe's particles, straight against bent (dem/pipe.py runs; thesis ch. 5;
PHYSICS.md section 4, "Recirculation pipe"), beside the thesis' statements:

  P1  particle-wall collisions dominate particle-particle ones by >= 3 orders of magnitude
  P2  mean normal contact force ~0.9 N and tangential ~0.45 N per particle (the mean over all
      contact samples; "holds" within a factor 3)
  P3  the forces hardly depend on the loading (judged where one pipe has runs of two loadings:
      within 25 %)

Per run:
  transit      fix pipe/loop: passes, whole transits (inlet to exit) and their mean, min and
               max; the air's bulk transit L / U_bulk beside it; passes back through the inlet
  events       fix contact/events: particle-particle and particle-wall contact events (a contact
               that begins) per particle and second, and their ratio; contact-steps
  forces       the contact samples (compute pair/gran/local, wall/gran/local): mean normal and
               tangential force, particle-wall and particle-particle, mean and largest overlap
  along s      where along the centreline the wall contacts are (samples per metre of pipe,
               the particle's position projected onto the nearest centreline segment; the
               straight pipe: its z), and the particles' mean speed along the pipe, v . t(s),
               beside the air's cross-section mean from the mapped field (straight_pipe.py
               sections); the elbows are marked
  The statistics use the whole run; `skip` (default: the air's transit time, at most half the
  run) leaves the start out of the along-s profiles.

Usage: pipe_report.py --out DIR RUN [RUN ...]   (RUN: an output folder of dem/pipe.py)
Writes pipes.md, pipes.csv, summary.json, pipe_along.png, and particles_<pipe>.pvd per run (the
particle series for ParaView, with the run's pipe_walls.stl).
"""
import argparse
import csv
import os
import sys

import numpy as np

from drycoat.liggghts_dump import DumpError, read_dump
from drycoat.particle_series import ParticleSeries
from drycoat.fileio import (atomic_open, read_json, read_text, run_stage, save_figure, write_json_atomic,
                            write_text_atomic)
from chamber_zones import contact_event_totals  # noqa: E402
HERE = os.path.dirname(os.path.abspath(__file__))

NBINS = 40


def path_s(path, pts, straight):
    """Arc length s of each point: straight pipe z; bent: the nearest centreline segment's."""
    pts = np.asarray(pts, dtype=float)
    if straight:
        return pts[:, 2].copy(), np.tile([0.0, 0.0, 1.0], (len(pts), 1))
    best = np.full(len(pts), np.inf)
    s = np.zeros(len(pts))
    t = np.zeros((len(pts), 3))
    for seg in path["segments"]:
        a, tt, L = np.array(seg["a"]), np.array(seg["t"]), seg["length"]
        u = np.clip((pts - a) @ tt, 0.0, L)
        dist = np.linalg.norm(pts - (a + u[:, None] * tt), axis=1)
        take = dist < best
        best[take], s[take], t[take] = dist[take], seg["s0"] + u[take], tt
    return s, t


def contact_forces(run):
    out, walls = {}, None
    for kind, name in (("pp", "dump.contacts_pp"), ("pw", "dump.contacts_pw")):
        path = os.path.join(run, name)
        if not os.path.exists(path):
            continue
        frames = read_dump(path)
        cols = [f"c_c{kind}[{k}]" for k in range(1, 17)]
        rows = [np.column_stack([fr[c] for c in cols]) for _, fr in frames if len(fr.get(cols[0], []))]
        data = np.vstack(rows) if rows else np.zeros((0, 16))
        fn = np.linalg.norm(data[:, 9:12], axis=1)
        ft = np.linalg.norm(data[:, 12:15], axis=1)
        out[f"{kind}_contact_samples"] = int(len(data))
        out[f"mean_normal_force_{kind}_N"] = float(fn.mean()) if len(fn) else None
        out[f"mean_tangential_force_{kind}_N"] = float(ft.mean()) if len(ft) else None
        out[f"mean_overlap_{kind}_m"] = float(data[:, 15].mean()) if len(data) else None
        out[f"max_overlap_{kind}_m"] = float(data[:, 15].max()) if len(data) else None
        if kind == "pw":
            walls = (data[:, 3:6], len(frames))    # the particle's position of each wall contact
    return out, walls


def analyse(run, skip=None, series=None):
    rec = read_json(os.path.join(run, "pipe_dem.json"))
    field = read_json(os.path.join(run, rec["field"], "pipe.json"))      # relative to run (absolute before #20)
    p = rec["params"]
    straight = p["pipe"] == "straight"
    path, L = field["path"], rec["length_m"]
    T = rec["nsteps"] * rec["dt"]
    log = read_text(os.path.join(run, "log.liggghts.run"), errors="replace")
    res = {"pipe": p["pipe"], "particles": p["particles"], "n": p["n"], "t_end_s": T, "length_m": L,
           "bulk_air_speed_m_per_s": rec["bulk_air_speed_m_per_s"],
           "air_transit_s": L / rec["bulk_air_speed_m_per_s"], "particle_steps_per_s": rec["particle_steps_per_s"]}
    for k in ("passes", "transits", "transit_mean_s", "transit_min_s", "transit_max_s", "shifted", "backward"):
        res[k] = rec.get(k)
    ev = contact_event_totals(log)
    res.update(ev)
    if ev and T > 0:
        res["pp_events_per_particle_per_s"] = 2 * ev["pp_events"] / p["n"] / T
        res["pw_events_per_particle_per_s"] = ev["pw_events"] / p["n"] / T
        res["pw_over_pp_events"] = ev["pw_events"] / ev["pp_events"] if ev["pp_events"] else None
    forces, walls = contact_forces(run)
    res.update(forces)
    edges = np.linspace(0, L, NBINS + 1)
    mids = 0.5 * (edges[1:] + edges[:-1])
    along = {"s_m": mids.tolist()}
    if walls is not None and len(walls[0]):
        s, _ = path_s(path, walls[0], straight)
        h, _ = np.histogram(np.clip(s, 0, L), edges)
        along["wall_contacts_per_m"] = (h / (edges[1] - edges[0]) / max(walls[1], 1)).tolist()
    skip = min(res["air_transit_s"], 0.5 * T) if skip is None else skip
    frames = read_dump(os.path.join(run, "dump.pipe"))
    ss, vs = [], []
    ps = ParticleSeries(series) if series else None
    from drycoat import hybridizer
    geo_params = field.get("geometry_params")      # the bent pipe's inside test (hybridizer.in_pipe)
    outside = 0
    for step, fr in frames:
        X = np.column_stack([fr["x"], fr["y"], fr["z"]])
        V = np.column_stack([fr["vx"], fr["vy"], fr["vz"]])
        if ps:
            ps.add(step * rec["dt"], X, {"velocity": V, "speed": np.linalg.norm(V, axis=1),
                                         "id": fr["id"].astype(float),
                                         "radius": fr["radius"]})
        if straight:
            outside += int((np.hypot(X[:, 0], X[:, 1]) > field["radius_m"]).sum())
        elif geo_params:
            outside += sum(1 for x in X if not hybridizer.in_pipe(geo_params, x))
        if step * rec["dt"] < skip:
            continue
        s, t = path_s(path, X, straight)
        ss.append(s)
        vs.append(np.einsum("ij,ij->i", V, t))
    if ss:
        s, v = np.concatenate(ss), np.concatenate(vs)
        k = np.clip(np.digitize(s, edges) - 1, 0, NBINS - 1)
        cnt = np.bincount(k, minlength=NBINS)
        along["particle_axial_speed_m_per_s"] = [float(x) if c else None
                                                 for x, c in zip(np.bincount(k, v, NBINS) / np.maximum(cnt, 1), cnt)]
        res["mean_particle_axial_speed_m_per_s"] = float(v.mean())
        res["particle_dumps_used"] = sum(1 for st, _ in frames if st * rec["dt"] >= skip)
    if ps:
        ps.close()
    along["air_sections"] = field["sections"]
    res["elbows_s_m"] = [seg["s0"] for seg in path["segments"][1:]]
    res["lost"] = len(frames[0][1]["x"]) - len(frames[-1][1]["x"])
    res["outside_pipe_in_dumps"] = outside        # particle-dumps with a centre outside the pipe
    return res, along


PP_FLOOR = 3.0     # with no particle-particle event seen: the 95 % Poisson upper bound of the count


def judge(results):
    """The thesis' statements per run: P1 (pw / pp events >= 1e3, a pp event counted once, with
    the count's 95 % Poisson bound 3 when none was seen: then the ratio is a lower bound), P2
    (mean contact force over all samples against 0.9 N normal and 0.45 N tangential: within a
    factor 3 holds), P3 (with runs of two loadings in one pipe: the forces' change)."""
    out = []
    for r in results:
        pw, pp = r.get("pw_events"), r.get("pp_events")
        if pw is None or pp is None:
            out.append(("P1", f"{r['pipe']}, n = {r['n']}: pw / pp events >= 1e3", "no event counts", "undetermined"))
            continue
        ratio = pw / max(pp, PP_FLOOR)
        txt = (f"{pw} / {pp} = {pw / pp:.3g}" if pp else f"{pw} / 0 (>= {ratio:.3g} with the bound of 3)")
        verdict = "yes" if ratio >= 1e3 else ("no" if pp else "undetermined (too few events)")
        out.append(("P1", f"{r['pipe']}, n = {r['n']}: pw / pp events >= 1e3", txt, verdict))
    for r in results:
        fn, ft = r.get("mean_normal_force_N"), r.get("mean_tangential_force_N")
        if fn is None or ft is None:
            out.append(("P2", f"{r['pipe']}, n = {r['n']}: mean force ~0.9 N normal, ~0.45 N tangential",
                        "no contact samples", "undetermined"))
            continue
        ok = 0.3 < fn / 0.9 < 3 and 0.3 < ft / 0.45 < 3
        out.append(("P2", f"{r['pipe']}, n = {r['n']}: mean force ~0.9 N normal, ~0.45 N tangential",
                    f"{fn:.3g} / {ft:.3g} N ({fn / 0.9:.2g} / {ft / 0.45:.2g} of the thesis'; "
                    f"{r.get('pw_contact_samples', 0) + r.get('pp_contact_samples', 0)} samples)",
                    "yes" if ok else "no"))
    for pipe in sorted({r["pipe"] for r in results}):
        runs = sorted((r for r in results if r["pipe"] == pipe and r.get("mean_normal_force_N")), key=lambda r: r["n"])
        if len(runs) >= 2 and runs[0]["n"] != runs[-1]["n"]:
            a, b = runs[0], runs[-1]
            out.append(("P3", f"{pipe}: forces hardly depend on the loading",
                        f"n {a['n']} -> {b['n']}: normal x{b['mean_normal_force_N'] / a['mean_normal_force_N']:.3g}, "
                        f"tangential x{b['mean_tangential_force_N'] / a['mean_tangential_force_N']:.3g}",
                        "yes" if 0.8 < b["mean_normal_force_N"] / a["mean_normal_force_N"] < 1.25 else "no"))
    return out


def overall_forces(res):
    """Mean normal and tangential force over all contact samples (particle-wall and -particle)."""
    n_pw, n_pp = res.get("pw_contact_samples", 0), res.get("pp_contact_samples", 0)
    for key in ("normal", "tangential"):
        tot = sum((res.get(f"mean_{key}_force_{k}_N") or 0.0) * n for k, n in (("pw", n_pw), ("pp", n_pp)))
        res[f"mean_{key}_force_N"] = tot / (n_pw + n_pp) if n_pw + n_pp else None


def write(results, alongs, out):
    os.makedirs(out, exist_ok=True)
    keys = ["pipe", "particles", "n", "t_end_s", "length_m", "bulk_air_speed_m_per_s", "air_transit_s", "passes",
            "transits", "transit_mean_s", "transit_min_s", "transit_max_s", "backward", "shifted",
            "pw_events_per_particle_per_s", "pp_events_per_particle_per_s", "pw_over_pp_events",
            "mean_normal_force_pw_N", "mean_tangential_force_pw_N", "mean_normal_force_pp_N",
            "mean_tangential_force_pp_N", "mean_normal_force_N", "mean_tangential_force_N", "max_overlap_pw_m",
            "mean_particle_axial_speed_m_per_s", "particle_steps_per_s", "lost", "outside_pipe_in_dumps"]
    with atomic_open(os.path.join(out, "pipes.csv"), newline="") as f:
        w = csv.DictWriter(f, fieldnames=keys, extrasaction="ignore")
        w.writeheader()
        w.writerows(results)

    def fmt(v):
        return "–" if v is None else (f"{v:.4g}" if isinstance(v, float) else str(v))
    lines = ["# Recirculation pipe: particles, straight against bent", "",
             "| quantity | " + " | ".join(f"{r['pipe']} ({r['n']} {r['particles']})" for r in results) + " |",
             "|---|" + "---|" * len(results)]
    for k in keys[3:]:
        lines.append(f"| {k} | " + " | ".join(fmt(r.get(k)) for r in results) + " |")
    lines += ["", "## Against the thesis", "", "| | statement | drycoat | holds |", "|---|---|---|---|"]
    lines += [f"| {a} | {b} | {c} | {d} |" for a, b, c, d in judge(results)]
    write_text_atomic(os.path.join(out, "pipes.md"), "\n".join(lines) + "\n")
    write_json_atomic(os.path.join(out, "summary.json"), {"runs": results, "along": alongs, "thesis": judge(results)},
                      indent=1)
    import matplotlib
    matplotlib.use("Agg")
    import matplotlib.pyplot as plt
    fig, ax = plt.subplots(2, 1, figsize=(8, 7), sharex=True)
    for r, a in zip(results, alongs):
        s = np.array(a["s_m"])
        if "wall_contacts_per_m" in a:
            ax[0].plot(s, a["wall_contacts_per_m"], "o-", ms=3, label=f"{r['pipe']} pipe")
        if "particle_axial_speed_m_per_s" in a:
            v = [np.nan if x is None else x for x in a["particle_axial_speed_m_per_s"]]
            ax[1].plot(s, v, "o-", ms=3, label=f"particles, {r['pipe']} pipe")
    sec = alongs[0]["air_sections"]
    ax[1].plot([q["s_mid"] for q in sec], [q["axial"] for q in sec], "k--", label="air, cross-section mean")
    for a_ in ax:
        for e in results[0]["elbows_s_m"]:
            a_.axvline(e, color="0.7", lw=0.8)
    ax[0].set_ylabel("wall contacts per sample and metre")
    ax[1].set_ylabel("speed along the pipe (m/s)")
    ax[1].set_xlabel("s along the centreline (m); grey: elbows of the bent pipe")
    ax[0].legend(fontsize=8)
    ax[1].legend(fontsize=8)
    fig.tight_layout()
    save_figure(fig, os.path.join(out, "pipe_along.png"), dpi=100)
    plt.close(fig)


def main(argv=None):
    ap = argparse.ArgumentParser(description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter)
    ap.add_argument("runs", nargs="+")
    ap.add_argument("--out", required=True)
    ap.add_argument("--skip", type=float, default=None, help="s left out of the along-s profiles (default: the "
                    "air's transit time, at most half the run)")
    a = ap.parse_args(argv)
    results, alongs = [], []
    try:
        for run in a.runs:
            rec = read_json(os.path.join(run, "pipe_dem.json"))
            os.makedirs(a.out, exist_ok=True)
            r, al = analyse(run, a.skip, os.path.join(a.out, f"particles_{rec['params']['pipe']}"))
            overall_forces(r)
            results.append(r)
            alongs.append(al)
    except (OSError, KeyError, DumpError) as e:
        print(f"pipe_report: FAILED: {e}", file=sys.stderr)
        return 3
    write(results, alongs, a.out)
    lost = [r["pipe"] for r in results if r["lost"]]
    if lost:
        print(f"pipe_report: FAILED: particles lost in {', '.join(lost)}", file=sys.stderr)
        return 3
    for r in results:
        print(f"pipe_report: {r['pipe']}: transit {fmt_num(r.get('transit_mean_s'))} s "
              f"(air {r['air_transit_s']:.4g} s), "
              f"pw {fmt_num(r.get('pw_events_per_particle_per_s'))} /particle/s, pp "
              f"{fmt_num(r.get('pp_events_per_particle_per_s'))}, forces {fmt_num(r.get('mean_normal_force_N'))} / "
              f"{fmt_num(r.get('mean_tangential_force_N'))} N")
    return 0


def fmt_num(v):
    return "–" if v is None else f"{v:.4g}"


if __name__ == "__main__":
    sys.exit(run_stage(main))
