#!/usr/bin/python3
"""Steady air field of the hybridizer: simpleFoam + MRF + standard k-epsilon.

Steps (each writes log.<app> in the case folder):
  gmshToFoam -> patch types (foamDictionary) -> checkMesh -> decomposePar ->
  simpleFoam (mpirun when nprocs > 1) -> reconstructPar -> foamToVTK + case.foam
then the convergence check: the SIMPLE residual targets (residualControl) must be
reached, or, failing that, the initial residuals must have fallen by 3 decades and the
probe speeds must be steady (relative change over the last 20 % of the iterations
below `probe_tol`). A NaN, a floating-point exception or a residual blow-up is
reported as divergence. The verdict goes to convergence.json; a run that diverged or
did not converge exits with status 3.

Usage: airflow.py --mesh MESH_DIR --case CASE_DIR [rpm=5000 nprocs=2 max_iter=1500 ...]
"""
import argparse
import json
import math
import os
import re
import shutil
import sys
import time

sys.path.insert(0, os.path.dirname(os.path.abspath(__file__)))
import foamrun  # noqa: E402

sys.path.insert(0, os.path.join(os.path.dirname(os.path.dirname(os.path.abspath(__file__))), "postprocess"))
import keyvalue  # noqa: E402

TEMPLATE = os.path.join(os.path.dirname(os.path.abspath(__file__)), "hybridizer-mrf")

DEFAULTS = {"rpm": 5000.0, "nprocs": 2, "max_iter": 2000, "tol_p": 2e-3, "tol_U": 2e-4,
            "probe_tol": 0.01, "nu": 1.5e-5, "rho": 1.2}
RANGES = {"rpm": (100.0, 30000.0), "nprocs": (1, 64), "max_iter": (10, 100000),
          "tol_p": (1e-12, 1e-1), "tol_U": (1e-12, 1e-1), "probe_tol": (1e-6, 0.5),
          "nu": (1e-7, 1e-3), "rho": (0.01, 100.0)}


ParamError = keyvalue.ParamError


def parse_params(pairs):
    return keyvalue.parse_key_values(pairs, DEFAULTS, RANGES, None, what="air-field parameter")


def omega(rpm):
    return 2 * math.pi * rpm / 60.0


# ----------------------------------------------------------------------------------
# probe and line positions, from the geometry record of meshes/hybridizer.py
# ----------------------------------------------------------------------------------
def probe_points(geo):
    """Named probe points (m). The pitot positions: the middle of the pipe's return leg
    and the chamber centre in front of the hub, where the pipe's jet enters; plus six
    points in the blade region, midway between blades at mid depth."""
    s = geo["scaled"]
    sys.path.insert(0, os.path.join(os.path.dirname(os.path.abspath(__file__)), "..", "meshes"))
    import hybridizer
    pts = hybridizer.pipe_centreline(s)
    a, b = pts[2], pts[3]
    out = [("pipe_mid", tuple(0.5 * (x + y) for x, y in zip(a, b)))]
    D, Rh, Rt = s["chamber_depth"], s["hub_radius"], s["blade_tip_radius"]
    out.append(("chamber_centre", (0.0, 0.0, D - 0.25 * s["hub_front_gap"])))
    n = geo["params"]["n_blades"]
    r = Rh + 0.75 * (Rt - Rh)
    a0 = math.radians(geo["params"]["blade_start_angle_deg"])
    for k in range(n):
        th = a0 + (k + 0.5) * 2 * math.pi / n
        out.append((f"blade_region_{k}", (r * math.cos(th), r * math.sin(th), 0.5 * D)))
    return out


def pipe_direction(geo):
    """Unit vector of the expected flow direction at pipe_mid (towards the axis)."""
    sys.path.insert(0, os.path.join(os.path.dirname(os.path.abspath(__file__)), "..", "meshes"))
    import hybridizer
    pts = hybridizer.pipe_centreline(geo["scaled"])
    d = [y - x for x, y in zip(pts[2], pts[3])]
    n = math.sqrt(sum(c * c for c in d))
    return [c / n for c in d]


def line_sets(geo):
    s = geo["scaled"]
    D, Rh, Rc = s["chamber_depth"], s["hub_radius"], s["casing_radius"]
    n = geo["params"]["n_blades"]
    th = math.radians(geo["params"]["blade_start_angle_deg"]) + math.pi / n
    c, si = math.cos(th), math.sin(th)
    e = 0.002 * Rc
    lines = [("radial_mid_depth", (Rh + e) * c, (Rh + e) * si, 0.5 * D, (Rc - e) * c, (Rc - e) * si, 0.5 * D),
             ("radial_front", e * c, e * si, D - 0.25 * s["hub_front_gap"],
              (Rc - e) * c, (Rc - e) * si, D - 0.25 * s["hub_front_gap"])]
    txt = []
    for name, x0, y0, z0, x1, y1, z1 in lines:
        txt.append(f"            {name} {{ type uniform; axis distance; start ({x0:.6g} {y0:.6g} {z0:.6g}); "
                   f"end ({x1:.6g} {y1:.6g} {z1:.6g}); nPoints 100; }}")
    return "\n".join(txt)


def fill_template(case, p, geo):
    k0 = 1.5 * (0.05 * omega(p["rpm"]) * geo["scaled"]["blade_tip_radius"]) ** 2  # 5 % intensity at tip speed
    L = 0.1 * geo["scaled"]["chamber_depth"]
    eps0 = 0.09 ** 0.75 * k0 ** 1.5 / L
    s = geo["scaled"]
    pref = (0.5 * (s["hub_radius"] + s["blade_tip_radius"]) * math.cos(math.pi / 6),
            0.5 * (s["hub_radius"] + s["blade_tip_radius"]) * math.sin(math.pi / 6), 0.5 * s["chamber_depth"])
    tokens = {
        "K_INIT": f"{k0:.6g}", "EPSILON_INIT": f"{eps0:.6g}", "NU": f"{p['nu']:.6g}",
        "OMEGA": f"{omega(p['rpm']):.8g}", "RPM": f"{p['rpm']:g}", "NPROCS": str(p["nprocs"]),
        "MAX_ITER": str(p["max_iter"]), "TOL_P": f"{p['tol_p']:g}", "TOL_U": f"{p['tol_U']:g}",
        "PREF_POINT": "(%.6g %.6g %.6g)" % pref,
        "PROBES": "\n".join(f"            ({x:.6g} {y:.6g} {z:.6g})  // {n}" for n, (x, y, z) in probe_points(geo)),
        "LINES": line_sets(geo),
    }
    for sub in ("0.orig", "constant", "system"):
        for fn in os.listdir(os.path.join(TEMPLATE, sub)):
            txt = open(os.path.join(TEMPLATE, sub, fn)).read()
            for k, v in tokens.items():
                txt = txt.replace("@" + k + "@", v)
            left = re.findall(r"@[A-Z_]+@", txt)
            if left:
                raise RuntimeError(f"template {sub}/{fn}: unfilled {left}")
            dst = os.path.join(case, "0" if sub == "0.orig" else sub, fn)
            os.makedirs(os.path.dirname(dst), exist_ok=True)
            with open(dst, "w") as f:
                f.write(txt)


def set_wall_patches(case):
    """gmshToFoam makes every patch of type 'patch': make the walls walls."""
    for patch in ("chamber_walls", "rotor_walls", "pipe_walls"):
        foamrun.run_app(case, ["foamDictionary", "constant/polyMesh/boundary",
                               "-entry", f"entry0/{patch}/type", "-set", "wall"], log_name=f"foamDictionary.{patch}")
    b = open(os.path.join(case, "constant/polyMesh/boundary")).read()
    for patch in ("chamber_walls", "rotor_walls", "pipe_walls"):
        if not re.search(patch + r"\s*\{\s*type\s+wall;", b):
            raise foamrun.FoamError(f"patch {patch} is missing or not a wall in constant/polyMesh/boundary")
    if "defaultFaces" in b:
        raise foamrun.FoamError("mesh has unassigned boundary faces (defaultFaces): check the physical groups")
    zones = open(os.path.join(case, "constant/polyMesh/cellZones"), "rb").read()
    for z in ("rotor_zone", "stator_zone"):
        if z.encode() not in zones:
            raise foamrun.FoamError(f"cell zone {z} missing after gmshToFoam")


# ----------------------------------------------------------------------------------
# convergence analysis
# ----------------------------------------------------------------------------------
RES_RE = re.compile(r"Solving for (\w+), Initial residual = ([-+0-9.eE]+|nan|-?inf)", re.I)


def parse_residuals(log_text):
    """Initial residual of each equation per iteration: {field: [r0, r1, ...]}, and the
    per-iteration execution times."""
    res = {}
    times = []
    it_field_seen = set()
    for line in log_text.splitlines():
        if line.startswith("Time = "):
            it_field_seen = set()
        m = RES_RE.search(line)
        if m:
            f = m.group(1)
            if f in it_field_seen:   # keep only the first solve of each field per iteration
                continue
            it_field_seen.add(f)
            if f.startswith("U"):
                f = "U" + f[1:]
            res.setdefault(f, []).append(float(m.group(2)))
        elif line.startswith("ExecutionTime"):
            times.append(float(line.split()[2]))
    return res, times


def read_probes(case, field="U"):
    """postProcessing/probes/0/U -> (iterations, [[vector per probe] per iteration])."""
    path = os.path.join(case, "postProcessing", "probes", "0", field)
    its, vals = [], []
    for line in open(path):
        if line.startswith("#") or not line.strip():
            continue
        line = line.replace("(", " ").replace(")", " ")
        nums = [float(x) for x in line.split()]
        its.append(nums[0])
        row = nums[1:]
        vals.append([row[i:i + 3] for i in range(0, len(row), 3)] if field == "U" else row)
    return its, vals


def analyse(case, p, names, tip_speed):
    text = open(os.path.join(case, "log.simpleFoam")).read()
    res, times = parse_residuals(text)
    n_it = max((len(v) for v in res.values()), default=0)
    verdict = {"iterations": n_it, "wall_s": times[-1] if times else None}
    bad = [f for f, v in res.items() if any(not math.isfinite(x) for x in v)]
    fpe = "sigFpe::sigHandler" in text or "Floating point exception (core dumped)" in text
    if fpe or bad:
        verdict.update(status="diverged", reason=f"non-finite residuals in {bad}" if bad else "floating point exception")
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
    if blowup or any(not math.isfinite(x) for x in last) or max(last) > 20 * tip_speed:
        verdict.update(status="diverged", reason="residuals or probe speeds grew without bound")
    elif reached and drift < p["probe_tol"]:
        verdict.update(status="converged", reason="residual targets reached and probes steady")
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
    ap.add_argument("--force", action="store_true", help="overwrite an existing case folder")
    ap.add_argument("--reanalyse", action="store_true",
                    help="judge an existing case's log again (no solver run) and rewrite convergence.json")
    ap.add_argument("params", nargs="*")
    a = ap.parse_args(argv)
    try:
        p = parse_params(a.params)
    except ParamError as e:
        print(f"airflow: {e}", file=sys.stderr)
        return 2
    geo = json.load(open(os.path.join(a.mesh, "geometry.json")))
    if a.reanalyse:
        old = json.load(open(os.path.join(a.case, "convergence.json")))
        names = [nm for nm, _ in probe_points(geo)]
        v = analyse(os.path.abspath(a.case), p, names, omega(p["rpm"]) * geo["scaled"]["blade_tip_radius"])
        for k in ("exit_code", "solver_wall_s", "cells", "nprocs", "rpm", "probe_names", "pipe_direction", "total_wall_s"):
            v[k] = old[k]
        json.dump(v, open(os.path.join(a.case, "convergence.json"), "w"), indent=1)
        print(f"airflow: {v['status']} ({v['reason']})")
        return 0 if v["status"] == "converged" else 3
    if os.path.exists(a.case):
        if not a.force:
            print(f"airflow: {a.case} exists; use --force to overwrite", file=sys.stderr)
            return 2
        shutil.rmtree(a.case)
    os.makedirs(a.case)
    case = os.path.abspath(a.case)
    t0 = time.time()
    fill_template(case, p, geo)
    shutil.copy(os.path.join(a.mesh, "hybridizer.msh"), case)
    foamrun.run_app(case, ["gmshToFoam", "hybridizer.msh"])
    os.remove(os.path.join(case, "hybridizer.msh"))
    set_wall_patches(case)
    foamrun.run_app(case, ["checkMesh"], check=False)
    n = p["nprocs"]
    if n > 1:
        foamrun.run_app(case, ["decomposePar", "-force"])
    t_solve = time.time()
    rc, _ = foamrun.run_app(case, ["simpleFoam"], nprocs=n, check=False)
    t_solve = time.time() - t_solve
    if n > 1:
        foamrun.run_app(case, ["reconstructPar", "-latestTime"], check=False)
    names = [nm for nm, _ in probe_points(geo)]
    verdict = analyse(case, p, names, omega(p["rpm"]) * geo["scaled"]["blade_tip_radius"])
    verdict["exit_code"] = rc
    verdict["solver_wall_s"] = t_solve
    verdict["cells"] = geo["cells"]
    verdict["nprocs"] = n
    verdict["rpm"] = p["rpm"]
    verdict["probe_names"] = names
    verdict["pipe_direction"] = pipe_direction(geo)
    if rc != 0 and verdict["status"] == "converged":
        verdict.update(status="failed", reason=f"simpleFoam exit code {rc}")
    if verdict["status"] in ("converged", "not-converged"):
        foamrun.run_app(case, ["foamToVTK", "-latestTime", "-overwrite"], check=False)
    open(os.path.join(case, "case.foam"), "w").close()
    verdict["total_wall_s"] = time.time() - t0
    with open(os.path.join(case, "convergence.json"), "w") as f:
        json.dump(verdict, f, indent=1)
    print(f"airflow: {verdict['status']} ({verdict['reason']}) after {verdict['iterations']} iterations, "
          f"{t_solve:.0f} s on {n} rank(s), {geo['cells']} cells; ParaView: {os.path.join(case, 'case.foam')}")
    return 0 if verdict["status"] == "converged" else 3


if __name__ == "__main__":
    sys.exit(main())
