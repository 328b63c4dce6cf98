#!/usr/bin/python3
"""Particles in the hybridizer chamber: LIGGGHTS (drycoat-liggghts) with the rotor STL
turning at the air field's rpm and fix air/drag sampling the converged OpenFOAM case
(one-way coupling). The walls are the STL files of the same Gmsh model as the CFD mesh.

Usage: chamber.py --mesh MESH_DIR --case CFD_CASE --out DIR [n=200 d=75e-6 rho=2500
       t_end=0.01 dt=1e-7 seed=1 drag=1 interpolation=linear frame=mrf dem_nprocs=1]
Writes dump.chamber (id x y z vx vy vz), log.liggghts and chamber.json.
"""
import argparse
import json
import math
import os
import re
import subprocess
import sys
import time

sys.path.insert(0, os.path.join(os.path.dirname(os.path.dirname(os.path.abspath(__file__))), "postprocess"))
import keyvalue  # noqa: E402

ROOT = os.path.dirname(os.path.dirname(os.path.abspath(__file__)))
DRIVER = os.path.join(os.environ.get("DRYCOAT_BUILD", os.path.join(ROOT, "build")), "coupling", "liggghts",
                      "drycoat-liggghts")
DEFAULTS = {"n": 200, "d": 75e-6, "rho": 2500.0, "t_end": 0.01, "dt": 1e-7, "seed": 1, "drag": 1,
            "interpolation": "linear", "frame": "mrf", "dem_nprocs": 1, "dumps": 20, "start": "hub"}
RANGES = {"n": (1, 10 ** 6), "d": (1e-6, 5e-3), "rho": (10.0, 30000.0), "t_end": (1e-6, 100.0),
          "dt": (1e-9, 1e-3), "seed": (0, 2 ** 31 - 1), "drag": (0, 1), "dem_nprocs": (1, 64), "dumps": (1, 10000)}
CHOICES = {"interpolation": ("nearest", "cell", "linear"), "frame": ("mrf", "stationary", "sector"),
           "start": ("hub", "front_gap")}
# start regions (unscaled, m): in front of the hub, where the pipe's jet comes in; or the
# annular gap between the blades' front edges and the front cover, where the air swirls
START_REGIONS = {"hub": {"r_min": 0.0, "r_max": 0.022, "z_min": 0.030, "z_max": 0.036},
                 "front_gap": {"r_min": 0.040, "r_max": 0.090, "z_min": 0.0372, "z_max": 0.0398}}


YOUNG, POISSON = 5.0e6, 0.3        # the material of dem/in.chamber_air


def hertz_contact_time(d, rho, v):
    """Duration of a Hertz impact of a sphere (diameter d, density rho) on a wall of the
    same material at speed v (Johnson 1985): t_c = 2.87 (m*^2 / (R* E*^2 v))^(1/5),
    m* = m, R* = d/2, E* = E / (2 (1 - nu^2)) as LIGGGHTS combines two equal materials."""
    m = rho * math.pi * d ** 3 / 6
    estar = YOUNG / (2 * (1 - POISSON ** 2))
    return 2.87 * (m * m / (0.5 * d * estar ** 2 * v)) ** 0.2


def write_start_positions(path, n, d, seed, scale=1.0, region="hub"):
    """n particle centres in a start region (r_min < r < r_max, z_min < z < z_max, scaled),
    at least 2 d apart, as LIGGGHTS create_atoms lines. Deterministic for a seed."""
    import random
    rng = random.Random(seed)
    reg = START_REGIONS[region]
    R, R0 = reg["r_max"] * scale, reg["r_min"] * scale
    z0, z1 = reg["z_min"] * scale, reg["z_max"] * scale
    pts, tries, cells = [], 0, {}
    h = 2 * d                      # hash cells of the minimum spacing: neighbours are in 27 cells
    while len(pts) < n:
        tries += 1
        if tries > 1000 * n:
            raise ParamError(f"n={n}: that many particles of d={d} do not fit the start region")
        x, y, z = rng.uniform(-R, R), rng.uniform(-R, R), rng.uniform(z0 + d, z1 - d)
        if not (R0 + d) ** 2 < x * x + y * y < (R - d) ** 2:
            continue
        key = (int(x // h), int(y // h), int(z // h))
        near = (q for i in (-1, 0, 1) for j in (-1, 0, 1) for k in (-1, 0, 1)
                for q in cells.get((key[0] + i, key[1] + j, key[2] + k), ()))
        if all((x - a) ** 2 + (y - b) ** 2 + (z - c) ** 2 > h * h for a, b, c in near):
            pts.append((x, y, z))
            cells.setdefault(key, []).append((x, y, z))
    with open(path, "w") as f:
        for x, y, z in pts:
            f.write(f"create_atoms 1 single {x:.12g} {y:.12g} {z:.12g} units box\n")


ParamError = keyvalue.ParamError


def parse_params(pairs):
    return keyvalue.parse_key_values(pairs, DEFAULTS, RANGES, CHOICES, what="chamber-DEM parameter")


def main(argv=None):
    ap = argparse.ArgumentParser(description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter)
    ap.add_argument("--mesh", required=True)
    ap.add_argument("--case", required=True)
    ap.add_argument("--out", required=True)
    ap.add_argument("params", nargs="*")
    a = ap.parse_args(argv)
    try:
        p = parse_params(a.params)
    except ParamError as e:
        print(f"chamber: {e}", file=sys.stderr)
        return 2
    conv = json.load(open(os.path.join(a.case, "convergence.json")))
    if conv["status"] != "converged":
        print(f"chamber: the air field {a.case} is {conv['status']}: refusing to couple to it", file=sys.stderr)
        return 2
    geo = json.load(open(os.path.join(a.mesh, "geometry.json")))
    tip = 2 * math.pi * conv["rpm"] / 60 * geo["scaled"]["blade_tip_radius"]
    tc = hertz_contact_time(p["d"], p["rho"], tip)
    if p["dt"] > tc / 10:
        print(f"chamber: dt={p['dt']:.3g} s is too long: a particle hit by a blade tip at {tip:.1f} m/s "
              f"is in contact for t_c = {tc:.3g} s; accepted dt <= t_c/10 = {tc / 10:.3g} s "
              "(longer steps let particles tunnel through the walls)", file=sys.stderr)
        return 2
    os.makedirs(a.out, exist_ok=True)
    nsteps = int(round(p["t_end"] / p["dt"]))
    every = max(1, nsteps // p["dumps"])
    script = open(os.path.join(ROOT, "dem", "in.chamber_air")).read()
    if p["drag"] == 1:
        script = script.replace("interpolation linear frame mrf", f"interpolation {p['interpolation']} frame {p['frame']}")
    open(os.path.join(a.out, "in.chamber"), "w").write(script)
    write_start_positions(os.path.join(a.out, "atoms.in"), p["n"], p["d"], p["seed"], geo["params"]["scale"],
                          p["start"])
    var = {"case": os.path.abspath(a.case), "rotor_stl": os.path.abspath(os.path.join(a.mesh, "rotor.stl")),
           "chamber_stl": os.path.abspath(os.path.join(a.mesh, "chamber.stl")), "rpm": conv["rpm"], "atoms": "atoms.in",
           "d": p["d"], "rho": p["rho"], "dt": p["dt"], "nsteps": nsteps, "dump": "dump.chamber",
           "drag": p["drag"], "thermo_every": every, "dump_every": every}
    cmd = ["stdbuf", "-o0", "mpirun", "--allow-run-as-root", "--oversubscribe", "--bind-to", "core", "-np",
           str(p["dem_nprocs"]), DRIVER, "-in", "in.chamber", "-log", "log.liggghts"]
    for k, v in var.items():
        cmd += ["-var", k, str(v)]
    t0 = time.time()
    r = subprocess.run(cmd, cwd=a.out, capture_output=True, text=True, errors="replace")
    wall = time.time() - t0
    out = r.stdout + r.stderr
    loops = [float(x) for x in re.findall(r"Loop time of ([0-9.eE+-]+)", out)]
    rec = {"params": p, "rpm": conv["rpm"], "nsteps": nsteps, "wall_s": wall, "loop_s": loops, "exit_code": r.returncode}
    json.dump(rec, open(os.path.join(a.out, "chamber.json"), "w"), indent=1)
    if r.returncode != 0:
        err = [l for l in out.splitlines() if "ERROR" in l][:3]
        print(f"chamber: LIGGGHTS failed (exit {r.returncode}): {' '.join(err)}; see {a.out}/log.liggghts",
              file=sys.stderr)
        return 3
    print(f"chamber: {p['n']} particles, {nsteps} steps in {wall:.0f} s ({'with' if p['drag'] else 'without'} air drag)")
    return 0


if __name__ == "__main__":
    sys.exit(main())
