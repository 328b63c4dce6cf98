"""Shared paths and helpers of the Python tests (run with Debian's /usr/bin/python3)."""
import os
import subprocess
import sys

ROOT = os.path.abspath(os.path.join(os.path.dirname(__file__), "..", ".."))
BUILD = os.environ.get("DRYCOAT_BUILD", os.path.join(ROOT, "build"))
DRIVER = os.path.join(BUILD, "coupling", "liggghts", "drycoat-liggghts")
# the package, and the stage folders (the tests import stage scripts to test their functions)
sys.path.insert(0, os.path.join(ROOT, "coupling", "python"))
sys.path += [os.path.join(ROOT, d) for d in ("meshes", "openfoam-cases", "postprocess", "dem")]
import drycoat  # noqa: E402
os.environ["PYTHONPATH"] = drycoat.pythonpath()


def liggghts(script, variables, nprocs=1, cwd=None, check=True):
    """Run the drycoat LIGGGHTS driver; returns CompletedProcess (stdout+stderr text)."""
    cmd = ["stdbuf", "-o0", "mpirun", "--allow-run-as-root", "--oversubscribe", "-np", str(nprocs), DRIVER,
           "-in", script, "-log", "none"]
    for k, v in variables.items():
        cmd += ["-var", k, str(v)]
    r = subprocess.run(cmd, capture_output=True, text=True, errors="replace", cwd=cwd, timeout=600)
    if check and r.returncode != 0:
        raise AssertionError(f"LIGGGHTS failed ({r.returncode}):\n{r.stdout[-3000:]}\n{r.stderr[-2000:]}")
    return r


def one_particle_lab_path(p, c, out, start):
    """The reduced chamber (dem/reduced_chamber.py's input for typed parameters p, contacts c)
    with one particle at rest in the lab at `start`, run in `out`: (its lab path [(t, x, y)]
    at the dumps -- rotor-frame positions turned by the rotor's angle --, LIGGGHTS' output)."""
    import math
    from drycoat import liggghts_dump
    from drycoat import reduced_chamber as rc
    os.makedirs(out, exist_ok=True)
    rc.write_walls(out, p)
    rc.write_data(os.path.join(out, "initial.data"), p, [start], [(0.0, 0.0, 0.0)])
    dt = rc.time_step(p, c)
    nsteps = int(round(p["t_end"] / dt))
    with open(os.path.join(out, "in.chamber"), "w") as f:
        f.write(rc.input_script(p, c, dt, nsteps, nsteps // p["dumps"]))
    r = liggghts(os.path.join(out, "in.chamber"), {}, cwd=out)
    W = rc.omega(p)
    path = []
    for step, fr in liggghts_dump.read_dump(os.path.join(out, "dump.chamber")):
        x, y = fr["x"][0], fr["y"][0]
        if p["frame"] == "rotor":
            th = W * step * dt
            x, y = x * math.cos(th) - y * math.sin(th), x * math.sin(th) + y * math.cos(th)
        path.append((step * dt, x, y))
    return path, r.stdout
