#!/usr/bin/python3
"""Diagnostics of the reduced hybridizer DEM (dem/reduced_chamber.py; thesis 3.4-3.5, 5.2;
PHYSICS.md section 4):

  zones        N concentric annuli of equal volume between the inner cylinder and the
               casing (thesis: 7), each at least a particle diameter wide; a particle
               that straddles the circle r_k is split by the spherical cap beyond it:
               with a = l - r_k (l: its centre's distance from the axis), the part on the
               far side of the circle from the centre has V(a) = 2 pi r^3/3 - pi a (r^2 - a^2/3)
               (|a| < r; the circle taken as a plane), so a particle is counted in both
               zones with volume fractions V(a)/V_p and 1 - V(a)/V_p
  per zone and dump interval: number density (particles / m^3), rotational kinetic energy
               density E_r = (1/2V_k) sum I (w_x^2 + w_y^2 + (w_z - W)^2), I = (2/5) m r^2,
               the spin relative to the rotor (the thesis prints w_z^2 - W^2); kinetic
               granular pressure P_kin = (1/3V_k) sum m |v' |^2, v' the velocity about the
               zone's mean radial and axial velocity and its azimuthal velocity fitted
               linearly in the radius (so the rotor frame's -W x r drops out: the same in
               both frames; the contact virial needs the pair forces, not in the dumps)
  regions      number density in Inner / Middle / Blade: with an air field, separated by its
               speed profile (air_regions.py: the slow, middle and fast thirds of the range of
               the azimuthal-mean speed over the blade span); without air, thirds of the span
  collisions   contact events (a contact that begins: fix contact/events) particle-particle
               and particle-wall, cumulative over time, per particle and per second; and
               contact-steps (a contact lasting n steps counts n) separately -- "collisions
               per particle" in drycoat are events
  exit         re-entries through the exit zone (fix exit/zone) over time
  coating      the thesis' coating-time estimate (PHYSICS.md section 4): every
               particle-particle contact, when it ends, adds pi a^2 with a^2 = 2 delta_max R*
               (its largest overlap, R* = r_i r_j / (r_i + r_j): the circle where two
               overlapping spheres meet; for equal spheres delta_max R, the thesis'
               a = sqrt(d R)) -- summed by fix contact/events in the run, per particle in
               the dump (f_events[3]); the coating time is when the sum reaches N S (N
               particles, S = 4 pi r^2 each), interpolated between dumps; if the run ends
               before, the time at the run's mean rate is given as an extrapolation.
  contacts     every contact sampled every contact_every steps (dem/reduced_chamber.py's
               dump.contacts_pp / dump.contacts_pw: LIGGGHTS' compute pair/gran/local and
               wall/gran/local): mean normal and tangential force, particle-particle,
               particle-wall and over all contacts (the thesis' "average normal and
               tangential contact force"), mean and largest overlap; and per zone the
               contact part of the granular pressure, P_c = (1/3V_k) <sum_(i>j) F_ij . R_ij>
               over the samples, F_ij the force on i, R_ij = x_i - x_j (only the normal
               force contributes; positive for repulsion), a contact in the zone of its
               midpoint; and the stored contact energy density E_p = (1/V_k) <sum F_ij (delta_ij -
               delta_ij0)> of the particle-particle contacts (contacts.stored_contact_energy: F^2/k2
               for the Walton-Braun spring, k delta^2 for the spring-dashpot; twice the recoverable
               elastic energy, as the thesis writes it)

Writes zones.csv, regions.csv, collisions.csv, summary.json and zones.png, collisions.png.
Usage: chamber_zones.py RUN_DIR --out DIR [--zones 7]
"""
import argparse
import csv
import math
import os
import sys

import numpy as np

from drycoat import reduced_chamber
from drycoat.liggghts_dump import DumpError, read_dump
from drycoat.particle_series import ParticleSeries
from drycoat.fileio import WriteError, atomic_open, read_json, read_text, run_stage, save_figure, write_json_atomic


def zone_radii(r_in, r_out, n):
    """Boundaries r_0 = r_in < r_1 < ... < r_n = r_out of n annuli of equal area (equal
    volume in the axial slab): r_k^2 = r_in^2 + k (r_out^2 - r_in^2) / n."""
    return [math.sqrt(r_in ** 2 + k * (r_out ** 2 - r_in ** 2) / n) for k in range(n + 1)]


def cap_fraction(a, r):
    """V(a) / (4/3 pi r^3), V(a) = 2 pi r^3/3 - pi a (r^2 - a^2/3): the volume fraction of a
    sphere of radius r on the far side of a plane at distance a from its centre (a > 0:
    the small cap beyond the plane; a < 0: the plane passes the centre's other side and
    the fraction exceeds one half; a <= -r: 1, a >= r: 0)."""
    a = np.clip(a, -r, r)
    return (2 * np.pi * r ** 3 / 3 - np.pi * a * (r ** 2 - a ** 2 / 3)) / (4 * np.pi * r ** 3 / 3)


def zone_weights(r_c, rad, radii):
    """(n_particles, n_zones) volume fractions of each particle in each zone: a particle
    whose sphere crosses a boundary r_k gives the cap beyond it to the zone on the other
    side (the circle taken as a plane; a particle larger than a zone is split the same way
    at each boundary it crosses)."""
    n = len(radii) - 1
    w = np.zeros((len(r_c), n))
    # fraction of each particle inside radius r_k: the cap beyond r_k seen from outside
    inside = np.empty((len(r_c), n + 1))
    for k, rk in enumerate(radii):
        a = r_c - rk                       # > 0: centre outside the circle
        inside[:, k] = cap_fraction(a, rad)   # the part on the far (inner) side of r_k
    # inside[:, k] with a < -r is 1 (whole sphere inside), a > r gives 0
    for k in range(n):
        w[:, k] = inside[:, k + 1] - inside[:, k]
    return np.clip(w, 0.0, 1.0)


def kinetic_pressure(x, y, v, wm, volume):
    """Kinetic granular pressure (1/3V) sum w m |v'|^2 of particles of weight x mass wm:
    v' about the mean radial and axial velocity and about the azimuthal velocity fitted
    linearly in the radius l. The zone's mean flow is a swirl: about a Cartesian mean (near
    zero for an annulus) the swirl itself would count as agitation, and the linear part in
    l is where the rotor frame's -W x r enters, so both frames give the same pressure."""
    r_c = np.hypot(x, y)
    er = np.column_stack([x, y]) / np.maximum(r_c, 1e-300)[:, None]
    dv = np.column_stack([v[:, 0] * er[:, 0] + v[:, 1] * er[:, 1], -v[:, 0] * er[:, 1] + v[:, 1] * er[:, 0], v[:, 2]])
    tot = wm.sum()
    if tot <= 0:
        return 0.0
    dv -= wm @ dv / tot
    r_c_mean = wm @ r_c / tot
    var = wm @ (r_c - r_c_mean) ** 2
    if var > 0:
        dv[:, 1] -= (wm @ ((r_c - r_c_mean) * dv[:, 1]) / var) * (r_c - r_c_mean)
    return float(wm @ (dv ** 2).sum(axis=1) / (3 * volume))


def analyse(run, out, n_zones=7):
    rec = read_json(os.path.join(run, "chamber.json"))
    p = rec["params"]
    W = rec["omega_rad_per_s"]
    frames = read_dump(os.path.join(run, "dump.chamber"))
    os.makedirs(out, exist_ok=True)
    r_in, r_out, D = p["inner_radius"], p["outer_radius"], p["depth"]
    d = 2 * frames[0][1]["radius"][0]
    radii = zone_radii(r_in, r_out, n_zones)
    narrow = min(b - a for a, b in zip(radii, radii[1:]))
    if narrow < d:
        raise ValueError(f"zones={n_zones}: the narrowest zone ({narrow:.3g} m) is below a particle diameter "
                         f"({d:.3g} m); use fewer zones")
    vol = [np.pi * (b * b - a * a) * D for a, b in zip(radii, radii[1:])]
    span = r_out - p["blade_tip_gap"] - r_in
    if rec.get("radial_regions"):          # from the air field's speed profile (air_regions.py)
        region_edges, region_rule = rec["radial_regions"]["edges"], rec["radial_regions"]["rule"]
    else:
        region_edges, region_rule = [r_in + span / 3, r_in + 2 * span / 3], "thirds of the blade span (no air)"
    dt = rec["dt"]
    zrows, rrows, crows = [], [], []
    lab_spin = 0.0 if p["frame"] == "rotor" else W      # the rotor's spin, subtracted from w_z
    series = ParticleSeries(os.path.join(out, "particles"))
    for step, fr in frames:
        t = step * dt
        r_c = np.hypot(fr["x"], fr["y"])
        rad, m = fr["radius"], fr["mass"]
        wgt = zone_weights(r_c, rad, radii)
        inertia = 0.4 * m * rad ** 2
        erot = 0.5 * inertia * (fr["omegax"] ** 2 + fr["omegay"] ** 2 + (fr["omegaz"] - lab_spin) ** 2)
        v = np.column_stack([fr["vx"], fr["vy"], fr["vz"]])
        for k in range(n_zones):
            wk = wgt[:, k]
            nk = wk.sum()
            pk = kinetic_pressure(fr["x"], fr["y"], v, m * wk, vol[k])
            zrows.append({"t": t, "zone": k + 1, "r_lo": radii[k], "r_hi": radii[k + 1], "particles": nk,
                          "number_density": nk / vol[k], "rot_energy_density": (wk @ erot) / vol[k],
                          "kinetic_pressure": pk})
        reg = np.digitize(r_c, region_edges)
        rrows.append({"t": t, "n": len(r_c), "inner": int((reg == 0).sum()), "middle": int((reg == 1).sum()),
                      "blade": int((reg == 2).sum())})
        pp = fr.get("f_events[1]")
        pw = fr.get("f_events[2]")
        if pp is not None:
            crows.append({"t": t, "pp_events": float(pp.sum() / 2), "pw_events": float(pw.sum()),
                          "reentries": float(fr["f_exit"].sum()) if "f_exit" in fr else 0.0,
                          "contact_area": float(fr["f_events[3]"].sum()) if "f_events[3]" in fr else None})
        series.add(t, np.column_stack([fr["x"], fr["y"], fr["z"]]),
                   {"velocity": v, "speed": np.linalg.norm(v, axis=1), "id": fr["id"].astype(float),
                    "radius": rad})
    series.close()
    # contact-steps and totals from the fix's summary line (the whole run)
    log = read_text(os.path.join(run, "log.liggghts.run"), errors="replace")
    summary = {"particles": p["particles"], "n": p["n"], "rpm": p["rpm"], "frame": p["frame"],
               # the run's end (the events are counted over the whole run; the last dump
               # may come a few steps before it)
               "t_end": rec.get("nsteps", frames[-1][0]) * dt, "t_last_dump": frames[-1][0] * dt, "zones": n_zones,
               "zone_radii_m": radii, "dt": dt,
               "particle_steps_per_s": rec.get("particle_steps_per_s"),
               "region_edges_m": list(region_edges), "region_rule": region_rule}
    # the totals since the fixes were defined: a run resumed from a restart file has in its
    # log only the part after the restart (the counts of that part are the first numbers)
    summary.update(contact_event_totals(log))
    for line in log.splitlines():
        if line.startswith("fix exit/zone summary:"):
            import re
            m = re.search(r"re-entries in \d+ steps \((\d+) since the fix was defined\)", line)
            summary["reentries"] = int(m.group(1)) if m else int(line.split(":")[1].split()[0])
    T = summary["t_end"]
    if "pp_events" in summary and T > 0:
        summary["pp_events_per_particle_per_s"] = summary["pp_events"] * 2 / p["n"] / T
        summary["pw_events_per_particle_per_s"] = summary["pw_events"] / p["n"] / T
    cstats, czones = contact_statistics(run, d, radii, vol, D, rec.get("contacts"), dt=dt)
    cwin = cstats.pop("contact_windows", [])
    if cwin:
        with atomic_open(os.path.join(out, "contact_windows.csv"), newline="") as f:
            w = csv.DictWriter(f, fieldnames=list(cwin[0]))
            w.writeheader()
            w.writerows(cwin)
    summary.update(cstats)
    if czones:
        for row in czones:        # beside it the kinetic part, averaged over the dumps
            kin = [r["kinetic_pressure"] for r in zrows if r["zone"] == row["zone"]]
            row["kinetic_pressure"] = float(np.mean(kin)) if kin else None
        summary["contact_pressure_zones"] = [r["contact_pressure"] for r in czones]
        if "stored_energy_density" in czones[0]:
            summary["stored_energy_density_zones"] = [r["stored_energy_density"] for r in czones]
        with atomic_open(os.path.join(out, "contact_pressure.csv"), newline="") as f:
            w = csv.DictWriter(f, fieldnames=list(czones[0]))
            w.writeheader()
            w.writerows(czones)
    summary.update(coating_time(crows, len(frames[-1][1]["x"]), d / 2, summary["t_end"]))
    last = [r for r in zrows if r["t"] == zrows[-1]["t"]]
    summary["number_density_last"] = [r["number_density"] for r in last]
    summary["regions_last"] = rrows[-1]
    summary["blade_region_share_last"] = rrows[-1]["blade"] / max(rrows[-1]["n"], 1)
    n0, n1 = len(frames[0][1]["x"]), len(frames[-1][1]["x"])
    summary["lost"] = n0 - n1
    for name, rows in (("zones", zrows), ("regions", rrows), ("collisions", crows)):
        if rows:
            with atomic_open(os.path.join(out, f"{name}.csv"), newline="") as f:
                w = csv.DictWriter(f, fieldnames=list(rows[0]))
                w.writeheader()
                w.writerows(rows)
    write_json_atomic(os.path.join(out, "summary.json"), summary, indent=1)
    plots(zrows, rrows, crows, out, n_zones, p)
    return summary


def contact_event_totals(log):
    """{pp_events, pp_contact_steps, pw_events, pw_contact_steps} since fix contact/events was
    defined, from its last summary line in a LIGGGHTS log; {} without one."""
    import re
    out = {}
    for line in log.splitlines():
        if line.startswith("fix contact/events summary:"):
            m = re.search(r"particle-particle: \d+ events \((\d+) since the fix was defined\), \d+ contact-steps "
                          r"\((\d+)\).*particle-wall: \d+ events \((\d+)\), \d+ contact-steps \((\d+)\)", line)
            if not m:    # written before the cumulative contact-steps were printed: this run's
                m = re.search(r"particle-particle: \d+ events \((\d+) since the fix was defined\), (\d+) "
                              r"contact-steps.*particle-wall: \d+ events \((\d+)\), (\d+) contact-steps", line)
            if m:
                out = {"pp_events": int(m.group(1)), "pp_contact_steps": int(m.group(2)),
                       "pw_events": int(m.group(3)), "pw_contact_steps": int(m.group(4))}
    return out


def coating_time(crows, n, r, t_end):
    """{coating_target_m2, coating_area_end_m2, coating_time_s, coating_time_extrapolated}
    from the cumulative contact area in the dumps (module docstring); {} without it."""
    rows = [c for c in crows if c.get("contact_area") is not None]
    if not rows:
        return {}
    target = n * 4 * math.pi * r * r
    out = {"coating_target_m2": target, "coating_area_end_m2": rows[-1]["contact_area"]}
    for a, b in zip(rows, rows[1:]):
        if b["contact_area"] >= target > a["contact_area"]:
            f = (target - a["contact_area"]) / (b["contact_area"] - a["contact_area"])
            out.update(coating_time_s=a["t"] + f * (b["t"] - a["t"]), coating_time_extrapolated=False)
            return out
    if rows[0]["contact_area"] >= target:
        out.update(coating_time_s=rows[0]["t"], coating_time_extrapolated=False)
    elif rows[-1]["contact_area"] > 0:
        out.update(coating_time_s=t_end * target / rows[-1]["contact_area"], coating_time_extrapolated=True)
    else:
        out.update(coating_time_s=None, coating_time_extrapolated=None)
    return out


def contact_statistics(run, d, radii, vol, depth=None, contact_law=None, windows=10, dt=None):
    """From the contact samples (reduced_chamber.CONTACT_COLUMNS): {key: value} for the
    summary and the per-zone contact pressure rows (with contact_law, the run's contacts
    parameters: also the stored contact energy density of the particle-particle contacts,
    E_p = (1/V_k) <sum F (delta - delta_0)> over the samples, contacts.stored_contact_energy,
    a contact in the zone of its midpoint); {} and [] without samples. res["contact_windows"]:
    the same per zone and per time window (`windows` equal spans of the sampled steps; t in s
    with dt): rows {window, step_lo, step_hi, t_lo, t_hi, samples, zone, contact_pressure,
    stored_energy_density}."""
    res, zone_rows = {}, []
    all_fn, all_ft = [], []
    for kind, name in (("pp", "dump.contacts_pp"), ("pw", "dump.contacts_pw")):
        path = os.path.join(run, name)
        if not os.path.exists(path):
            continue
        frames = read_dump(path)
        cols = [f"c_c{kind}[{k}]" for k in range(1, 17)]
        sample = reduced_chamber.ANALYTIC_PW_COLUMNS[4:]     # walls=analytic's wall contact dump
        if kind == "pw" and frames and sample[0] in frames[0][1]:
            # fix wall/analytic's per-particle sample (id, x y z, normal and tangential force,
            # overlap) laid out as the 16 columns (contact point: unknown)
            cols = ["x", "y", "z", "x", "y", "z", "id", "id", "id"] + sample
        rows = [np.column_stack([fr[c] for c in cols]) for _, fr in frames if len(fr[cols[0]])]
        data = np.vstack(rows) if rows else np.zeros((0, 16))
        fn = np.linalg.norm(data[:, 9:12], axis=1)
        ft = np.linalg.norm(data[:, 12:15], axis=1)
        delta = data[:, 15]
        res[f"{kind}_contact_samples"] = int(len(data))
        res[f"{kind}_sampling_steps"] = len(frames)
        res[f"mean_normal_force_{kind}_N"] = float(fn.mean()) if len(fn) else None
        res[f"mean_tangential_force_{kind}_N"] = float(ft.mean()) if len(ft) else None
        res[f"mean_overlap_{kind}_d"] = float(delta.mean() / d) if len(delta) else None
        res[f"max_overlap_{kind}_d"] = float(delta.max() / d) if len(delta) else None
        all_fn.append(fn)
        all_ft.append(ft)
        if kind == "pp":
            mid = 0.5 * np.hypot(data[:, 0] + data[:, 3], data[:, 1] + data[:, 4])
            k = np.clip(np.searchsorted(radii, mid) - 1, 0, len(vol) - 1)
            # F_ij . R_ij with R_ij = x_i - x_j (the dump's positions are remapped into the
            # periodic slab: z is unwrapped by the slab's depth) and F the force on i: positive
            # for a repulsive contact, negative for an attractive one (a damped unloading)
            R = data[:, 0:3] - data[:, 3:6]
            if depth:
                R[:, 2] -= depth * np.round(R[:, 2] / depth)
            virial = np.bincount(k, weights=np.einsum("ij,ij->i", data[:, 9:12], R), minlength=len(vol))
            n_samp = max(len(frames), 1)
            stored = terms = None
            if contact_law is not None:
                from drycoat import contacts
                terms = contacts.stored_contact_energy(contact_law, fn, delta)
                stored = np.bincount(k, weights=terms, minlength=len(vol))
            for z in range(len(vol)):
                row = {"zone": z + 1, "r_lo": radii[z], "r_hi": radii[z + 1],
                       "contact_pressure": virial[z] / (3 * vol[z] * n_samp)}
                if stored is not None:
                    row["stored_energy_density"] = stored[z] / (vol[z] * n_samp)
                zone_rows.append(row)
            res["contact_windows"] = window_rows(frames, cols, k, np.einsum("ij,ij->i", data[:, 9:12], R), terms,
                                                 vol, windows, dt)
    if all_fn:
        fn, ft = np.concatenate(all_fn), np.concatenate(all_ft)
        res["mean_normal_force_N"] = float(fn.mean()) if len(fn) else None
        res["mean_tangential_force_N"] = float(ft.mean()) if len(ft) else None
    return res, zone_rows


def window_rows(frames, cols, zone, virial, stored, vol, windows, dt):
    """Per time window and zone: the contact pressure and stored energy density of the samples
    in it (contact_statistics)."""
    steps = np.array([st for st, _ in frames])
    if len(steps) == 0:
        return []
    row_step = np.concatenate([np.full(len(fr[cols[0]]), st) for st, fr in frames]) if len(zone) else np.zeros(0)
    s0, s1 = steps.min(), steps.max()
    span = max(s1 - s0 + 1, 1)
    w_frame = np.minimum(((steps - s0) * windows) // span, windows - 1)
    w_row = np.minimum(((row_step - s0) * windows) // span, windows - 1).astype(int)
    out = []
    for w in range(windows):
        n_fr = int((w_frame == w).sum())
        if n_fr == 0:
            continue
        sel = w_row == w
        vir = np.bincount(zone[sel], weights=virial[sel], minlength=len(vol))
        sto = np.bincount(zone[sel], weights=stored[sel], minlength=len(vol)) if stored is not None else None
        lo, hi = int(steps[w_frame == w].min()), int(steps[w_frame == w].max())
        for z in range(len(vol)):
            row = {"window": w + 1, "step_lo": lo, "step_hi": hi, "t_lo": lo * dt if dt else None,
                   "t_hi": hi * dt if dt else None, "samples": n_fr, "zone": z + 1,
                   "contact_pressure": vir[z] / (3 * vol[z] * n_fr)}
            if sto is not None:
                row["stored_energy_density"] = sto[z] / (vol[z] * n_fr)
            out.append(row)
    return out


def plots(zrows, rrows, crows, out, n_zones, p):
    import matplotlib
    matplotlib.use("Agg")
    import matplotlib.pyplot as plt
    fig, ax = plt.subplots(1, 3, figsize=(14, 4))
    for k in range(1, n_zones + 1):
        rows = [r for r in zrows if r["zone"] == k]
        ax[0].plot([r["t"] for r in rows], [r["number_density"] for r in rows], label=f"zone {k}")
        ax[1].semilogy([r["t"] for r in rows], [max(r["rot_energy_density"], 1e-12) for r in rows])
        ax[2].semilogy([r["t"] for r in rows], [max(r["kinetic_pressure"], 1e-12) for r in rows])
    ax[0].set_ylabel("number density (1/m³)")
    ax[1].set_ylabel("rotational energy density (J/m³)")
    ax[2].set_ylabel("kinetic granular pressure (Pa)")
    for a in ax:
        a.set_xlabel("t (s)")
    ax[0].legend(fontsize=6)
    fig.suptitle(f"reduced hybridizer, {p['n']} {p['particles']} particles, {p['rpm']:g} rpm: equal-volume zones "
                 "(1 = innermost)")
    fig.tight_layout()
    save_figure(fig, os.path.join(out, "zones.png"), dpi=100)
    plt.close(fig)
    if crows:
        fig, ax = plt.subplots(figsize=(5.5, 4))
        t = [r["t"] for r in crows]
        ax.plot(t, [r["pp_events"] for r in crows], label="particle-particle events")
        ax.plot(t, [r["pw_events"] for r in crows], label="particle-wall events")
        ax.plot(t, [r["reentries"] for r in crows], label="exit-zone re-entries")
        ax.set_xlabel("t (s)")
        ax.set_ylabel("cumulative count")
        ax.legend(fontsize=7)
        fig.tight_layout()
        save_figure(fig, os.path.join(out, "collisions.png"), dpi=100)
        plt.close(fig)


def main(argv=None):
    ap = argparse.ArgumentParser(description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter)
    ap.add_argument("run")
    ap.add_argument("--out", required=True)
    ap.add_argument("--zones", type=int, default=7)
    a = ap.parse_args(argv)
    try:
        s = analyse(a.run, a.out, a.zones)
    except DumpError as e:
        print(f"chamber_zones: FAILED: {e}", file=sys.stderr)
        return 3
    except WriteError:          # an output that could not be written: run_stage's one line names it
        raise
    except (OSError, KeyError) as e:
        print(f"chamber_zones: FAILED: {os.path.join(a.run, 'chamber.json')}: {e}", file=sys.stderr)
        return 3
    except ValueError as e:
        print(f"chamber_zones: {e}", file=sys.stderr)
        return 2
    if s["lost"]:
        print(f"chamber_zones: FAILED: {s['lost']} particles lost", file=sys.stderr)
        return 3
    print("chamber_zones: " + ", ".join(f"{k}={v:.4g}" if isinstance(v, float) else f"{k}={v}" for k, v in s.items()
                                        if not isinstance(v, (list, dict))))
    return 0


if __name__ == "__main__":
    sys.exit(run_stage(main))
