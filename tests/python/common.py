"""Shared paths and helpers of the Python tests (run with Debian's /usr/bin/python3)."""
import os
import subprocess
import sys

ROOT = os.path.abspath(os.path.join(os.path.dirname(__file__), "..", ".."))
BUILD = os.environ.get("DRYCOAT_BUILD", os.path.join(ROOT, "build"))
DRIVER = os.path.join(BUILD, "coupling", "liggghts", "drycoat-liggghts")
for d in ("meshes", "openfoam-cases", "postprocess", "dem"):
    sys.path.insert(0, os.path.join(ROOT, d))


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
