#!/usr/bin/python3
"""Diagnostics of an oscillating-sector run (dem/sector.py): mass-centre locus, unit
fluctuation energy, heap asymmetry, snapshots and, for binary beds, the mixing measure.

Definitions (thesis ch. 7; PHYSICS.md section 5):
  container angle    theta(t) = theta0 sin(2 pi f t), t from the start of the oscillation
  heap asymmetry     phi_rel = angle of the bed's mass centre about the pivot, measured in
                     the container from its symmetry line (positive towards +theta);
                     per cycle A_k = (phi_rel(phase 0) - phi_rel(phase 1/2)) / 2, where
                     phase 0 and 1/2 are the two passages through theta = 0. Mirror-image
                     heaps below and above f_crit give A of opposite sign; A = 0 at f_crit.
  heap swing         per cycle S_k = (max - min of phi_rel over the cycle) / 2: how far the
                     heap shifts inside the container. Below and above f_crit the heap moves
                     from wall to wall (degrees); at f_crit it is symmetric and nearly
                     stagnant (S -> 0: the bed rocks with the container, its mass centre
                     draws a circular arc). A second, sign-free criterion for f_crit.
  fluctuation energy (thesis eq. 7.9): translational per unit mass sum m |v - V|^2 / (2 M),
                     V the mass-centre velocity; rotational per unit moment of inertia
                     sum I (w - <w>)^2 / (2 sum I), I = 1/2 m r^2: the disc's, which is what
                     LIGGGHTS' nve/sphere integrates in 2D (fix_nve_sphere.cpp).
                     For a bed that moves nearly rigidly with the container this is
                     mostly the bed's rigid rotation about its mass centre,
                     Omega^2 R_g^2 / 2 (R_g^2 = sum m |r - r_c|^2 / M, the bed's spread):
                     99.9 % of it in the unary bed at 2.6 Hz. Reported beside it: the
                     relative part, the same sum with v taken relative to the container
                     (v - Omega x r: frame-independent, what the bed does inside the
                     container) and R_g.
  mixing (binary)    cells of radial and mid-arc size alpha d0 (alpha = 5),
                     d0 = ((N1 d1^3 + N2 d2^3)/(N1 + N2))^(1/3); per non-empty cell the
                     large-particle concentration c_i = N_large,i / N_i; mean and standard
                     deviation over non-empty cells. Both are fitted with
                     s(t) = s0 exp(-lambda t f) (lambda per cycle) over the first 5 and all
                     cycles: the mean (the thesis' sigma_2 bar; lambda_mean_*, to compare
                     with its lambda(3 Hz) ~ 0.09; it tends to 198/1518 = 0.13, not 0, when
                     mixed) and the standard deviation (the segregation intensity, which
                     falls to the random-mixture level; lambda_std_*). Also the excess
                     of the mean over the well-mixed value c_inf = N2/(N1+N2),
                     (mean - c_inf) = a exp(-lambda t f) (lambda_excess_*), which unlike
                     the thesis' form has the right limit.

Usage: sector_diagnostics.py RUN_DIR [--out DIR] [--skip-cycles 2]
"""
import argparse
import csv
import math
import os
import sys

import numpy as np

from drycoat.constants import GRAVITY

from drycoat.liggghts_dump import DumpError, read_dump  # noqa: F401  (also used by the tests)
from drycoat.particle_series import ParticleSeries
from drycoat.fileio import WriteError, atomic_open, read_json, run_stage, save_figure, write_json_atomic

ALPHA = 5.0


def container_angle(t, theta0_deg, f):
    return math.radians(theta0_deg) * math.sin(2 * math.pi * f * t)


def to_container(x, y, theta):
    """Lab -> container frame (undo the rotation theta about the pivot)."""
    c, s = math.cos(-theta), math.sin(-theta)
    return c * x - s * y, s * x + c * y


def mass_centre_angle(xc, yc):
    """Angle of a point about the pivot from the downward vertical, positive towards +x."""
    return math.atan2(xc, -yc)


def container_frame_to_lab(fr, t, theta0_deg, f):
    """A frame dumped in the container's frame (positions in container coordinates,
    velocities and spins relative to the container) -> lab: x = R(theta) r,
    v = R(theta)(v_rel + Omega x r), omega = omega_rel + Omega (PHYSICS.md section 5)."""
    th = container_angle(t, theta0_deg, f)
    w = container_rate(t, theta0_deg, f)
    c, s = math.cos(th), math.sin(th)
    x, y = fr["x"], fr["y"]
    vx, vy = fr["vx"] - w * y, fr["vy"] + w * x
    out = dict(fr)
    out.update(x=c * x - s * y, y=s * x + c * y, vx=c * vx - s * vy, vy=s * vx + c * vy, omegaz=fr["omegaz"] + w)
    return out


def bessel_j1(x, terms=30):
    """J1(x) by its power series sum (-1)^k (x/2)^(2k+1) / (k! (k+1)!) (|x| < 3 here)."""
    s, term = 0.0, x / 2
    for k in range(terms):
        s += term
        term *= -(x / 2) ** 2 / ((k + 1) * (k + 2))
    return s


def rigid_bed_frequency(theta0_deg, L, g=GRAVITY):
    """The frequency at which a bed moving rigidly with the container feels no net torque
    about the pivot at the oscillation's frequency (PHYSICS.md section 5). The walls must
    supply sum_i m_i r_i (r_i theta'' + g sin(theta + phi_i)) (r_i, phi_i: a disc's radius
    and angle in the container); with theta = theta0 sin(w t), sin(theta0 sin wt) = 2 sum
    J_2k+1(theta0) sin((2k+1) wt) and cos(theta0 sin wt) has no odd harmonics, so its
    fundamental is (2 g J1(theta0) M y_c - I_p theta0 w^2) sin(w t), I_p = sum m r^2 the
    moment of inertia about the pivot, y_c = sum m r cos(phi) / M the mass centre's depth
    below it along the container's symmetry line. It changes sign at
        w^2 = 2 g J1(theta0) / (theta0 L),   L = I_p / (M y_c),
    the length of the equivalent physical pendulum: below gravity drives the heap down the
    container, above the bed's inertia does, the other way."""
    th0 = math.radians(theta0_deg)
    return math.sqrt(2 * g * bessel_j1(th0) / (th0 * L)) / (2 * math.pi)


def pendulum_length(r, phi, m):
    """L = sum m r^2 / sum m r cos(phi) (container polar coordinates of the discs)."""
    return float(np.dot(m, r * r) / np.dot(m, r * np.cos(phi)))


def rigid_bed_lower_bound(theta0_deg, R2, psi_deg, g=GRAVITY):
    """The smallest rigid-bed frequency of any bed inside the sector. L = sum m r^2 / sum m
    r cos(phi) is a mass-weighted mediant of the discs' r / cos(phi) (all cos(phi) > 0 for
    psi < 180 deg), so it never exceeds the largest of them, R2 / cos(psi/2) at the outer
    corners: the bound is reached by a bed gathered in the two corners. (A thin layer
    spread evenly over the outer arc has L = R2 (psi/2) / sin(psi/2), a higher frequency.)"""
    return rigid_bed_frequency(theta0_deg, R2 / math.cos(math.radians(psi_deg) / 2), g)


class SectorRunError(RuntimeError):
    """The run lost particles or let them through the container's walls."""


def container_polar(fr, theta):
    """Discs' centres in the container's polar coordinates (r, phi from its symmetry line)."""
    xr, yr = to_container(fr["x"], fr["y"], theta)
    return np.hypot(xr, yr), np.arctan2(xr, -yr)


def escaped(r, phi, rad, R1, R2, psi):
    """Number of discs (container polar coordinates r, phi; radii rad) whose centre lies
    beyond a wall by more than a radius: particles that tunnelled through a wall (too large
    a time step, too soft)."""
    out = (r > R2 + rad) | (r < R1 - rad) | (np.abs(phi) * r > psi / 2 * r + rad)
    return int(out.sum())


def relative_fluctuation(fr, omega):
    """The fluctuation energy of the velocities relative to the container,
    u = v - Omega x r (lab positions about the pivot, lab velocities; Omega along z):
    sum m |u - U|^2 / (2 M), U the mass-mean of u (J/kg), and the bed's radius of gyration
    about its mass centre, R_g = (sum m |r - r_c|^2 / M)^(1/2) (m). Then eq. 7.9's
    translational energy is exactly this + Omega^2 R_g^2 / 2 + Omega sum m (u - U).(e_z x
    (r - r_c)) / M (the rigid rotation and a cross term)."""
    m, x, y = fr["mass"], fr["x"], fr["y"]
    ux, uy = fr["vx"] + omega * y, fr["vy"] - omega * x
    M = m.sum()
    dux, duy = ux - np.dot(m, ux) / M, uy - np.dot(m, uy) / M
    dx, dy = x - np.dot(m, x) / M, y - np.dot(m, y) / M
    return 0.5 * float(np.dot(m, dux ** 2 + duy ** 2)) / M, math.sqrt(float(np.dot(m, dx ** 2 + dy ** 2)) / M)


def container_rate(t, theta0_deg, f):
    """Omega = theta'(t) of theta = theta0 sin(2 pi f t)."""
    return math.radians(theta0_deg) * 2 * math.pi * f * math.cos(2 * math.pi * f * t)


def fluctuation_energy(fr):
    """Thesis eq. 7.9: translational fluctuation energy per unit mass,
    sum m |v - V|^2 / (2 sum m) (J/kg), V the mass-centre velocity, and rotational per unit
    moment of inertia, sum I (w - <w>)^2 / (2 sum I) (1/s^2), <w> the inertia-weighted mean
    spin, I = (1/2) m r^2: discs, as LIGGGHTS' nve/sphere integrates them in 2D."""
    m, vx, vy, w, r = fr["mass"], fr["vx"], fr["vy"], fr["omegaz"], fr["radius"]
    M = m.sum()
    V = (np.dot(m, vx) / M, np.dot(m, vy) / M)
    trans = 0.5 * np.dot(m, (vx - V[0]) ** 2 + (vy - V[1]) ** 2) / M
    inertia = 0.5 * m * r ** 2
    wbar = np.dot(inertia, w) / inertia.sum()
    rot = 0.5 * np.dot(inertia, (w - wbar) ** 2) / inertia.sum()
    return trans, rot


def mixing_cells(r, phi, is_large, R1, R2, psi, d0, alpha=ALPHA):
    """Large-particle concentration statistics over non-empty cells (container frame
    polar coordinates r, phi). Returns (mean, std, n_cells)."""
    h = alpha * d0
    nr = max(1, int(math.floor((R2 - R1) / h)))
    ring = np.clip(((r - R1) / h).astype(int), 0, nr - 1)
    conc = []
    for k in range(nr):
        rm = R1 + (k + 0.5) * h
        na = max(1, int(math.floor(psi * rm / h)))
        sel = ring == k
        if not sel.any():
            continue
        cell = np.clip(((phi[sel] + psi / 2) / (psi / na)).astype(int), 0, na - 1)
        large = is_large[sel]
        for c in np.unique(cell):
            inc = cell == c
            conc.append(large[inc].sum() / inc.sum())
    conc = np.array(conc)
    # thesis eq. 7.14: the sample standard deviation over the N_c non-empty cells (N_c - 1)
    return float(conc.mean()), float(conc.std(ddof=1)) if len(conc) > 1 else 0.0, len(conc)


def fit_decay(cycles, s):
    """Least squares of ln s = ln s0 - lambda * cycles. Returns (s0, lambda)."""
    cycles, s = np.asarray(cycles, float), np.asarray(s, float)
    ok = s > 0                      # (points at or below zero have no logarithm: left out)
    if ok.sum() < 2:
        return None, None
    A = np.vstack([np.ones(ok.sum()), cycles[ok]]).T
    coef, *_ = np.linalg.lstsq(A, np.log(s[ok]), rcond=None)
    return float(math.exp(coef[0])), float(-coef[1])


def analyse(run, out=None, skip_cycles=2, plots=True):
    rec = read_json(os.path.join(run, "sector.json"))
    p, bed = rec["params"], rec["bed"]
    f, th0, dt = p["f"], bed["theta0_deg"], rec["dt"]
    R1, R2, psi = bed["R1"], bed["R2"], math.radians(bed["psi_deg"])
    frames = read_dump(os.path.join(run, "dump.sector"))
    raw = frames
    if rec.get("frame") == "container":
        frames = [(step, container_frame_to_lab(fr, step * dt, th0, f)) for step, fr in frames]
    out = out or os.path.join(run, "report")
    os.makedirs(out, exist_ok=True)
    types = bed["types"]
    binary = len(types) > 1
    if binary:
        n1, n2 = types[0]["n"], types[1]["n"]
        d0 = ((n1 * types[0]["d"] ** 3 + n2 * types[1]["d"] ** 3) / (n1 + n2)) ** (1 / 3)
    rows = []
    n0 = len(frames[0][1]["x"]) if frames else 0
    escaped_max = 0
    for step, fr in frames:
        t = step * dt
        th = container_angle(t, th0, f)
        if len(fr["x"]) != n0:
            raise SectorRunError(f"{run}: {n0 - len(fr['x'])} particles lost from the dump at step {step}")
        rr, ph = container_polar(fr, th)
        escaped_max = max(escaped_max, escaped(rr, ph, fr["radius"], R1, R2, psi))
        m = fr["mass"]
        M = m.sum()
        xc, yc = np.dot(m, fr["x"]) / M, np.dot(m, fr["y"]) / M
        xcc, ycc = to_container(xc, yc, th)
        trans, rot = fluctuation_energy(fr)
        rel, rg = relative_fluctuation(fr, container_rate(t, th0, f))
        row = {"t": t, "cycle": t * f, "theta": th, "xc": xc, "yc": yc,
               "phi_rel": mass_centre_angle(xcc, ycc), "e_trans": trans, "e_rot": rot, "e_trans_rel": rel,
               "gyration_radius": rg,
               "pendulum_length": pendulum_length(rr, ph, m)}
        if binary:
            mean, std, nc = mixing_cells(rr, ph, fr["type"] == 2, R1, R2, psi, d0)
            row.update(conc_mean=mean, conc_std=std, cells=nc)
        rows.append(row)
    with atomic_open(os.path.join(out, "timeseries.csv"), newline="") as fh:
        w = csv.DictWriter(fh, fieldnames=list(rows[0]))
        w.writeheader()
        w.writerows(rows)
    # per cycle: values at the quarter phases (nearest dump)
    cyc = np.array([r["cycle"] for r in rows])
    n_cycles = int(math.floor(cyc[-1] + 0.5 / p["dumps_per_cycle"]))   # last dump ends the run
    per = []
    for k in range(n_cycles):
        def at(phase):
            i = int(np.argmin(abs(cyc - (k + phase))))
            return rows[i]
        sel = [r for r in rows if k <= r["cycle"] < k + 1]
        phis = [r["phi_rel"] for r in sel]
        per.append({"cycle": k + 1, "swing": 0.5 * (max(phis) - min(phis)), "phi_rel_0": at(0.0)["phi_rel"],
                    "phi_rel_q": at(0.25)["phi_rel"],
                    "phi_rel_h": at(0.5)["phi_rel"], "phi_rel_3q": at(0.75)["phi_rel"],
                    "asymmetry": 0.5 * (at(0.0)["phi_rel"] - at(0.5)["phi_rel"]),
                    "e_trans": float(np.mean([r["e_trans"] for r in sel])),
                    "e_rot": float(np.mean([r["e_rot"] for r in sel])),
                    "e_trans_rel": float(np.mean([r["e_trans_rel"] for r in sel])),
                    "gyration_radius": float(np.mean([r["gyration_radius"] for r in sel]))})
    with atomic_open(os.path.join(out, "cycles.csv"), newline="") as fh:
        w = csv.DictWriter(fh, fieldnames=list(per[0]) if per else ["cycle"])
        w.writeheader()
        w.writerows(per)
    if per and skip_cycles >= len(per):        # a short run: judged on its last cycle, and says so
        print(f"sector_diagnostics: {len(per)} cycle(s), fewer than skip_cycles + 1 = {skip_cycles + 1}: "
              f"asymmetry from the last cycle only")
        skip_cycles = len(per) - 1
    used = [c["asymmetry"] for c in per[skip_cycles:]]
    swings = [c["swing"] for c in per[skip_cycles:]]
    summary = {"f": f, "bed": p["bed"], "cycles": n_cycles, "judged_from_cycle": skip_cycles + 1,
               "asymmetry_deg": math.degrees(float(np.mean(used))),
               "asymmetry_sem_deg": (math.degrees(float(np.std(used) / math.sqrt(max(1, len(used) - 1))))
                                     if used else None),
               "swing_deg": math.degrees(float(np.mean(swings))) if swings else None,
               "mean_e_trans": float(np.mean([c["e_trans"] for c in per])) if per else None,
               "mean_e_trans_rel": float(np.mean([c["e_trans_rel"] for c in per])) if per else None,
               "gyration_radius_end_m": rows[-1]["gyration_radius"] if rows else None,
               "particle_steps_per_s": rec.get("particle_steps_per_s"), "wall_s": rec.get("wall_s"),
               "escaped_max": escaped_max}
    # the rigid-bed estimate of f_crit from this run's own bed (its pendulum length over the
    # analysed cycles)
    skip_t = skip_cycles / f
    used_rows = [r for r in rows if r["t"] >= skip_t] or rows
    summary["r_mass_centre_m"] = float(np.mean([math.hypot(r["xc"], r["yc"]) for r in used_rows]))
    summary["pendulum_length_m"] = float(np.mean([r["pendulum_length"] for r in used_rows]))
    summary["f_rigid_bed_hz"] = rigid_bed_frequency(th0, summary["pendulum_length_m"], p["g"]) if p["g"] > 0 else None
    summary["f_rigid_bed_lower_bound_hz"] = (rigid_bed_lower_bound(th0, R2, bed["psi_deg"], p["g"])
                                             if p["g"] > 0 else None)
    if binary:
        c = [r["cycle"] for r in rows]
        first5 = [i for i, x in enumerate(c) if x <= 5]
        # the mean tends to the bed's large-particle fraction, not to 0: the decay of the
        # excess over it, (mean - c_inf) = a exp(-lambda cycles), is the better-posed rate
        c_inf = n2 / (n1 + n2)
        series = {"mean": [r["conc_mean"] for r in rows], "std": [r["conc_std"] for r in rows]}
        series["excess"] = [m - c_inf for m in series["mean"]]
        for key, s in series.items():
            lam5 = fit_decay([c[i] for i in first5], [s[i] for i in first5])[1] if len(first5) > 2 else None
            s0_all, lam_all = fit_decay(c, s)
            summary.update({f"lambda_{key}_first5": lam5, f"lambda_{key}_all": lam_all, f"fit0_{key}_all": s0_all})
            if key != "excess":
                summary.update({f"conc_{key}_start": s[0], f"conc_{key}_end": s[-1]})
        summary["c_inf"] = c_inf
    write_json_atomic(os.path.join(out, "summary.json"), summary, indent=1)
    if escaped_max:
        raise SectorRunError(f"{run}: up to {escaped_max} particles outside the container's walls "
                             "(tunnelled: lower the time step, steps_per_contact up)")
    if plots:
        make_plots(rows, per, frames, rec, out, summary)
        # ParaView: the frame the run was made in (container: its coordinates, walls still)
        write_series(raw, dt, os.path.join(out, "particles"))
        write_wall_series(run, dt, os.path.join(out, "walls"))
    return summary


def write_wall_series(run, dt, base):
    """The container's walls as LIGGGHTS dumped them (walls_<step>.stl) as a ParaView
    series, so that the walls turn with the particles."""
    import glob
    import meshio
    files = sorted(glob.glob(os.path.join(run, "walls_*.stl")), key=lambda f: int(f.rsplit("_", 1)[1][:-4]))
    series = ParticleSeries(base)
    for f in files:
        m = meshio.read(f)
        series.add_surface(int(f.rsplit("_", 1)[1][:-4]) * dt, m.points, m.cells_dict["triangle"])
    if not files:                                   # container frame: the walls stand still
        m = meshio.read(os.path.join(run, "walls.stl"))
        series.add_surface(0.0, m.points, m.cells_dict["triangle"])
    return series.close()


def write_series(frames, dt, base):
    """The discs as a ParaView time series (z = 0; the frames as dumped: lab or container
    coordinates): speed, type, spin."""
    series = ParticleSeries(base)
    for step, fr in frames:
        n = len(fr["x"])
        v = np.column_stack([fr["vx"], fr["vy"], np.zeros(n)])
        series.add(step * dt, np.column_stack([fr["x"], fr["y"], np.zeros(n)]),
                   {"velocity": v, "speed": np.linalg.norm(v, axis=1), "type": fr["type"].astype(float),
                    "omegaz": fr["omegaz"], "radius": fr["radius"]})
    return series.close()


def make_plots(rows, per, frames, rec, out, summary):
    import matplotlib
    matplotlib.use("Agg")
    import matplotlib.pyplot as plt
    from matplotlib.collections import PatchCollection
    from matplotlib.patches import Circle
    bed, p = rec["bed"], rec["params"]
    f = p["f"]
    t = np.array([r["t"] for r in rows])
    fig, ax = plt.subplots(2, 2, figsize=(10, 7))
    ax[0, 0].plot([r["xc"] * 1e3 for r in rows], [r["yc"] * 1e3 for r in rows], lw=0.6)
    ax[0, 0].set_title("mass-centre locus (lab, mm)")
    ax[0, 0].set_aspect("equal")
    ax[0, 1].plot(t * f, [math.degrees(r["phi_rel"]) for r in rows], lw=0.7, label="mass centre in container")
    ax[0, 1].plot(t * f, [math.degrees(r["theta"]) for r in rows], lw=0.7, label="container angle")
    ax[0, 1].set_xlabel("cycles")
    ax[0, 1].set_ylabel("deg")
    ax[0, 1].legend(fontsize=7)
    ax[1, 0].semilogy(t * f, [max(r["e_trans"], 1e-12) for r in rows], lw=0.7, label="translational (J/kg)")
    ax[1, 0].semilogy(t * f, [max(r["e_rot"], 1e-12) for r in rows], lw=0.7,
                      label="rotational (1/s², per unit inertia)")
    ax[1, 0].set_xlabel("cycles")
    ax[1, 0].set_ylabel("fluctuation energy (thesis eq. 7.9)")
    ax[1, 0].legend(fontsize=7)
    if "conc_std" in rows[0]:
        c = t * f
        ax[1, 1].plot(c, [r["conc_std"] for r in rows], label="std of large-particle concentration")
        ax[1, 1].plot(c, [r["conc_mean"] for r in rows], label="mean concentration")
        for key, col in (("std", "C0"), ("mean", "C1")):
            lam = summary.get(f"lambda_{key}_all")
            if lam is not None:
                s0 = summary[f"fit0_{key}_all"]
                ax[1, 1].plot(c, s0 * np.exp(-lam * c), "--", color=col, lw=0.8,
                              label=f"fit (all cycles), lambda = {lam:.3f}/cycle")
        n_types = [t["n"] for t in bed["types"]]
        ax[1, 1].axhline(n_types[1] / sum(n_types), color="0.6", lw=0.6, label="well-mixed mean")
        ax[1, 1].legend(fontsize=7)
        ax[1, 1].set_xlabel("cycles")
    else:
        ax[1, 1].plot([c["cycle"] for c in per], [math.degrees(c["asymmetry"]) for c in per], "o-")
        ax[1, 1].set_xlabel("cycle")
        ax[1, 1].set_ylabel("heap asymmetry A (deg)")
    fig.suptitle(f"{p['bed']} bed, f = {f} Hz")
    fig.tight_layout()
    save_figure(fig, os.path.join(out, "diagnostics.png"), dpi=100)
    plt.close(fig)
    # snapshots: end of the run and the quarter phases of the last cycle
    cyc = np.array([s * rec["dt"] * f for s, _ in frames])
    last = int(math.floor(cyc[-1] + 0.5 / p["dumps_per_cycle"]))
    picks = [("end", len(frames) - 1)]
    if last >= 1:
        for q in (0.0, 0.25, 0.5, 0.75):
            picks.append((f"cycle{last}_phase{q:.2f}", int(np.argmin(abs(cyc - (last - 1 + q))))))
    half = math.radians(bed["psi_deg"]) / 2
    for name, i in picks:
        step, fr = frames[i]
        th = container_angle(step * rec["dt"], bed["theta0_deg"], f)
        fig, ax = plt.subplots(figsize=(5, 5))
        circles = [Circle((x * 1e3, y * 1e3), r * 1e3) for x, y, r in zip(fr["x"], fr["y"], fr["radius"])]
        col = PatchCollection(circles, facecolor=["tab:orange" if tt == 2 else "tab:blue" for tt in fr["type"]],
                              edgecolor="none")
        ax.add_collection(col)
        phis = np.linspace(-half, half, 60) + th
        for R in (bed["R1"], bed["R2"]):
            ax.plot(R * 1e3 * np.sin(phis), -R * 1e3 * np.cos(phis), "k", lw=1)
        for ph in (-half + th, half + th):
            ax.plot([bed["R1"] * 1e3 * math.sin(ph), bed["R2"] * 1e3 * math.sin(ph)],
                    [-bed["R1"] * 1e3 * math.cos(ph), -bed["R2"] * 1e3 * math.cos(ph)], "k", lw=1)
        ax.set_aspect("equal")
        ax.set_xlim(-bed["R2"] * 1e3, bed["R2"] * 1e3)
        ax.set_ylim(-bed["R2"] * 1.05e3, 0.2 * bed["R2"] * 1e3)
        ax.set_title(f"{p['bed']}, f={f} Hz, t={step * rec['dt']:.3f} s, theta={math.degrees(th):.1f} deg", fontsize=8)
        save_figure(fig, os.path.join(out, f"snapshot_{name}.png"), dpi=100)
        plt.close(fig)


def main(argv=None):
    ap = argparse.ArgumentParser(description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter)
    ap.add_argument("run")
    ap.add_argument("--out")
    ap.add_argument("--skip-cycles", type=int, default=2)
    a = ap.parse_args(argv)
    try:
        s = analyse(a.run, a.out, a.skip_cycles)
    except (SectorRunError, DumpError) as e:
        print(f"sector diagnostics: FAILED: {e}", file=sys.stderr)
        return 3
    except WriteError:          # an output that could not be written: run_stage's one line names it
        raise
    except (OSError, ValueError, KeyError) as e:      # sector.json missing or not the sector stage's
        print(f"sector diagnostics: FAILED: {os.path.join(a.run, 'sector.json')}: {e}", file=sys.stderr)
        return 3
    print("sector diagnostics: " + ", ".join(f"{k}={v:.4g}" if isinstance(v, float) else f"{k}={v}"
                                              for k, v in s.items()))
    return 0


if __name__ == "__main__":
    sys.exit(run_stage(main))
