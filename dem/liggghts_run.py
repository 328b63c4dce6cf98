"""Running LIGGGHTS from a DEM stage: under mpirun as root, output unbuffered (a fatal
error's message is otherwise lost), and a progress line about every 10 s read from its
log: simulated time, particle-steps per second, time left."""
import os
import subprocess
import time

PROGRESS_EVERY_S = 10.0


def mpirun(nprocs, exe, script, log="log.liggghts", core=None):
    """The command that runs LIGGGHTS. Ranks are bound to cores: unbound, a LIGGGHTS run
    beside other jobs ran 4x slower here (29.2 vs 6.9 s, the same input; the scheduler
    moves it between cores). core (or $DRYCOAT_CORE): the first core to use, so that
    concurrent runs (fcrit's jobs) take one core each."""
    core = os.environ.get("DRYCOAT_CORE") if core is None else core
    bind = ["--bind-to", "core"] + (["--cpu-set", ",".join(str(int(core) + k) for k in range(nprocs))]
                                    if core not in (None, "") else [])
    return ["stdbuf", "-o0", "mpirun", "--allow-run-as-root"] + bind + ["-np", str(nprocs), exe, "-in", script,
                                                                        "-log", log]


def last_step(log_path):
    """(number of runs set up so far, last thermo step of the current run) from the log."""
    try:
        text = open(log_path, errors="replace").read()
    except OSError:
        return 0, None
    runs = text.count("Setting up run")
    tail = text[text.rfind("Setting up run"):] if runs else ""
    step = None
    for line in tail.splitlines():
        w = line.split()
        if len(w) >= 2 and w[0].isdigit():
            try:
                float(w[1])
                step = int(w[0])
            except ValueError:
                pass
    return runs, step


def run(cmd, cwd, segments, n_particles, dt, label="liggghts", log="log.liggghts", reset_each_run=False,
        on_poll=None):
    """Run cmd in cwd. segments: the step counts of the input's `run` commands, in order;
    reset_each_run: the input resets the step counter to 0 before each (reset_timestep).
    on_poll() is called at every progress line (e.g. to purge old restart files).
    Prints progress lines; returns (exit code, wall seconds, stdout+stderr text)."""
    env = dict(os.environ, OMPI_ALLOW_RUN_AS_ROOT="1", OMPI_ALLOW_RUN_AS_ROOT_CONFIRM="1")
    out_path = os.path.join(cwd, "liggghts.out")
    total = sum(segments) or 1
    t0 = time.time()
    with open(out_path, "w") as out:
        proc = subprocess.Popen(cmd, cwd=cwd, stdout=out, stderr=subprocess.STDOUT, env=env)
        prev = (t0, 0)
        while True:
            try:
                rc = proc.wait(timeout=PROGRESS_EVERY_S)
                break
            except subprocess.TimeoutExpired:
                if on_poll:
                    on_poll()
                runs, step = last_step(os.path.join(cwd, log))
                if not runs or step is None:
                    print(f"progress: {label}: setting up", flush=True)
                    continue
                k = min(runs, len(segments)) - 1
                done = sum(segments[:k]) + step if reset_each_run else step
                now = time.time()
                rate = (done - prev[1]) * n_particles / max(now - prev[0], 1e-9)
                prev = (now, done)
                left = (total - done) * n_particles / rate if rate > 0 else float("nan")
                print(f"progress: {label}: step {done} of {total} (t = {done * dt:.4g} s simulated), "
                      f"{rate:.3g} particle-steps/s, about {left:.0f} s left", flush=True)
    wall = time.time() - t0
    text = open(out_path, errors="replace").read()
    return rc, wall, text
