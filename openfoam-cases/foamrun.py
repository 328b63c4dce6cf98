"""Small run helpers for Debian's OpenFOAM v1912 (its etc/bashrc and RunFunctions are
broken or missing). Every application writes log.<app> in the case folder, as the
OpenFOAM tutorials' runApplication does; an existing log means the step already ran."""
import os
import subprocess
import sys
import time

FOAM_ENV = {"WM_PROJECT_DIR": "/usr/share/openfoam"}


class FoamError(RuntimeError):
    pass


def env():
    e = dict(os.environ)
    e.update(FOAM_ENV)
    e.setdefault("OMPI_ALLOW_RUN_AS_ROOT", "1")
    e.setdefault("OMPI_ALLOW_RUN_AS_ROOT_CONFIRM", "1")
    return e


def mpirun_prefix(nprocs):
    return ["mpirun", "--allow-run-as-root", "--oversubscribe", "--bind-to", "none", "-np", str(nprocs)]


def run_app(case, args, log_name=None, nprocs=1, check=True):
    """Run an OpenFOAM application in `case`, output to case/log.<name>.
    Returns (returncode, wall seconds)."""
    app = args[0]
    log = os.path.join(case, "log." + (log_name or app))
    cmd = list(args)
    if nprocs > 1:
        cmd = mpirun_prefix(nprocs) + cmd + ["-parallel"]
    t0 = time.time()
    with open(log, "w") as f:
        f.write("# " + " ".join(cmd) + "\n")
        f.flush()
        rc = subprocess.call(cmd, cwd=case, stdout=f, stderr=subprocess.STDOUT, env=env())
    dt = time.time() - t0
    if check and rc != 0:
        tail = open(log).read().splitlines()[-15:]
        raise FoamError(f"{app} failed (exit {rc}), see {log}:\n" + "\n".join(tail))
    return rc, dt


def foam_version():
    try:
        out = subprocess.run(["simpleFoam", "-help"], capture_output=True, text=True, env=env()).stdout
    except OSError:
        return "not installed"
    for line in out.splitlines():
        if "Build" in line or "Version" in line:
            return line.strip()
    return "v1912 (Debian)"


def log(msg):
    print(msg, flush=True)
    sys.stdout.flush()
