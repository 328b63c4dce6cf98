#!/usr/bin/python3
"""Particles in the hybridizer chamber: LIGGGHTS (drycoat-liggghts) with the rotor STL
turning at the air field's rpm and fix air/drag sampling the converged OpenFOAM case
(one-way coupling). The walls are the STL files of the same Gmsh model as the CFD mesh.

Usage: chamber.py --mesh MESH_DIR --case CFD_CASE --out DIR [n=200 d=75e-6 rho=2500
       t_end=0.01 dt=2e-6 seed=49979687 drag=1 interpolation=linear frame=mrf dem_nprocs=1]
Writes dump.chamber (id x y z vx vy vz), log.liggghts and chamber.json.
"""
import argparse
import json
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
DEFAULTS = {"n": 200, "d": 75e-6, "rho": 2500.0, "t_end": 0.01, "dt": 2e-6, "seed": 49979687, "drag": 1,
            "interpolation": "linear", "frame": "mrf", "dem_nprocs": 1, "dumps": 20}
RANGES = {"n": (1, 10 ** 6), "d": (1e-6, 5e-3), "rho": (10.0, 30000.0), "t_end": (1e-6, 100.0),
          "dt": (1e-9, 1e-3), "seed": (10001, 2 ** 31 - 1), "drag": (0, 1), "dem_nprocs": (1, 64), "dumps": (1, 10000)}
CHOICES = {"interpolation": ("nearest", "cell", "linear"), "frame": ("mrf", "stationary", "sector")}
PRIMES = (15485863, 15485867, 32452843, 32452867, 49979687, 49979693, 67867967, 67867979, 86028121, 86028157)


ParamError = keyvalue.ParamError


def parse_params(pairs):
    p = keyvalue.parse_key_values(pairs, DEFAULTS, RANGES, CHOICES, what="chamber-DEM parameter")
    if p["seed"] not in PRIMES:
        raise ParamError(f"seed={p['seed']}: LIGGGHTS wants a prime > 10000, e.g. one of {PRIMES[:4]}")
    return p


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
    os.makedirs(a.out, exist_ok=True)
    nsteps = int(round(p["t_end"] / p["dt"]))
    every = max(1, nsteps // p["dumps"])
    script = open(os.path.join(ROOT, "dem", "in.chamber_air")).read()
    if p["drag"] == 1:
        script = script.replace("interpolation linear frame mrf", f"interpolation {p['interpolation']} frame {p['frame']}")
    open(os.path.join(a.out, "in.chamber"), "w").write(script)
    var = {"case": os.path.abspath(a.case), "rotor_stl": os.path.abspath(os.path.join(a.mesh, "rotor.stl")),
           "chamber_stl": os.path.abspath(os.path.join(a.mesh, "chamber.stl")), "rpm": conv["rpm"], "n": p["n"],
           "d": p["d"], "rho": p["rho"], "dt": p["dt"], "nsteps": nsteps, "seed": p["seed"], "dump": "dump.chamber",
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
