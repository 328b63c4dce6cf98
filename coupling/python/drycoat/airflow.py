#!/usr/bin/python3
"""Steady air field of the hybridizer: simpleFoam + MRF + standard k-epsilon.

Steps (each writes log.<app> in the case folder):
  gmshToFoam -> patch types (foamDictionary) -> checkMesh -> decomposePar ->
  simpleFoam (mpirun when nprocs > 1) -> reconstructPar -> foamToVTK + case.foam
then the convergence check: the SIMPLE residual targets (residualControl) must be
reached with the probe speeds steady (largest change of a probe speed over the last
20 % of the iterations, relative to the fastest probe, below `probe_tol`), or the probes
must have settled (the probe-stop rule, `probe_stop`: their range over the last max(150,
30 %) iterations below probe_stop x the fastest, every initial residual 2.5 decades down;
the runner judges it at every iteration of the whole history, over restarts, and has the
solver write and stop STOP_LAG iterations after the first at which it holds, so that a run
resumed after a kill stops where the uninterrupted one does; it records both iterations in
probe_stop.json; the verdict judges the rule there and the iterations after it by their
drift), or, failing both, every
initial residual must have fallen by 2.5 decades with the probes steady to a fifth of
`probe_tol`. A NaN, a floating-point exception or a residual blow-up is
reported as divergence. The verdict goes to convergence.json; a run that diverged or
did not converge exits with status 3.

Usage: airflow.py --mesh MESH_DIR --case CASE_DIR [rpm=5000 nprocs=2 max_iter=2000 ...]
The case gets drycoat-case.json: the geometry id and the air parameters it was made with.
"""
import argparse
import json
import math
import os
import re
import shutil
import sys
import time

from drycoat import caserunner

from drycoat.params import Param, ParamError, ParamSet
from drycoat import hybridizer  # (the scale parameter's range)

from drycoat import ROOT  # noqa: E402
from drycoat.fileio import atomic_open, read_json, read_text, run_stage, write_json_atomic, write_text_atomic
TEMPLATE = os.path.join(ROOT, "openfoam-cases", "hybridizer-mrf")
CORES = os.cpu_count() or 1

# relaxation of each pressure-velocity algorithm: (consistent, p field factor, U/k/epsilon equation factor).
# SIMPLEC's usual U 0.9 stalls on the coarse tet mesh at 5000 rpm (initial residuals 0.05-0.1 and the
# probes swinging 17 % after 600 iterations, measured 2026-12-17): 0.7 as SIMPLE's
ALGORITHMS = {"simple": ("no", 0.3, 0.7), "simplec": ("yes", 1.0, 0.7)}

# The air stage owns rpm, air density and viscosity: it writes them into the case
# (MRFProperties omega, transportProperties nu and rho), where the drag fix and the DEM
# rotor read them; nothing downstream takes them as parameters of its own.
PARAMS = ParamSet("cfd", [
    Param("rpm", 5000.0, "rpm", "rotor speed (positive: rotation about +z)", (100.0, 30000.0)),
    Param("nprocs", min(2, CORES), "-", "MPI ranks of the CFD solver (at most the cores)", (1, CORES)),
    Param("max_iter", 2000, "-", "SIMPLE iteration limit", (10, 100000)),
    Param("write_every", 100, "-", "iterations between written times (the last two kept, over restarts; a rerun "
          "after a kill continues from the latest)", (1, 100000)),
    Param("tol_p", 2e-3, "-", "initial-residual target of p (residualControl)", (1e-12, 1e-1)),
    Param("tol_U", 2e-4, "-", "initial-residual target of U, k and epsilon", (1e-12, 1e-1)),
    Param("probe_tol", 0.01, "-", "allowed relative probe drift over the last 20 % of iterations", (1e-6, 0.5)),
    Param("probe_stop", 0.005, "-", "stop a run whose probe speeds ranged less than this fraction of the fastest "
          "probe over the last max(150, 30 %) iterations, every initial residual down 2.5 decades (0: run to the "
          "residual targets or max_iter)", (0.0, 0.1)),
    Param("algorithm", "simple", "-", "pressure-velocity coupling: simple (p relaxed 0.3, U, k, epsilon 0.7) or "
          "simplec (consistent SIMPLE, the thesis' own code's: p unrelaxed, U, k, epsilon 0.7)",
          choices=tuple(ALGORITHMS)),
    Param("nu_air", 1.5e-5, "m2/s", "kinematic viscosity of the air (20 C)", (1e-7, 1e-3)),
    Param("rho_air", 1.2, "kg/m3", "density of the air (20 C); for the drag and pressures in Pa", (0.01, 100.0)),
])
DEFAULTS = PARAMS.defaults()


def parse_params(pairs):
    return PARAMS.parse(pairs)


def check(p):
    """Checks of the air stage that need no computed result (ranges are the parameters')."""
    return p


def omega(rpm):
    return 2 * math.pi * rpm / 60.0


def tip_speed(p, geo_scaled):
    """Blade tip speed (m/s) at rpm for the scaled geometry."""
    return omega(p["rpm"]) * geo_scaled["blade_tip_radius"]


def rpm_for_scale(rpm_1x, scale):
    """Rotor speed of the device with every length multiplied by `scale` that keeps the
    blade-tip speed of the 1x device at rpm_1x (the thesis' scale study, section 5.4):
    U_tip = Omega R_tip, R_tip proportional to scale, so rpm = rpm_1x / scale.
    Refuses (ParamError naming `scale` and the accepted range) a scale outside the
    geometry's range, or one whose rpm would leave the air stage's rpm range."""
    s_lo, s_hi = hybridizer.PARAMS.params["scale"].range
    r_lo, r_hi = PARAMS.params["rpm"].range
    lo, hi = max(s_lo, rpm_1x / r_hi), min(s_hi, rpm_1x / r_lo)
    if not (isinstance(scale, (int, float)) and math.isfinite(scale) and lo <= scale <= hi):
        raise ParamError(f"scale={scale!r}: at constant tip speed (1x at {rpm_1x:g} rpm) the accepted range is "
                         f"{lo:.4g}..{hi:.4g} (geometry scale {s_lo:g}..{s_hi:g}, rpm {r_lo:g}..{r_hi:g})")
    return rpm_1x / scale


# ----------------------------------------------------------------------------------
# probe and line positions: the named places of the geometry record (meshes/hybridizer.py)
# ----------------------------------------------------------------------------------
def probe_points(geo):
    """[(name, (x, y, z))] of the geometry record's probes: the pitot positions (the middle
    of the pipe's return leg; the chamber centre in front of the hub, where the pipe's jet
    enters) and one point in the blade region between each pair of blades."""
    return [(n, tuple(x)) for n, x in geo["regions"]["probes"].items()]


def pipe_direction(geo):
    """Unit vector of the expected flow direction at pipe_mid (towards the axis)."""
    return geo["regions"]["pipe_mid_direction"]


def line_sets(geo):
    txt = []
    for name, (a, b) in geo["regions"]["radial_cuts"].items():
        txt.append(f"            {name} {{ type uniform; axis distance; start ({a[0]:.6g} {a[1]:.6g} {a[2]:.6g}); "
                   f"end ({b[0]:.6g} {b[1]:.6g} {b[2]:.6g}); nPoints 100; }}")
    return "\n".join(txt)


def fill_template(case, p, geo):
    k0 = 1.5 * (0.05 * omega(p["rpm"]) * geo["scaled"]["blade_tip_radius"]) ** 2  # 5 % intensity at tip speed
    L = 0.1 * geo["scaled"]["chamber_depth"]
    eps0 = 0.09 ** 0.75 * k0 ** 1.5 / L
    pref = geo["regions"]["pref_point"]
    tokens = {
        "K_INIT": f"{k0:.6g}", "EPSILON_INIT": f"{eps0:.6g}", "NU": f"{p['nu_air']:.9g}", "RHO": f"{p['rho_air']:.9g}",
        "OMEGA": f"{omega(p['rpm']):.15g}", "RPM": f"{p['rpm']:g}", "NPROCS": str(p["nprocs"]),
        "MAX_ITER": str(p["max_iter"]), "TOL_P": f"{p['tol_p']:g}", "TOL_U": f"{p['tol_U']:g}",
        "WRITE_EVERY": str(p["write_every"]),
        "CONSISTENT": ALGORITHMS[p["algorithm"]][0], "RELAX_P": f"{ALGORITHMS[p['algorithm']][1]:g}",
        "RELAX_U": f"{ALGORITHMS[p['algorithm']][2]:g}",
        "PREF_POINT": "(%.6g %.6g %.6g)" % tuple(pref),
        "PROBES": "\n".join(f"            ({x:.6g} {y:.6g} {z:.6g})  // {n}" for n, (x, y, z) in probe_points(geo)),
        "LINES": line_sets(geo),
    }
    caserunner.fill_template(TEMPLATE, case, tokens)


CASE_RECORD = "drycoat-case.json"
WALLS = ("chamber_walls", "rotor_walls", "pipe_walls")
ZONES = ("rotor_zone", "stator_zone")


def same_case(case, p, geo):
    """True if `case` was set up from these air parameters and this geometry: a rerun may
    continue it from its latest written time."""
    try:
        rec = read_json(os.path.join(case, CASE_RECORD))
    except (OSError, ValueError):
        return False
    return rec.get("air") == p and rec.get("geometry_id") == geo["geometry_id"]


def write_case_record(case, p, geo, mesh_dir):
    """What the case was made from: the geometry (its id and parameters) and the air
    parameters. The DEM stages compare it with the walls they are given."""
    rec = {"geometry_id": geo["geometry_id"], "geometry": geo["params"], "air": p,
           "mesh_dir": os.path.abspath(mesh_dir),
           "omega_rad_per_s": omega(p["rpm"]), "tip_speed_m_per_s": tip_speed(p, geo["scaled"]),
           "regions": geo["regions"]}
    with atomic_open(os.path.join(case, CASE_RECORD)) as f:
        json.dump(rec, f, indent=1)


def foam_entry(text, key, path):
    """Value text of the first `key value;` entry of a dictionary's text (comments removed)."""
    m = re.search(r"(?m)^\s*" + re.escape(key) + r"\s+([^;]+);", text)
    if not m:
        raise caserunner.FoamError(f"{path}: no entry '{key}'")
    return m.group(1).strip()


def read_foam_entry(path, key):
    """Value text of a top-level `key value;` entry of an OpenFOAM dictionary."""
    return foam_entry(re.sub(r"//.*", "", read_text(path)), key, path)


def air_block(tp):
    """The text of transportProperties that holds the air's nu and rho: the whole file for
    the single-phase case; for a two-phase (drift-flux) case, `phases (dispersed continuous);`,
    the continuous phase's sub-dictionary (the air, whose rho and mu the drag takes)."""
    text = re.sub(r"(?s)/\*.*?\*/", "", re.sub(r"//.*", "", read_text(tp)))
    m = re.search(r"(?m)^\s*phases\s*\(\s*(\w+)\s+(\w+)\s*\)\s*;", text)
    if not m:
        return text
    b = re.search(r"(?m)^\s*" + re.escape(m.group(2)) + r"\s*\{", text)
    if not b:
        raise caserunner.FoamError(f"{tp}: phases ({m.group(1)} {m.group(2)}) but no '{m.group(2)}' sub-dictionary")
    depth = 0
    for i in range(b.end() - 1, len(text)):        # to the matching brace (sub-dictionaries nest)
        depth += {"{": 1, "}": -1}.get(text[i], 0)
        if depth == 0:
            return text[b.end():i]
    raise caserunner.FoamError(f"{tp}: the '{m.group(2)}' sub-dictionary is not closed")


def case_air(case):
    """The quantities the air stage owns, read back from the case's own files:
    omega (rad/s, MRFProperties; rotation about +z), nu (m2/s) and rho (kg/m3,
    transportProperties). Raises FoamError naming the file if one is missing."""
    mrf = os.path.join(case, "constant", "MRFProperties")
    tp = os.path.join(case, "constant", "transportProperties")
    for f in (mrf, tp):
        if not os.path.exists(f):
            raise caserunner.FoamError(f"{f} is missing: {case} is not an air field written by drycoat")
    axis = [float(v) for v in read_foam_entry(mrf, "axis").strip("()").split()]
    w = float(read_foam_entry(mrf, "omega").split()[-1])
    n = math.sqrt(sum(a * a for a in axis))
    w_z = w * axis[2] / n          # the signed rate about +z
    text = air_block(tp)
    nu = float(foam_entry(text, "nu", tp).split()[-1])
    rho = float(foam_entry(text, "rho", tp).split()[-1])
    return {"omega": w_z, "rpm": w_z * 60 / (2 * math.pi), "nu": nu, "rho": rho, "mu": rho * nu}


# ----------------------------------------------------------------------------------
# convergence analysis
# ----------------------------------------------------------------------------------
parse_residuals = caserunner.parse_residuals
read_probes = caserunner.read_probes


STOP_WINDOW_MIN, STOP_WINDOW_FRACTION, STOP_DECADES = 150, 0.3, 2.5


def probes_settled(speeds, res, tol):
    """The probe-stop rule at the last iteration: over the last max(150, 0.3 n) iterations
    every probe speed ranged by less than tol x the fastest probe's latest speed, and every
    equation's initial residual is below 10^-2.5 x the largest of its first five (the
    window holds w + 1 samples). Replayed on the 9 recorded runs of 2026-12
    (tests/bench/history.md): where the residual targets are never reached (a plateau:
    10000 rpm, the scaled devices) it holds at 21-31 % of the 2000 iterations with the probes
    within 0.13 % (of the fastest) of the 2000th's. A drift slower than tol per window passes
    it; the residual-target rule and probe_tol stay as they were."""
    n = len(speeds)
    w = max(STOP_WINDOW_MIN, int(STOP_WINDOW_FRACTION * n))
    if tol <= 0 or n <= w or not res:
        return False
    win = speeds[n - 1 - w:]
    fast = max(max(speeds[-1]), 1e-12)
    spread = max(max(x[k] for x in win) - min(x[k] for x in win) for k in range(len(speeds[-1]))) / fast
    return spread < tol and all(v[-1] < 10 ** -STOP_DECADES * max(v[:5]) for v in res.values() if v)


# The probe-stop rule is judged at every iteration of the run's whole history (over restarts),
# and the solver asked to stop STOP_LAG iterations after the first at which it holds: the stop
# iteration is then a function of the history alone, the same in a run resumed after a kill
# as in the uninterrupted run (#20 defect 10: asked "now", a resumed run stopped at 605
# instead of 611). The monitor looks every STOP_POLL_S seconds (2-8 it/s: 6-24 iterations);
# a request that reaches the solver late is made good (airflow.main).
STOP_LAG = 50
STOP_POLL_S = float(os.environ.get("DRYCOAT_STOP_POLL_S", "3"))   # the fault suite sets it to miss every poll
STOP_TAIL_MAX = STOP_LAG   # iterations from the rule's first hold to the stop
STOP_RECORD = "probe_stop.json"


def first_settled(speeds, res, tol, start=0):
    """The first iteration count m > start at which the probe-stop rule holds on the data up
    to it (probes_settled(speeds[:m], res[:m])), or None."""
    n = min([len(speeds)] + [len(v) for v in res.values()])
    for m in range(max(start, STOP_WINDOW_MIN) + 1, n + 1):
        if probes_settled(speeds[:m], {f: v[:m] for f, v in res.items()}, tol):
            return m
    return None


def settled_at(speeds, res, tol, stopped_at=None):
    """The iteration count at which the probe-stop rule is judged to hold, or None: at the
    last iteration, or else at stopped_at, the first iteration at which it held (the
    runner's stop_monitor records it and stops the solver STOP_LAG iterations later), if
    the rule held there (on the data up to it), the solver stopped within STOP_TAIL_MAX
    iterations of it, every probe after it
    stayed within tol x the fastest of its value there, and every residual is still 2.5
    decades down at the end. The rule's window slides, so a spread at the threshold can
    pass when the stop is asked and fail when the solver has stopped (CI, 2026-12-17:
    0.0049 at iteration 600, 0.0052 at 624, on the chamber-centre probe)."""
    n = len(speeds)
    if tol <= 0 or n == 0 or not res:
        return None
    if probes_settled(speeds, res, tol):
        return n
    m = stopped_at
    if not m or not 0 < m <= n or n - m > STOP_TAIL_MAX:
        return None
    if not probes_settled(speeds[:m], {f: v[:m] for f, v in res.items()}, tol):
        return None
    ref = speeds[m - 1]
    fast = max(max(ref), 1e-12)
    tail = max((abs(x[k] - ref[k]) for x in speeds[m:] for k in range(len(ref))), default=0.0) / fast
    down = all(v[-1] < 10 ** -STOP_DECADES * max(v[:5]) for v in res.values() if v)
    return m if tail < tol and down else None


def stop_request(case):
    """The iteration at which the probe-stop rule first held (stop_monitor records it), or None."""
    try:
        with open(os.path.join(case, STOP_RECORD)) as f:
            return int(json.load(f)["iteration"])
    except (OSError, ValueError, KeyError, TypeError):
        return None


def stop_record(case):
    try:
        with open(os.path.join(case, STOP_RECORD)) as f:
            return json.load(f)
    except (OSError, ValueError):
        return {}


def stop_monitor(case, p, progress_monitor):
    """(monitor, before_start, due) for caserunner.run_solver. The monitor is the progress
    monitor, which also judges the probe-stop rule at each new iteration and, at the first at
    which it holds (m), asks the solver to write and stop at T = min(m + STOP_LAG, max_iter)
    (request_stop_at) and records m and T (probe_stop.json). due() judges the history a
    killed run left (its logs and probes) before a resumed solver starts: the T already due,
    or None; before_start then asks for it from the start. A solver that reads the request
    too late stops unwritten; main() finishes it from its last written time up to T. So T
    and the fields at T are those of the uninterrupted run, however the monitor's polls fell."""
    tol = p["probe_stop"]
    state = {"asked": False, "checked": 0, "size": -1, "due": None}

    def history():
        res, _ = parse_residuals(caserunner.read_logs(case, "simpleFoam"))   # over restarts too
        _, U = read_probes(case)
        return [[math.sqrt(sum(c * c for c in u)) for u in row] for row in U], res

    def judge():
        """The first iteration at which the rule holds, from the data not judged yet, or None."""
        try:
            speeds, res = history()
        except (OSError, ValueError, IndexError):
            return None
        m = first_settled(speeds, res, tol, state["checked"])
        n = min([len(speeds)] + [len(v) for v in res.values()]) if res else 0
        state["checked"] = max(state["checked"], n - 1)
        return m

    def record(m):
        target = min(m + STOP_LAG, p["max_iter"])
        rec = {"iteration": m, "stop_at": target, "rule": "probes_settled", "probe_stop": tol, "lag": STOP_LAG}
        state["asked"] = True
        if stop_record(case) == rec:
            return target
        with atomic_open(os.path.join(case, STOP_RECORD)) as f:
            json.dump(rec, f)
        caserunner.progress(f"simpleFoam: probes settled at iteration {m} (range < {tol:g} of the fastest over "
                            f"the last max({STOP_WINDOW_MIN}, {STOP_WINDOW_FRACTION:.0%}) iterations): stopping at "
                            f"iteration {target}")
        return target

    def mon(log):
        progress_monitor(log)
        if state["asked"] or tol <= 0:
            return
        try:
            size = os.path.getsize(log)
        except OSError:
            return
        if size == state["size"]:          # nothing new: no need to read the whole history again
            return
        state["size"] = size
        m = judge()
        if m:
            caserunner.request_stop_at(case, record(m))

    def due():
        """Before the solver (re)starts: the stop iteration the history already calls for."""
        state.update(asked=False, checked=0, size=-1, due=None)
        if tol <= 0:
            return None
        m = judge()
        if m:
            state["due"] = record(m)
        return state["due"]

    def before_start(case_, start):
        if state["due"] is not None:
            caserunner.set_controls(case, endTime=state["due"], writeInterval=state["due"])

    return mon, before_start, due


def analyse(case, p, names, tip_speed):
    text = caserunner.read_logs(case, "simpleFoam")
    res, _ = parse_residuals(text)
    n_it = max((len(v) for v in res.values()), default=0)
    verdict = {"iterations": n_it, "wall_s": caserunner.solver_wall(case, "simpleFoam")}
    bad = [f for f, v in res.items() if any(not math.isfinite(x) for x in v)]
    fpe = "sigFpe::sigHandler" in text or "Floating point exception (core dumped)" in text
    if fpe or bad:
        verdict.update(status="diverged",
                       reason=f"non-finite residuals in {bad}" if bad else "floating point exception")
        return verdict
    if "FOAM FATAL" in text or n_it == 0:
        verdict.update(status="failed", reason="OpenFOAM fatal error, see log.simpleFoam")
        return verdict
    final = {f: v[-1] for f, v in res.items()}
    first = {f: max(v[:5]) for f, v in res.items()}
    verdict["final_residuals"] = final
    reached = "SIMPLE solution converged" in text
    its, U = read_probes(case)
    speeds = [[math.sqrt(sum(c * c for c in u)) for u in row] for row in U]
    if len(speeds) < 10:
        verdict.update(status="failed", reason="too few iterations to judge")
        return verdict
    j = int(0.8 * len(speeds))
    last = speeds[-1]
    window = speeds[j:]
    scale = max(max(last), 1e-12)
    drift = max(max(abs(w[i] - last[i]) for w in window) / scale for i in range(len(last)))
    verdict["probe_drift_last20pct"] = drift
    verdict["probe_speeds"] = dict(zip(names, last))
    blowup = any(v[-1] > 10 * max(first[f], 1e-30) and v[-1] > 0.1 for f, v in res.items())
    settled = settled_at(speeds, res, p["probe_stop"], stop_request(case))
    if blowup or any(not math.isfinite(x) for x in last) or max(last) > 20 * tip_speed:
        verdict.update(status="diverged", reason="residuals or probe speeds grew without bound")
    elif reached and drift < p["probe_tol"]:
        verdict.update(status="converged", reason="residual targets reached and probes steady")
    elif settled is not None:
        m = verdict["probes_settled_at"] = settled
        verdict.update(status="converged", reason=f"probes settled at iteration {m} "
                       f"(range < {p['probe_stop']:g} of the "
                       f"fastest over the last max({STOP_WINDOW_MIN}, {STOP_WINDOW_FRACTION:.0%}) iterations, "
                       f"residuals >= {STOP_DECADES:g} decades down) and moved < {p['probe_stop']:g} after it")
    elif drift < 0.2 * p["probe_tol"] and all(final[f] < 10 ** -2.5 * first[f] for f in final):
        # steady RANS on tets often ends on a residual plateau (small unsteadiness near
        # the blade edges) just above the targets: accepted only if every residual fell
        # by >= 2.5 decades and the probes are steady to a fifth of probe_tol
        verdict.update(status="converged", reason="residual plateau >= 2.5 decades down and probes steady")
    else:
        verdict.update(status="not-converged",
                       reason=f"residual targets not reached in {n_it} iterations; probe drift {drift:.3g}")
    return verdict


def main(argv=None):
    ap = argparse.ArgumentParser(description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter)
    ap.add_argument("--mesh", required=True, help="folder written by meshes/hybridizer.py")
    ap.add_argument("--case", required=True, help="case folder to create")
    ap.add_argument("--force", action="store_true",
                    help="start afresh even if the case holds a run with the same parameters (default: continue it)")
    ap.add_argument("--keep-not-converged", action="store_true",
                    help="exit 0 for a field that ran to max_iter without meeting the convergence criteria (its "
                         "convergence.json still says not-converged, and every DEM stage refuses it); a study that "
                         "compares fields reports it flagged instead of losing the others (diverged/failed: exit 3)")
    ap.add_argument("--reanalyse", action="store_true",
                    help="judge an existing case's log again (no solver run) and rewrite convergence.json")
    ap.add_argument("params", nargs="*")
    a = ap.parse_args(argv)
    try:
        p = parse_params(a.params)
    except ParamError as e:
        print(f"airflow: {e}", file=sys.stderr)
        return 2
    geo = read_json(os.path.join(a.mesh, "geometry.json"))
    if a.reanalyse:
        old = read_json(os.path.join(a.case, "convergence.json"))
        names = [nm for nm, _ in probe_points(geo)]
        v = analyse(os.path.abspath(a.case), p, names, omega(p["rpm"]) * geo["scaled"]["blade_tip_radius"])
        for k in ("exit_code", "solver_wall_s", "cells", "nprocs", "rpm", "probe_names", "pipe_direction",
                  "total_wall_s"):
            v[k] = old[k]
        v["y_plus"] = old.get("y_plus") or caserunner.y_plus(os.path.abspath(a.case), "simpleFoam")
        write_json_atomic(os.path.join(a.case, "convergence.json"), v, indent=1)
        print(f"airflow: {v['status']} ({v['reason']})")
        return 0 if v["status"] == "converged" else 3
    case = os.path.abspath(a.case)
    t0 = time.time()
    fresh = a.force or os.environ.get("DRYCOAT_FRESH") == "1" or not same_case(case, p, geo)
    if fresh:
        if os.path.exists(case):
            shutil.rmtree(case)
        os.makedirs(case)
        fill_template(case, p, geo)
        write_case_record(case, p, geo, a.mesh)
    n = p["nprocs"]
    mon, before_start, due = stop_monitor(case, p, caserunner.monitor_steady("simpleFoam", p["max_iter"], case=case))
    fields = ("U", "p", "k", "epsilon", "phi")
    controls = {"endTime": p["max_iter"], "writeInterval": p["write_every"]}
    try:
        if fresh:
            caserunner.import_gmsh(case, os.path.join(a.mesh, "hybridizer.msh"), WALLS, ZONES)
        target = None if fresh else due()      # a killed run may have reached the rule already
        rc, t_solve, restarted = caserunner.run_solver(case, "simpleFoam", n, fields, mon, controls=controls,
                                                       before_start=before_start, poll_s=STOP_POLL_S,
                                                       at_most=target)
        # the rule over the whole history, whatever the monitor's polls saw
        target = due() if rc == 0 else None
        last = caserunner.latest_restart_time(case, fields)
        ran = max((len(v) for v in parse_residuals(caserunner.read_logs(case, "simpleFoam"))[0].values()), default=0)
        # (a run the residual targets ended before T wrote its last iteration: nothing to do)
        if rc == 0 and target is not None and (last is None or float(last) > target or ran > float(last)):
            # the stop request reached the solver past T (it stopped unwritten), or the
            # killed run's ranks wrote past it: the iterations up to T again, from the last
            # written time before it (a restart is bit for bit the uninterrupted run)
            caserunner.progress(f"simpleFoam: the stop at iteration {target} was not written (last written time "
                                f"{last}): continuing to it from the last time before it")
            due()
            rc, t2, _ = caserunner.run_solver(case, "simpleFoam", n, fields, mon, controls=controls,
                                              before_start=before_start, poll_s=STOP_POLL_S, at_most=target)
            t_solve += t2
        if rc == 0:
            rec = stop_record(case)
            gone = caserunner.keep_last_times(case, drop_between=(rec["iteration"], rec["stop_at"]) if rec else None)
            if gone:
                caserunner.progress(f"simpleFoam: the last two written times kept, {', '.join(gone)} removed (what "
                                    f"purgeWrite 2 leaves in an uninterrupted run)")
    except caserunner.FoamError as e:
        print(f"airflow: {e}", file=sys.stderr)
        return 3
    names = [nm for nm, _ in probe_points(geo)]
    verdict = analyse(case, p, names, omega(p["rpm"]) * geo["scaled"]["blade_tip_radius"])
    verdict["exit_code"] = rc
    verdict["solver_wall_s"] = verdict["wall_s"]
    verdict["restarted_from"] = restarted
    verdict["cells"] = geo["cells"]
    verdict["nprocs"] = n
    verdict["rpm"] = p["rpm"]
    verdict["probe_names"] = names
    verdict["pipe_direction"] = pipe_direction(geo)
    if rc != 0 and verdict["status"] == "converged":
        verdict.update(status="failed", reason=f"simpleFoam exit code {rc}")
    if verdict["status"] in ("converged", "not-converged"):
        caserunner.write_paraview(case)
        caserunner.remove_decomposition(case)
        verdict["y_plus"] = caserunner.y_plus(case, "simpleFoam")
    write_text_atomic(os.path.join(case, "case.foam"), "")
    verdict["total_wall_s"] = time.time() - t0
    with atomic_open(os.path.join(case, "convergence.json")) as f:
        json.dump(verdict, f, indent=1)
    print(f"airflow: {verdict['status']} ({verdict['reason']}) after {verdict['iterations']} iterations, "
          f"{verdict['solver_wall_s']:.0f} s on {n} rank(s), {geo['cells']} cells"
          + (f" (restarted from {restarted})" if restarted else "") + f"; ParaView: {os.path.join(case, 'case.foam')}")
    if verdict["status"] == "not-converged" and a.keep_not_converged:
        print("airflow: kept, flagged not-converged (--keep-not-converged)")
        return 0
    return 0 if verdict["status"] == "converged" else 3


if __name__ == "__main__":
    sys.exit(run_stage(main))
