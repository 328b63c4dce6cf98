#!/usr/bin/python3
"""Air-particle mixture in the hybridizer: driftFluxFoam (algebraic-slip / drift-flux
mixture) + MRF + k-epsilon, transient, on the castellated mesh (castellated.py; why:
openfoam-cases/MIXTURE.md). The case layer on caserunner: template hybridizer-drift/.

The model (thesis section 5.3; PHYSICS.md section 2, "Mixture cases"):
  mixture density  rho_m = alpha rho_p + (1 - alpha) rho_air
  mixture velocity U (mass averaged), drift velocity U_dm = (rho_air / rho_m) V0
  V0 = (1 - alpha) v_pq,  v_pq = tau_p g,  tau_p = rho_p d_p^2 / (18 mu_air)
  (the algebraic slip v_pq = tau_pq a with a = g, and the drift of the ASM,
  U_dm = v_pq (1 - alpha rho_p / rho_m) = (1 - alpha) (rho_air / rho_m) v_pq (Manninen et al.
  1996): driftFluxFoam's 'simple' model with a = 0; its V0 is one constant vector, so the
  centrifugal part of the thesis' a cannot be given to it)
  particle fraction  d(alpha)/dt + div(alpha U) + div(alpha U_dm) = div(nu_t grad alpha)
  (the solver's turbulent diffusion of alpha, Schmidt number 1)
  mixture viscosity mu_m = mu_air ('plastic' with coefficient 0: no particle viscosity)

A case starts either at rest (t = 0) or, with --init CASE, from another mixture case's
latest written time (its U, p_rgh, k, epsilon, nut, phi; the particle fraction set
uniform to `alpha`): the scene spins the air up once and starts every fraction from it.
The solver runs to t_end; the fields are averaged over the last t_avg seconds
(fieldAverage: UMean, pMean, alpha.particlesMean, kMean).

Verdict (mixture.json), from what the solver wrote:
  diverged   a NaN, a floating-point exception, a Courant number beyond 1e3
  failed     any other non-zero exit or fatal error
  bounded    alpha within [-1e-6, 1] over every step (the log's Min/Max(alpha))
  mass       the particle volume int(alpha dV) (volFieldValue every step): largest
             relative change from the first step, against mass_tol
  steady     the probes' mean |U| over the first and second half of the averaging window
             differ by less than steady_tol x the fastest probe's mean
A run that diverged, failed, lost particle mass beyond mass_tol or left alpha's bounds
exits 3; one that ran but is not statistically steady exits 3 too unless --keep-unsteady.

Usage: mixture.py --cmesh CMESH_DIR --mesh MESH_DIR --case CASE_DIR [--init CASE] [key=value ...]
"""
import argparse
import math
import os
import re
import shutil
import sys
import time

from drycoat import caserunner
from drycoat import airflow  # (omega, probe points, radial lines: the single-phase case's places)

from drycoat.constants import GRAVITY
from drycoat.params import Param, ParamError, ParamSet
from drycoat.fileio import read_json, read_text, run_stage, write_json_atomic, write_text_atomic

TEMPLATE = os.path.join(os.path.dirname(os.path.abspath(__file__)), "hybridizer-drift")
CORES = os.cpu_count() or 1
APP = "driftFluxFoam"
RESTART_FIELDS = ("U", "p_rgh", "alpha.particles", "k", "epsilon")
INIT_FIELDS = ("U", "p_rgh", "k", "epsilon", "nut", "phi")
RECORD = "mixture.json"
CASE_RECORD = "drycoat-case.json"

PARAMS = ParamSet("mixture", [
    Param("alpha", 0.01, "-", "particle volume fraction at the start, uniform (0: the air alone)", (0.0, 0.3)),
    Param("d_p", 20e-6, "m", "particle diameter (Stokes relaxation time tau_p = rho_p d_p^2 / 18 mu_air)",
          (1e-7, 5e-4)),
    Param("rho_p", 2330.0, "kg/m3", "particle density (silicon 2330)", (100.0, 20000.0)),
    Param("t_end", 0.06, "s", "simulated time the case runs to", (1e-5, 100.0)),
    Param("t_avg", 0.01, "s", "averaging window before t_end (fieldAverage; the steadiness test halves it)",
          (1e-6, 100.0)),
    Param("max_co", 2.0, "-", "largest Courant number (adjustable time step; also the alpha Courant limit)",
          (0.05, 5.0)),
    Param("write_dt", 0.01, "s", "simulated time between written fields (a rerun after a kill continues from "
          "the latest)", (1e-6, 100.0)),
    Param("steady_tol", 0.03, "-", "allowed change of the probes' mean |U| between the averaging window's halves, "
          "relative to the fastest probe", (1e-4, 0.5)),
    Param("mass_tol", 1e-4, "-", "allowed relative change of the particle volume int(alpha dV)", (1e-9, 0.1)),
])
AIR = ParamSet("mixture-air", [airflow.PARAMS.params[k] for k in ("rpm", "nprocs", "nu_air", "rho_air")])


def tau_p(p):
    """Stokes relaxation time of a particle in air (s): rho_p d_p^2 / (18 mu_air)."""
    return p["rho_p"] * p["d_p"] ** 2 / (18.0 * p["rho_air"] * p["nu_air"])


def check(p):
    """Checks that need no computed result."""
    if p["t_avg"] >= p["t_end"]:
        raise ParamError(f"t_avg={p['t_avg']:g}: the averaging window must be shorter than t_end={p['t_end']:g}")
    n = p["t_end"] / p["write_dt"]
    if abs(n - round(n)) > 1e-6 * max(n, 1):
        # the adjustable time step lands on write times: t_end one of them is written, with its averages
        raise ParamError(f"write_dt={p['write_dt']:g}: t_end={p['t_end']:g} must be a whole number of write_dt "
                         f"(the last fields and their averages are written at t_end)")
    return p


def fill_template(case, p, geo, t_start, t_name=None):
    tip = airflow.omega(p["rpm"]) * geo["scaled"]["blade_tip_radius"]
    k0 = 1.5 * (0.05 * tip) ** 2                   # 5 % intensity at tip speed, as the single-phase case
    eps0 = 0.09 ** 0.75 * k0 ** 1.5 / (0.1 * geo["scaled"]["chamber_depth"])
    g = GRAVITY
    h_min = geo["scaled"]["casing_radius"] / 50    # the smallest castellated cell at the default level
    tokens = {
        "ALPHA": f"{p['alpha']:.9g}", "K_INIT": f"{k0:.6g}", "EPSILON_INIT": f"{eps0:.6g}", "G_Y": f"{-g:g}",
        "OMEGA": f"{airflow.omega(p['rpm']):.15g}", "RPM": f"{p['rpm']:g}", "RHO_P": f"{p['rho_p']:.9g}",
        "NU": f"{p['nu_air']:.9g}", "RHO": f"{p['rho_air']:.9g}", "V0_Y": f"{-(1 - p['alpha']) * tau_p(p) * g:.9g}",
        "TAU_P": f"{tau_p(p):.6g}", "D_P": f"{p['d_p']:.6g}", "NPROCS": str(p["nprocs"]),
        "PREF_POINT": "(%.6g %.6g %.6g)" % tuple(geo["regions"]["probes"]["chamber_centre"]),
        "T_START": t_name or f"{t_start:.9g}", "T_END": f"{p['t_end']:.9g}",
        "T_AVG_START": f"{p['t_end'] - p['t_avg']:.9g}",
        "DT_INIT": f"{0.1 * p['max_co'] * h_min / tip:.6g}", "DT_MAX": f"{10 * p['max_co'] * h_min / tip:.6g}",
        "MAX_CO": f"{p['max_co']:g}", "WRITE_DT": f"{p['write_dt']:.9g}",
        "PROBES": "\n".join(f"            ({x:.6g} {y:.6g} {z:.6g})  // {n}"
                            for n, (x, y, z) in airflow.probe_points(geo)),
        "LINES": airflow.line_sets(geo),
    }
    caserunner.fill_template(TEMPLATE, case, tokens)
    if t_start > 0:
        os.rename(os.path.join(case, "0"), os.path.join(case, t_name or f"{t_start:.9g}"))


def copy_mesh(cmesh, case):
    src = os.path.join(cmesh, "constant", "polyMesh")
    if not os.path.isdir(src):
        raise caserunner.FoamError(f"{cmesh} has no constant/polyMesh: give a folder written by castellated.py")
    shutil.copytree(src, os.path.join(case, "constant", "polyMesh"))


def init_from(case, init, t_start):
    """The init case's latest fields (INIT_FIELDS) into case/<t_start>/."""
    for f in INIT_FIELDS:
        src = os.path.join(init, t_start, f)
        if os.path.exists(src):
            shutil.copy(src, os.path.join(case, t_start, f))
        elif f != "phi":
            raise caserunner.FoamError(f"{src} is missing: the init case has no complete written time")


def latest_time(case):
    ts = [t for t in caserunner.written_times(case) if float(t) > 0]
    return ts[-1] if ts else None


def same_case(case, p, geo, init, cm):
    try:
        rec = read_json(os.path.join(case, CASE_RECORD))
    except (OSError, ValueError):
        return False
    return (rec.get("mixture") == p and rec.get("geometry_id") == geo["geometry_id"] and rec.get("init") == init
            and rec.get("castellated") == cm)


def write_case_record(case, p, geo, mesh_dir, cmesh, init, t_start):
    rec = {"geometry_id": geo["geometry_id"], "geometry": geo["params"], "scaled": geo["scaled"], "mixture": p,
           "mesh_dir": os.path.abspath(mesh_dir),
           "castellated": read_json(os.path.join(cmesh, "castellated.json")), "init": init,
           "t_start": t_start, "omega_rad_per_s": airflow.omega(p["rpm"]),
           "tip_speed_m_per_s": airflow.omega(p["rpm"]) * geo["scaled"]["blade_tip_radius"], "tau_p_s": tau_p(p),
           "settling_velocity_m_per_s": tau_p(p) * GRAVITY, "regions": geo["regions"]}
    write_json_atomic(os.path.join(case, CASE_RECORD), rec, indent=1)


# ----------------------------------------------------------------------------------
# reading what the solver wrote
# ----------------------------------------------------------------------------------
STEP_RE = re.compile(r"(?m)^Courant Number mean: (\S+) max: (\S+)\s*\n(?:deltaT = \S+\s*\n)?Time = (\S+)")
ALPHA_RE = re.compile(r"Phase-1 volume fraction = (\S+)\s+Min\(alpha\.particles\) = (\S+)\s+"
                      r"Max\(alpha\.particles\) = (\S+)")


def parse_log(text):
    """Per time step: time, largest Courant number, and alpha's min and max after the
    step's last alpha solve. -> {"t": [...], "co_max": [...], "alpha_min": [...], "alpha_max": [...]}"""
    out = {"t": [], "co_max": [], "alpha_min": [], "alpha_max": []}
    marks = [(m.start(), float(m.group(3)), m.group(2)) for m in STEP_RE.finditer(text)]
    for i, (a, t, co) in enumerate(marks):
        b = marks[i + 1][0] if i + 1 < len(marks) else len(text)
        al = ALPHA_RE.findall(text[a:b])
        out["t"].append(t)
        out["co_max"].append(float(co))
        out["alpha_min"].append(float(al[-1][1]) if al else float("nan"))
        out["alpha_max"].append(float(al[-1][2]) if al else float("nan"))
    return out


def read_series(case, name, column=1):
    """postProcessing/<name>/<start>/*.dat over restarts: {time: value of `column`}."""
    base = os.path.join(case, "postProcessing", name)
    rows = {}
    for start in caserunner._times(base):
        for fn in sorted(os.listdir(os.path.join(base, start))):
            new = {}
            for line in read_text(os.path.join(base, start, fn)).splitlines():
                if line.startswith("#") or not line.strip():
                    continue
                v = line.split()
                new[float(v[0])] = float(v[column])
            if new:
                first = min(new)
                rows = {k: x for k, x in rows.items() if k < first}
                rows.update(new)
    return rows


def steadiness(times, speeds, t0, t1):
    """Mean |U| per probe over (t0, (t0+t1)/2] and ((t0+t1)/2, t1], time-weighted (the time
    step adjusts). -> (first-half means, second-half means, largest change / fastest mean)."""
    tm = 0.5 * (t0 + t1)

    def means(a, b):
        acc, tot = [0.0] * len(speeds[0]), 0.0
        for i in range(1, len(times)):
            if a < times[i] <= b:           # sample i stands for (t_i-1, t_i]: each counts in one half
                w = times[i] - times[i - 1]
                tot += w
                for j, s in enumerate(speeds[i]):
                    acc[j] += w * s
        return [x / tot for x in acc] if tot > 0 else None
    m1, m2 = means(t0, tm), means(tm, t1)
    if not m1 or not m2:
        return m1, m2, float("nan")
    return m1, m2, max(abs(x - y) for x, y in zip(m1, m2)) / max(max(m2), 1e-12)


def solver_text(case):
    """The solver's logs over restarts (caserunner.read_logs), with the first log's text
    before its first 'Time =' line put back: driftFluxFoam prints a step's Courant number
    (and deltaT) before its 'Time =' line, and read_logs keeps text from 'Time =' on."""
    logs = caserunner.solver_logs(case, APP)
    if not logs:
        return ""
    first = read_text(logs[0], errors="replace")
    m = re.search(r"(?m)^Time = ", first)
    return (first[:m.start()] if m else "") + caserunner.read_logs(case, APP)


def analyse(case, p, geo, names):
    text = solver_text(case)
    steps = parse_log(text)
    v = {"steps": len(steps["t"]), "solver_wall_s": caserunner.solver_wall(case, APP),
         "t_reached": steps["t"][-1] if steps["t"] else None}
    if "Continuity error cannot be removed" in text:
        v.update(status="failed", reason="the moving rotor faces leave a net flux through the closed device "
                 "(adjustPhi: 'Continuity error cannot be removed'), as on every castellated mesh of 8-12 cells per "
                 "radius tried; give more cells_per_radius (15 or more at the default geometry)")
        return v
    co = steps["co_max"]
    # the banner's "trapFpe: Floating point exception trapping enabled" is not one
    fpe = "sigFpe::sigHandler" in text or "Floating point exception (core dumped)" in text
    nan = any(not math.isfinite(x) for x in co) or any(
        not math.isfinite(x) for x in steps["alpha_min"][:-1] + steps["alpha_max"][:-1])   # the last may be mid-step
    if fpe or nan or any(c > 1e3 for c in co):
        v.update(status="diverged", reason="floating-point exception" if fpe else
                 "non-finite values" if nan else f"Courant number {max(co):.3g} > 1e3")
        return v
    if "FOAM FATAL" in text or not steps["t"]:
        v.update(status="failed", reason=f"OpenFOAM fatal error or no time step, see log.{APP}")
        return v
    if steps["t"][-1] < p["t_end"] * (1 - 1e-6):
        v.update(status="failed", reason=f"stopped at t = {steps['t'][-1]:g} s before t_end = {p['t_end']:g} s")
        return v
    v["courant_max"] = max(co)
    v["courant_max_last_step"] = co[-1]
    a_min = min(x for x in steps["alpha_min"] if math.isfinite(x))
    a_max = max(x for x in steps["alpha_max"] if math.isfinite(x))
    v["alpha_min"], v["alpha_max"] = a_min, a_max
    v["bounded"] = a_min >= -1e-6 and a_max <= 1.0
    vol = read_series(case, "particleVolume")
    ts = sorted(vol)
    if len(ts) < 2:
        v.update(status="failed", reason="no particle-volume record (postProcessing/particleVolume): the mass "
                 "cannot be checked")
        return v
    v0 = vol[ts[0]] if ts else 0.0
    v["particle_volume_m3"] = {"first": v0, "last": vol[ts[-1]] if ts else None}
    if p["alpha"] > 0 and v0 > 0:
        v["mass_drift_rel"] = max(abs(vol[t] - v0) for t in ts) / v0
        v["mass_drift_final_rel"] = (vol[ts[-1]] - v0) / v0
    else:
        v["mass_drift_rel"] = max((abs(vol[t]) for t in ts), default=0.0)   # alpha = 0: must stay 0 (m3)
    its, U = caserunner.read_probes(case)
    speeds = [[math.sqrt(sum(c * c for c in u)) for u in row] for row in U]
    t0, t1 = p["t_end"] - p["t_avg"], p["t_end"]
    m1, m2, drift = steadiness(its, speeds, t0, t1)
    v["probe_names"] = names
    v["probe_mean_speed_first_half"], v["probe_mean_speed_second_half"] = m1, m2
    v["probe_drift"] = drift
    tip = airflow.omega(p["rpm"]) * geo["scaled"]["blade_tip_radius"]
    if speeds and max(speeds[-1]) > 20 * tip:
        v.update(status="diverged", reason="probe speeds beyond 20 x the tip speed")
    elif not v["bounded"]:
        v.update(status="unbounded", reason=f"alpha left [0, 1]: min {a_min:.3g}, max {a_max:.3g}")
    elif p["alpha"] > 0 and v.get("mass_drift_rel", 0) > p["mass_tol"]:
        v.update(status="mass-lost", reason=f"particle volume changed by {v['mass_drift_rel']:.3g} (> mass_tol "
                 f"{p['mass_tol']:g})")
    elif not (drift < p["steady_tol"]):
        v.update(status="not-steady", reason=f"probe mean |U| changed by {drift:.3g} of the fastest between the "
                 f"averaging window's halves (steady_tol {p['steady_tol']:g})")
    else:
        v.update(status="steady", reason="bounded, mass kept, probes statistically steady")
    return v


def monitor(case, t_end):
    t0 = time.time()
    state = {"t_first": None}

    def mon(log):
        text = read_text(log, errors="replace")
        steps = parse_log(text[-20000:])
        if not steps["t"]:
            caserunner.progress(f"{APP}: starting")
            return
        done = [i for i, a in enumerate(steps["alpha_max"]) if math.isfinite(a)]   # the last step may be mid-way
        i = done[-1] if done else -1
        t = steps["t"][i]
        if state["t_first"] is None:
            state["t_first"] = t
        rate = (t - state["t_first"]) / max(time.time() - t0, 1e-9)
        left = (t_end - t) / rate if rate > 0 else float("nan")
        caserunner.progress(f"{APP}: t = {t:.6g} of {t_end:g} s, Co max {steps['co_max'][i]:.3g}, alpha in "
                            f"[{steps['alpha_min'][i]:.6g}, {steps['alpha_max'][i]:.6g}]; about {left:.0f} s left")
    return mon


def main(argv=None):
    ap = argparse.ArgumentParser(description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter)
    ap.add_argument("--cmesh", required=True, help="folder written by castellated.py")
    ap.add_argument("--mesh", required=True, help="folder written by meshes/hybridizer.py (geometry.json)")
    ap.add_argument("--case", required=True)
    ap.add_argument("--init", help="a mixture case to start from (its latest written time)")
    ap.add_argument("--keep-unsteady", action="store_true",
                    help="exit 0 for a run that is bounded and kept its mass but is not statistically steady (flagged "
                         "not-steady in mixture.json): a study compares it, flagged")
    ap.add_argument("params", nargs="*")
    a = ap.parse_args(argv)
    try:
        p = PARAMS.parse([x for x in a.params if x.split("=")[0] in PARAMS])
        p.update(AIR.parse([x for x in a.params if x.split("=")[0] not in PARAMS]))
        check(p)
    except ParamError as e:
        print(f"mixture: {e}", file=sys.stderr)
        return 2
    geo = read_json(os.path.join(a.mesh, "geometry.json"))
    cm = read_json(os.path.join(a.cmesh, "castellated.json"))
    if cm["geometry_id"] != geo["geometry_id"]:
        print(f"mixture: {a.cmesh} meshes another geometry than {a.mesh}", file=sys.stderr)
        return 2
    init = os.path.abspath(a.init) if a.init else None
    t_start = 0.0
    if init:
        lt = latest_time(init)
        try:
            init_status = read_json(os.path.join(init, RECORD)).get("status")
        except (OSError, ValueError):
            init_status = None
        if init_status not in ("steady", "not-steady"):
            print(f"mixture: --init {init} has not run to its end (mixture.json: {init_status})", file=sys.stderr)
            return 2
        if lt is None:
            print(f"mixture: --init {init} has no written time > 0", file=sys.stderr)
            return 2
        t_start = float(lt)          # the case's start folder is named lt, as the init case's
        if not p["t_end"] - p["t_avg"] > t_start:
            print(f"mixture: t_end={p['t_end']:g} - t_avg={p['t_avg']:g} must lie after the init case's time "
                  f"{t_start:g} s (the average starts after the start)", file=sys.stderr)
            return 2
    case = os.path.abspath(a.case)
    t_wall = time.time()
    fresh = os.environ.get("DRYCOAT_FRESH") == "1" or not same_case(case, p, geo, init, cm)
    try:
        if fresh:
            if os.path.exists(case):
                shutil.rmtree(case)
            os.makedirs(case)
            copy_mesh(a.cmesh, case)
            fill_template(case, p, geo, t_start, lt if init else None)
            if init:
                init_from(case, init, lt)
            write_case_record(case, p, geo, a.mesh, a.cmesh, init, t_start)
        rc, _, restarted = caserunner.run_solver(case, APP, p["nprocs"], RESTART_FIELDS, monitor(case, p["t_end"]),
                                                  initial_time=t_start)
    except caserunner.FoamError as e:
        print(f"mixture: {e}", file=sys.stderr)
        return 3
    names = [n for n, _ in airflow.probe_points(geo)]
    v = analyse(case, p, geo, names)
    v.update(exit_code=rc, restarted_from=restarted, nprocs=p["nprocs"], cells=cm["cells"], t_start=t_start,
             alpha=p["alpha"], rpm=p["rpm"])
    if rc != 0 and v["status"] not in ("diverged", "failed"):
        v.update(status="failed", reason=f"{APP} exit code {rc}: see log.{APP}")
    if v["status"] in ("steady", "not-steady"):
        caserunner.write_paraview(case)
        caserunner.remove_decomposition(case)
        v["y_plus"] = caserunner.y_plus(case, APP)
    write_text_atomic(os.path.join(case, "case.foam"), "")
    v["total_wall_s"] = time.time() - t_wall
    write_json_atomic(os.path.join(case, RECORD), v, indent=1)
    print(f"mixture: {v['status']} ({v['reason']}); alpha {p['alpha']:g}, {v['steps']} steps to t = "
          f"{v['t_reached']} s, {v['solver_wall_s']:.0f} s on {p['nprocs']} rank(s), {cm['cells']} cells"
          + (f", particle volume drift {v['mass_drift_rel']:.2e}" if 'mass_drift_rel' in v else "")
          + f"; ParaView: {os.path.join(case, 'case.foam')}")
    if v["status"] == "not-steady" and a.keep_unsteady:
        print("mixture: kept, flagged not-steady (--keep-unsteady)")
        return 0
    return 0 if v["status"] == "steady" else 3


if __name__ == "__main__":
    sys.exit(run_stage(main))
