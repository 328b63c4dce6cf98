"""The generic OpenFOAM case runner: everything an air-field case needs that does not
depend on which case it is. A case layer (airflow.py: single-phase MRF) supplies the
template, its tokens, the wall patches and zones, and its convergence judgement.

  fill_template   copy a template (0.orig, constant, system) with @TOKEN@s filled in
  import_gmsh     gmshToFoam, patch types (gmshToFoam makes every patch a 'patch'), zone check
  run_solver      decomposePar, the solver under mpirun, progress lines every ~10 s,
                  restart from the latest written time, reconstructPar
  write_paraview  foamToVTK of the latest time and case.foam
  residuals, probes  read back what the solver wrote (over restarts)

Debian's OpenFOAM v1912 has a broken etc/bashrc and no RunFunctions: run_app sets
WM_PROJECT_DIR and writes log.<app> in the case, as the tutorials' runApplication does.
A restarted solver writes log.<app>.<n> (n = 1, 2, ...), the logs are read in order.
"""
import os
import re
import shutil
import subprocess
import sys
import time

from drycoat import liggghts_run  # (stop_orphans: the same /proc search for a solver's ranks)
from drycoat.fileio import atomic_open, read_bytes, read_text, write_text_atomic
from drycoat.outputs import TIME_FOLDER, field_complete

FOAM_ENV = {"WM_PROJECT_DIR": "/usr/share/openfoam"}
PROGRESS_EVERY_S = 10.0


class FoamError(RuntimeError):
    pass


def env():
    e = dict(os.environ)
    e.update(FOAM_ENV)
    e.setdefault("OMPI_ALLOW_RUN_AS_ROOT", "1")
    e.setdefault("OMPI_ALLOW_RUN_AS_ROOT_CONFIRM", "1")
    return e


def mpirun_prefix(nprocs):
    """Ranks bound to cores (nprocs is at most the cores: the air stage's check)."""
    return ["mpirun", "--allow-run-as-root", "--bind-to", "core", "-np", str(nprocs)]


def progress(msg):
    print(f"progress: {msg}", flush=True)


def run_app(case, args, log_name=None, nprocs=1, check=True, monitor=None, poll_s=None):
    """Run an OpenFOAM application in `case`, output to case/log.<name>. monitor(log_path)
    is called about every poll_s (default PROGRESS_EVERY_S) seconds while it runs. Returns
    (rc, wall s)."""
    app = args[0]
    log = os.path.join(case, "log." + (log_name or app))
    cmd = list(args)
    if nprocs > 1:
        cmd = mpirun_prefix(nprocs) + cmd + ["-parallel"]
    t0 = time.time()
    with open(log, "w") as f:        # the solver's log, read while it runs: not atomic
        f.write("# " + " ".join(cmd) + "\n")
        f.flush()
        proc = subprocess.Popen(cmd, cwd=case, stdout=f, stderr=subprocess.STDOUT, env=env())
        while True:
            try:
                rc = proc.wait(timeout=(poll_s or PROGRESS_EVERY_S) if monitor else None)
                break
            except subprocess.TimeoutExpired:
                monitor(log)
    dt = time.time() - t0
    if check and rc != 0:
        tail = read_text(log, errors="replace").splitlines()[-15:]
        raise FoamError(f"{app} failed (exit {rc}), see {log}:\n" + "\n".join(tail))
    return rc, dt


# ----------------------------------------------------------------------------------
# case set-up
# ----------------------------------------------------------------------------------
def fill_template(template, case, tokens):
    """Copy template/{0.orig,constant,system} into case/{0,constant,system}, replacing
    every @NAME@ by tokens[NAME]; an unfilled token is an error."""
    for sub in ("0.orig", "constant", "system"):
        for fn in os.listdir(os.path.join(template, sub)):
            txt = read_text(os.path.join(template, sub, fn))
            for k, v in tokens.items():
                txt = txt.replace("@" + k + "@", v)
            left = re.findall(r"@[A-Z_]+@", txt)
            if left:
                raise FoamError(f"template {sub}/{fn}: unfilled {left}")
            dst = os.path.join(case, "0" if sub == "0.orig" else sub, fn)
            os.makedirs(os.path.dirname(dst), exist_ok=True)
            with atomic_open(dst) as f:
                f.write(txt)


def import_gmsh(case, msh, walls, zones):
    """gmshToFoam the mesh, make the named patches walls, and check the cell zones."""
    shutil.copy(msh, os.path.join(case, os.path.basename(msh)))
    run_app(case, ["gmshToFoam", os.path.basename(msh)])
    os.remove(os.path.join(case, os.path.basename(msh)))
    for patch in walls:
        run_app(case, ["foamDictionary", "constant/polyMesh/boundary", "-entry", f"entry0/{patch}/type", "-set",
                       "wall"], log_name=f"foamDictionary.{patch}")
    b = read_text(os.path.join(case, "constant/polyMesh/boundary"))
    for patch in walls:
        if not re.search(patch + r"\s*\{\s*type\s+wall;", b):
            raise FoamError(f"patch {patch} is missing or not a wall in constant/polyMesh/boundary")
    if "defaultFaces" in b:
        raise FoamError("mesh has unassigned boundary faces (defaultFaces): check the physical groups")
    cz = read_bytes(os.path.join(case, "constant/polyMesh/cellZones"))
    for z in zones:
        if z.encode() not in cz:
            raise FoamError(f"cell zone {z} missing after gmshToFoam")
    run_app(case, ["checkMesh"], check=False)


# ----------------------------------------------------------------------------------
# times, restart
# ----------------------------------------------------------------------------------
def _times(folder):
    out = []
    if os.path.isdir(folder):
        for d in os.listdir(folder):
            if TIME_FOLDER.fullmatch(d) and os.path.isdir(os.path.join(folder, d)):
                out.append(d)
    return sorted(out, key=float)


def written_times(case):
    """Times written by the solver (decomposed ones if the case was run in parallel)."""
    proc0 = os.path.join(case, "processor0")
    return _times(proc0) if os.path.isdir(proc0) else _times(case)


def complete_time(case, t, fields):
    """True if every field of `fields` is in time folder t of every processor, each written to
    its end (field_complete: a kill while writing leaves a time folder without some fields, a
    kill or a full disk a field cut short)."""
    dirs = sorted(d for d in os.listdir(case) if re.fullmatch(r"processor[0-9]+", d)) or ["."]
    return all(field_complete(os.path.join(case, d, t, f)) for d in dirs for f in fields)


def set_aside_after(case, start, label="caserunner"):
    """Time folders written after `start` (the latest complete time, None: all) are renamed
    <time>.incomplete (in the case and each processor folder), so that startFrom latestTime
    cannot pick them and nothing written is deleted. Returns the times set aside."""
    gone = []
    dirs = [case] + [os.path.join(case, d) for d in sorted(os.listdir(case)) if re.fullmatch(r"processor[0-9]+", d)]
    for d in dirs:
        for t in _times(d):
            if float(t) > 0 and (start is None or float(t) > float(start) * (1 + 1e-12)):
                dst = os.path.join(d, f"{t}.incomplete")
                n = 1
                while os.path.exists(dst):
                    dst, n = os.path.join(d, f"{t}.incomplete{n}"), n + 1
                os.rename(os.path.join(d, t), dst)
                if t not in gone:
                    gone.append(t)
    if gone:
        log(f"{label}: time folder(s) {', '.join(gone)} not complete (a field missing or cut short): set aside as "
            f"<time>.incomplete; continuing from {start if start is not None else 'the start'}")
    return gone


def latest_restart_time(case, fields, initial_time=0.0, at_most=None):
    """The latest written time > initial_time (and <= at_most) with all fields complete, or None."""
    for t in reversed(written_times(case)):
        if at_most is not None and float(t) > float(at_most) * (1 + 1e-12):
            continue
        if float(t) > initial_time * (1 + 1e-9) and complete_time(case, t, fields):
            return t
    return None


def solver_logs(case, app):
    """log.<app>, log.<app>.1, ... in the order they were written."""
    logs = [os.path.join(case, f"log.{app}")] if os.path.exists(os.path.join(case, f"log.{app}")) else []
    n = 1
    while os.path.exists(os.path.join(case, f"log.{app}.{n}")):
        logs.append(os.path.join(case, f"log.{app}.{n}"))
        n += 1
    return logs


def set_start(case, start):
    """startFrom latestTime (a restart) or startTime (fresh) in system/controlDict (and in
    the processors' copies, which decomposed runs read from the case's system/)."""
    path = os.path.join(case, "system", "controlDict")
    txt = read_text(path)
    txt = re.sub(r"(?m)^startFrom\s+\S+;", f"startFrom       {'latestTime' if start else 'startTime'};", txt)
    with atomic_open(path) as f:
        f.write(txt)


# OpenFOAM takes a change of system/controlDict for one only if its time stamp is more than
# fileModificationSkew (10 s in /usr/share/openfoam/etc/controlDict) newer than the one it
# read: a controlDict written just before the solver starts is dated back by this much, so
# that a change made by the runner a few seconds into the run is seen (measured: a change 3 s
# after the file was written was never taken, 2026-12-21)
CONTROLDICT_BACKDATE_S = 60.0


def set_controls(case, backdate=False, **entries):
    """Set top-level entries of system/controlDict (e.g. endTime=600, stopAt="nextWrite").
    backdate: date the file back by CONTROLDICT_BACKDATE_S (before the solver starts)."""
    path = os.path.join(case, "system", "controlDict")
    txt = read_text(path)
    for k, v in entries.items():
        txt, n = re.subn(rf"(?m)^{k}\s+[^;]*;", f"{k:<15s} {v};", txt)
        if n != 1:
            raise FoamError(f"{path}: no single '{k}' entry to set")
    with atomic_open(path) as f:
        f.write(txt)
    if backdate:
        t = time.time() - CONTROLDICT_BACKDATE_S
        os.utime(path, (t, t))


def request_stop(case):
    """Ask the running solver to write its current time and stop (stopAt writeNow in
    system/controlDict; the case's controlDict must have runTimeModifiable true, and the
    solver reads it again before its next iteration). Where the stop happens depends on when
    the solver sees the change: request_stop_at stops at a given iteration."""
    path = os.path.join(case, "system", "controlDict")
    txt = read_text(path)
    new = re.sub(r"(?m)^stopAt\s+\S+;", "stopAt          writeNow;", txt)
    if new != txt:
        with atomic_open(path) as f:
            f.write(new)


def request_stop_at(case, iteration):
    """Ask the running steady solver (writeControl timeStep, deltaT 1) to write iteration
    `iteration` and stop there: endTime and writeInterval both `iteration` (stopAt endTime).
    Measured with simpleFoam (pitzDaily, 2026-12-21): asked at iteration 60 for 537 it wrote
    537 and stopped. A solver that reads the change when it is past `iteration` stops at
    once without writing its last iteration (endTime behind it): the caller must check that
    the time was written (airflow.main finishes such a run again from its last written time).
    (stopAt nextWrite instead would write, but it sets endTime to GREAT: unbounded.)"""
    set_controls(case, stopAt="endTime", endTime=int(iteration), writeInterval=int(iteration))


def clear_stop(case, controls=None):
    """Undo a stop request before the solver is started again: stopAt endTime, and the
    entries of `controls` (e.g. {"endTime": 2000, "writeInterval": 100}) as the case had them."""
    path = os.path.join(case, "system", "controlDict")
    txt = read_text(path)
    with atomic_open(path) as f:
        f.write(re.sub(r"(?m)^stopAt\s+(writeNow|nextWrite|noWriteNow);", "stopAt          endTime;", txt))
    if controls:
        set_controls(case, **controls)


def keep_last_times(case, keep=2, initial_time=0.0, drop_between=None):
    """Remove every written time folder but the last `keep` (and the initial time), in the
    case and each processor folder: what purgeWrite 2 leaves after an uninterrupted run (a
    solver started again purges only the times it wrote itself). drop_between (a, b): times
    strictly between a and b are removed first (those a solver may or may not have written
    while a stop request reached it). Set-aside <time>.incomplete folders stay. Called once
    the solver has finished; returns the times removed."""
    dirs = [case] + [os.path.join(case, d) for d in sorted(os.listdir(case)) if re.fullmatch(r"processor[0-9]+", d)]
    gone = []
    for d in dirs:
        times = [t for t in _times(d) if float(t) > initial_time * (1 + 1e-12)]
        if drop_between:
            lo, hi = drop_between      # never the last time: a run its residual targets ended before hi
            drop = [t for t in times[:-1] if float(lo) < float(t) < float(hi)]
            times = [t for t in times if t not in drop]
        else:
            drop = []
        for t in drop + (times[:-keep] if keep else times):
            shutil.rmtree(os.path.join(d, t))
            gone.append(t)
    return sorted(set(gone), key=float)


def clear_post_processing(case, start):
    """The function objects' output a run about to start from `start` (None: from the
    beginning) writes again: postProcessing/<name>/<t> for every t >= start (all of it for
    a fresh start). OpenFOAM does not overwrite a file that is there: it writes
    <file>_<t>.dat beside it, and a killed (or full-disk) run's empty fieldMinMax.dat hid the
    rerun's data from the pitot report (2026-12-21)."""
    post = os.path.join(case, "postProcessing")
    if not os.path.isdir(post):
        return
    if start is None:
        shutil.rmtree(post)
        return
    for name in os.listdir(post):
        for t in _times(os.path.join(post, name)):
            if float(t) >= float(start) * (1 - 1e-12):
                shutil.rmtree(os.path.join(post, name, t))


def run_solver(case, app, nprocs, restart_fields, monitor=None, initial_time=0.0, controls=None, before_start=None,
               poll_s=None, at_most=None):
    """Decompose (fresh runs), run `app` (on nprocs ranks), reconstruct the latest time.
    If the case holds a complete written time after its initial time (0, or the time a
    case started from another's fields was given), the solver continues from it
    (startFrom latestTime) and logs to log.<app>.<n>. Returns (rc, solver wall s, restart
    time or None). controls: the controlDict entries the case was made with (endTime,
    writeInterval), set again before the solver starts (a stop request changed them);
    before_start(case, start): called then, after them (e.g. to ask for a stop already due);
    poll_s: seconds between calls of monitor (default PROGRESS_EVERY_S); at_most: continue
    from no written time after this one (later ones are set aside)."""
    # solver ranks a killed run left writing time folders into this case (an Open MPI rank
    # can outlive its mpirun): stopped before the case is resumed or cleared
    liggghts_run.stop_orphans(case, exes=(app, "orterun", "mpirun"), label="cfd")
    start = latest_restart_time(case, restart_fields, initial_time, at_most)
    if start is not None:
        set_aside_after(case, start, app)   # a newer, cut-short time would be startFrom latestTime's pick
    set_start(case, start)
    clear_stop(case, controls)   # a run stopped by request_stop continues to its end time when rerun
    logs = solver_logs(case, app)
    clear_post_processing(case, start)
    if start is None:
        for d in os.listdir(case):
            if re.fullmatch(r"processor[0-9]+", d):
                shutil.rmtree(os.path.join(case, d))
        for lg in logs:
            os.remove(lg)
        logs = []
        if nprocs > 1:
            run_app(case, ["decomposePar", "-force"])
        log_name = app
    else:
        progress(f"{app}: restarting from the written time {start} (a rerun after an interruption)")
        log_name = f"{app}.{len(logs)}" if logs else app
    if before_start:
        before_start(case, start)
    set_controls(case, backdate=True)   # a change the monitor makes a few seconds on is seen
    rc, wall = run_app(case, [app], nprocs=nprocs, check=False, log_name=log_name, monitor=monitor, poll_s=poll_s)
    if nprocs > 1 and os.path.isdir(os.path.join(case, "processor0")):
        run_app(case, ["reconstructPar", "-latestTime"], check=False)
    return rc, wall, start


def write_paraview(case):
    """foamToVTK of the latest time (VTK/) and the empty case.foam ParaView opens."""
    run_app(case, ["foamToVTK", "-latestTime", "-overwrite"], check=False)
    write_text_atomic(os.path.join(case, "case.foam"), "")


YPLUS_RE = re.compile(r"patch (\S+) y\+ : min = ([-+0-9.eE]+), max = ([-+0-9.eE]+), average = ([-+0-9.eE]+)")


def y_plus(case, app):
    """y+ of the first cell centre on every wall patch at the latest time: OpenFOAM's yPlus
    function object run by `app -postProcess` (for k-epsilon with wall functions y+ =
    C_mu^(1/4) k^(1/2) y / nu at the first cell). Returns {patch: {"min", "max", "mean"}}
    (mean: arithmetic over the patch's faces, as the function object prints it); {} when
    the tool printed none."""
    run_app(case, [app, "-postProcess", "-func", "yPlus", "-latestTime"], log_name="yPlus", check=False)
    text = read_text(os.path.join(case, "log.yPlus"), errors="replace")
    return {m.group(1): {"min": float(m.group(2)), "max": float(m.group(3)), "mean": float(m.group(4))}
            for m in YPLUS_RE.finditer(text)}


def remove_decomposition(case):
    """The processor folders, once reconstructed (they hold a copy of every field)."""
    for d in os.listdir(case):
        if re.fullmatch(r"processor[0-9]+", d):
            shutil.rmtree(os.path.join(case, d))


# ----------------------------------------------------------------------------------
# reading what the solver wrote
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
            res.setdefault(f, []).append(float(m.group(2)))
        elif line.startswith("ExecutionTime"):
            times.append(float(line.split()[2]))
    return res, times


def read_logs(case, app):
    """The solver's logs over restarts, as one text in iteration order: a restarted run
    repeats the iterations after the time it restarted from, and its blocks replace the
    interrupted run's (each block from a 'Time = ' line to the next)."""
    blocks = {}
    for lg in solver_logs(case, app):
        text = read_text(lg, errors="replace")
        starts = [m.start() for m in re.finditer(r"(?m)^Time = ", text)]
        if not starts:
            blocks[(-1.0, lg)] = text
            continue
        for a, b in zip(starts, starts[1:] + [len(text)]):
            t = float(text[a + 7:text.index("\n", a)].strip())
            blocks = {k: v for k, v in blocks.items() if not (k[0] >= t and k[1] != lg)}
            blocks[(t, lg)] = text[a:b]
    return "".join(v for _, v in sorted(blocks.items(), key=lambda kv: kv[0][0]))


def solver_wall(case, app):
    """Solver seconds over every run of the case (interrupted ones included): the sum of
    each log's last ExecutionTime."""
    total = 0.0
    for lg in solver_logs(case, app):
        ts = re.findall(r"(?m)^ExecutionTime = ([0-9.eE+-]+)", read_text(lg, errors="replace"))
        total += float(ts[-1]) if ts else 0.0
    return total


def read_probes(case, field="U", name="probes", vectors=None):
    """postProcessing/<name>/<start>/<field> over every start time (restarts write a new
    folder) -> (iterations, [[vector per probe] or [scalar per probe] per iteration]);
    a restart's rows replace any later rows of the run before it. `vectors`: whether the
    field is a vector (default: U is, the others are not)."""
    base = os.path.join(case, "postProcessing", name)
    rows = {}
    for start in _times(base):
        path = os.path.join(base, start, field)
        if not os.path.exists(path):
            continue
        new = {}
        for line in read_text(path).splitlines():
            if line.startswith("#") or not line.strip():
                continue
            nums = [float(x) for x in line.replace("(", " ").replace(")", " ").split()]
            row = nums[1:]
            vec = field == "U" if vectors is None else vectors
            new[nums[0]] = [row[i:i + 3] for i in range(0, len(row), 3)] if vec else row
        if new:               # the interrupted run's rows from here on are replaced, not mixed in
            first = min(new)
            rows = {k: v for k, v in rows.items() if k < first}
            rows.update(new)
    its = sorted(rows)
    return its, [rows[i] for i in its]


def monitor_steady(app, max_iter, probe_names=None, case=None):
    """A monitor for run_app: prints iteration, initial residuals, the probes' drift over
    the last 20 % and the time left at the current rate, about every PROGRESS_EVERY_S
    seconds (it may be called more often: run_app's poll_s)."""
    t0 = time.time()
    state = {"first_it": None, "printed": 0.0}

    def mon(log):
        if time.time() - state["printed"] < PROGRESS_EVERY_S - 0.5:
            return
        state["printed"] = time.time()
        text = read_text(log, errors="replace")
        its = re.findall(r"(?m)^Time = ([0-9.eE+-]+)", text)
        if not its:
            progress(f"{app}: starting")
            return
        it = float(its[-1])
        if state["first_it"] is None:
            state["first_it"] = it
        starts = [m.start() for m in re.finditer(r"(?m)^Time = ", text)]
        res, _ = parse_residuals(text[starts[-2]:starts[-1]] if len(starts) >= 2 else text)
        rs = ", ".join(f"{k} {v[-1]:.2e}" for k, v in res.items() if v)
        done = it - state["first_it"]
        rate = done / max(time.time() - t0, 1e-9)
        left = f"at most {(max_iter - it) / rate:.0f} s left" if rate > 0 else "time left not known yet"
        drift = ""
        if case:
            try:
                _, U = read_probes(case)
                speeds = [[sum(c * c for c in u) ** 0.5 for u in row] for row in U]
                if len(speeds) >= 10:
                    w = speeds[int(0.8 * len(speeds)):]
                    scale = max(max(speeds[-1]), 1e-12)
                    d = max(max(abs(x[i] - speeds[-1][i]) for x in w) / scale for i in range(len(speeds[-1])))
                    drift = f", probe drift {d:.2%}"
            except (OSError, ValueError, IndexError):
                pass
        progress(f"{app}: iteration {it:g} of {max_iter}, initial residuals {rs}{drift}; "
                 + (f"{rate:.2f} it/s, " if rate > 0 else "") + left)
    return mon


def log(msg):
    print(msg, flush=True)
    sys.stdout.flush()
