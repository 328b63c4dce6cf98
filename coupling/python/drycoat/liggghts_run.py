"""Running LIGGGHTS from a DEM stage: under mpirun as root, output unbuffered (a fatal
error's message is otherwise lost), and a progress line about every 10 s read from its
log: simulated time, particle-steps per second, time left."""
import os
import re
import signal
import subprocess
import time

from drycoat.fileio import OutputError, atomic_open, read_text

PROGRESS_EVERY_S = 10.0


def driver_path():
    """drycoat's LIGGGHTS driver (with our fixes registered): $DRYCOAT_BUILD (made absolute,
    since the stages run LIGGGHTS in their own folders) or the checkout's build/."""
    from drycoat import ROOT
    build = os.path.abspath(os.environ.get("DRYCOAT_BUILD", os.path.join(ROOT, "build")))
    return os.path.join(build, "coupling", "liggghts", "drycoat-liggghts")


def core_setting(core=None):
    """The first core LIGGGHTS is bound to: core, else $DRYCOAT_CORE; None when neither is set
    (unbound). ValueError naming DRYCOAT_CORE if it is not a core number of this machine."""
    core = os.environ.get("DRYCOAT_CORE", "") if core is None else str(core)
    core = core.strip()
    if not core:
        return None
    n = os.cpu_count() or 1
    if not (core.isascii() and core.isdigit()) or int(core) >= n:
        raise ValueError(f"DRYCOAT_CORE={core!r} is not a core number of this machine (0 to {n - 1}); unset it to "
                         "leave LIGGGHTS unbound")
    return int(core)


def mpirun(nprocs, exe, script, log="log.liggghts", core=None):
    """The command that runs LIGGGHTS. Its ranks are bound to cores only when asked: core
    (or $DRYCOAT_CORE, a core number) is the first core, rank k runs on core + k (the
    studies' concurrent runs take one core each that way). Otherwise `--bind-to none`, and
    the scheduler places the ranks: Open MPI's default binding put every one-rank run on
    core 0, so two ./Allrun at once shared one core while the other idled (#20 defect 7)."""
    first = core_setting(core)
    if first is None:
        bind = ["--bind-to", "none"]
    else:
        bind = ["--bind-to", "core", "--cpu-set", ",".join(str(first + k) for k in range(nprocs))]
    return ["stdbuf", "-o0", "mpirun", "--allow-run-as-root"] + bind + ["-np", str(nprocs), exe, "-in", script,
                                                                        "-log", log]


def last_step(log_path):
    """(number of runs set up so far, last thermo step of the current run) from the log."""
    try:
        text = read_text(log_path, errors="replace")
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


def loop_times(log_text):
    """The wall times of the log's runs (LIGGGHTS' 'Loop time of T on ...' lines), s."""
    return [float(x) for x in re.findall(r"^Loop time of ([0-9.eE+-]+)", log_text, re.M)]


def failure_message(rc, log_text, why, log_path):
    """The line a DEM stage prints when LIGGGHTS failed: exit code, its first ERROR lines,
    the stage's explanation (why, may be ''), where the log is."""
    err = [line for line in log_text.splitlines() if "ERROR" in line][:3]
    return (f"LIGGGHTS failed (exit {rc}): {' '.join(err)}" + (f": {why}" if why else "") + f"; see {log_path}")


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
    with open(out_path, "w") as out:        # LIGGGHTS' screen output, a stream: not atomic
        proc = subprocess.Popen(cmd, cwd=cwd, stdout=out, stderr=subprocess.STDOUT, env=env)
        first = None          # (time, step) of the first step seen: the rate is the mean since then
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
                if first is None:
                    first = (now, done)
                # LIGGGHTS writes its thermo lines in bursts: a 10-s window's rate swings 2x; the mean
                # since the first step seen does not, and neither does the time left from it
                rate = (done - first[1]) * n_particles / (now - first[0]) if now > first[0] else 0.0
                left = f"about {(total - done) * n_particles / rate:.0f} s left" if rate > 0 else \
                    "time left not known yet"
                print(f"progress: {label}: step {done} of {total} (t = {done * dt:.4g} s simulated), "
                      + (f"{rate:.3g} particle-steps/s, " if rate > 0 else "") + left, flush=True)
    wall = time.time() - t0
    text = read_text(out_path, errors="replace")
    return rc, wall, text


# ----------------------------------------------------------------------------------
# restart files: a run that is killed continues from the latest one
# ----------------------------------------------------------------------------------
def restart_lines(every, phase):
    """The input lines that write restart files restart.<phase>.<step> every `every` steps,
    after fix restart/exact (coupling/liggghts/fix_restart_exact.md): it keeps each step's
    forces and torques so that a run continued from the file starts with the uninterrupted
    run's, instead of forces computed again from the full-step velocities. It must follow
    every fix that acts on the forces (it checks), so these lines go after the last fix."""
    return ["fix             restart_exact all restart/exact", f"restart         {every} restart.{phase}.*"]


def restart_files(out, phase):
    """The phase's restart files, newest first: [(step, path)]."""
    pre = f"restart.{phase}."
    found = [(int(f[len(pre):]), os.path.join(out, f)) for f in os.listdir(out)
             if f.startswith(pre) and f[len(pre):].isdigit()]
    return sorted(found, reverse=True)


LIGGGHTS_EXES = ("liggghts", "drycoat-liggghts", "orterun", "mpirun")


def stop_orphans(out, exes=LIGGGHTS_EXES, wait_s=20.0, label="dem"):
    """Stop processes still running in the folder `out` before a new run writes there:
    orphans of a killed run (an Open MPI rank outlives a killed mpirun -- it has its own
    process group, and a one-rank run never notices -- and went on appending to the dumps
    a resumed run had just truncated). Found in /proc by executable name (`exes`; a
    binary replaced since it started reads "NAME (deleted)"), owner (this user) and
    working folder; the run folder's lock (Allrun) guarantees that no live drycoat run uses
    this folder. Returns the pids stopped."""
    uid = os.getuid()

    def ours(pid):
        try:
            exe = os.path.basename(os.readlink(f"/proc/{pid}/exe"))
            if exe.endswith(" (deleted)"):
                exe = exe[:-len(" (deleted)")]
            return exe in exes and os.stat(f"/proc/{pid}").st_uid == uid and \
                os.path.samefile(f"/proc/{pid}/cwd", out)
        except OSError:
            return False
    stopped = [int(pid) for pid in os.listdir("/proc") if pid.isdigit() and int(pid) != os.getpid() and ours(pid)]
    for pid in stopped:
        try:
            os.kill(pid, signal.SIGKILL)
        except OSError:
            pass
        print(f"progress: {label}: stopped pid {pid}, left running in {out} by a killed run", flush=True)
    t0 = time.time()
    while any(ours(pid) for pid in stopped):
        if time.time() - t0 > wait_s:
            raise SystemExit(f"{out}: pids {stopped} still run there after SIGKILL and {wait_s:.0f} s")
        time.sleep(0.05)
    return stopped


def keep_last_restarts(out, phase, keep=2):
    for _, path in restart_files(out, phase)[keep:]:
        try:
            os.remove(path)
        except OSError:
            pass


def truncate_dump(path, before_step):
    """Drop the frames of a dump from `before_step` on (a resumed run writes them again)."""
    if not os.path.exists(path):
        return
    text = read_text(path)
    blocks = text.split("ITEM: TIMESTEP\n")

    def step_of(b):
        try:
            return int(b.split("\n", 1)[0])
        except ValueError:
            return None        # a frame cut off by a kill: dropped
    kept = [b for b in blocks[1:] if step_of(b) is not None and step_of(b) < before_step]
    with atomic_open(path) as f:
        f.write("".join("ITEM: TIMESTEP\n" + b for b in kept))


def dump_frames_steps(path):
    if not os.path.exists(path):
        return []
    steps = []
    for b in read_text(path).split("ITEM: TIMESTEP\n")[1:]:
        try:
            steps.append(int(b.split("\n", 1)[0]))
        except ValueError:
            pass
    return steps


def run_phase(out, phase, make_input, dumps, nsteps, n_particles, dt, nprocs, exe):
    """Run one LIGGGHTS run (`phase`) of a stage, continuing from its newest readable
    restart file restart.<phase>.<step> if there is one (and $DRYCOAT_FRESH is not 1).
    make_input(resume_file or None) -> the input text: it reads the start state, or the
    restart file, writes `restart N restart.<phase>.*` and ends with `run nsteps upto`.
    dumps: the dump files of the run (the frames from the restart step on are dropped:
    the resumed run writes them again). Returns (exit code, wall s, restarted-from step or
    None); the log is log.liggghts.<phase> (an interrupted one is kept as ...interruptedN).
    A run that exited 0 but whose outputs are incomplete (run_problem: LIGGGHTS does not
    check its writes; a full disk) raises OutputError, one line naming the file, after
    removing the phase's dumps and restart files: the next run does the phase from its start
    instead of continuing from files that may be cut short too."""
    stop_orphans(out)
    tries = restart_files(out, phase) if os.environ.get("DRYCOAT_FRESH") != "1" else []
    rc, wall = 1, 0.0
    for step, path in tries + [(None, None)]:
        for dump in dumps:
            if step is None:
                if os.path.exists(os.path.join(out, dump)):
                    os.remove(os.path.join(out, dump))
            else:
                truncate_dump(os.path.join(out, dump), step)
        if step is None:
            for _, f in restart_files(out, phase):
                os.remove(f)
        script = f"in.{phase}"
        with atomic_open(os.path.join(out, script)) as f:
            f.write(make_input(os.path.basename(path) if path else None))
        log = f"log.liggghts.{phase}"
        if os.path.exists(os.path.join(out, log)):
            n = 1
            while os.path.exists(os.path.join(out, f"{log}.interrupted{n}")):
                n += 1
            os.replace(os.path.join(out, log), os.path.join(out, f"{log}.interrupted{n}"))
        if step is not None:
            print(f"progress: dem: {phase}: continuing from the restart file of step {step}", flush=True)
        rc, wall, _ = run(mpirun(nprocs, exe, script, log=log), out, [nsteps], n_particles, dt,
                          label=f"dem {phase}", log=log, on_poll=lambda: keep_last_restarts(out, phase))
        if not os.path.exists(os.path.join(out, log)):     # LIGGGHTS did not start (mpirun's message)
            tail = read_text(os.path.join(out, "liggghts.out"), errors="replace").strip().splitlines()[-8:]
            with atomic_open(os.path.join(out, log)) as f:
                f.write("ERROR: LIGGGHTS did not start:\n" + "\n".join(tail) + "\n")
            return rc or 1, wall, step
        text = read_text(os.path.join(out, log), errors="replace")
        if rc != 0 and step is not None and "Setting up run" not in text:
            continue                      # an unreadable restart file (killed while writing): the older one
        keep_last_restarts(out, phase)
        why = run_problem(out, log, nsteps, dumps) if rc == 0 else None
        if why:
            from drycoat.outputs import with_free_space
            why = with_free_space(why, out)
            for f in [os.path.join(out, d) for d in dumps] + [f for _, f in restart_files(out, phase)]:
                if os.path.exists(f):
                    os.remove(f)
            raise OutputError(f"{why}; the {phase} run is redone from its start on the next run")
        return rc, wall, step
    return rc, wall, None


def run_problem(out, log, nsteps, dumps):
    """None, or why a LIGGGHTS run in out that exited 0 did not leave complete outputs: a
    dump with a frame cut short or missing, the log (log.liggghts.<phase>) short of step
    nsteps or showing a write error, a write error in its screen output."""
    from drycoat import outputs
    for d in dumps:
        path = os.path.join(out, d)
        why = outputs.dump_problem(path) if os.path.exists(path) else f"{path} was not written"
        if why:
            return why
    why = outputs.liggghts_log_problem(os.path.join(out, log), nsteps)
    if why:
        return why
    screen = os.path.join(out, "liggghts.out")
    bad = [ln.strip() for ln in read_text(screen, errors="replace").splitlines() if outputs.WRITE_ERROR.search(ln)] \
        if os.path.exists(screen) else []
    return f"{screen}: {bad[0][:200]}" if bad else None
