"""The stage engine: a scene is a declared list of stages (a graph: each stage names the
stages it needs), each stage a command run in the run folder with its output folder.

A rerun skips a stage whose record still matches its command, its inputs and its outputs
on disk; a missing or changed output redoes that stage and the stages after it. A stage
killed half-way continues from its restart files when it is rerun with the same command
and inputs (its `records/<stage>.started.json` says which). A stage is recorded only after
it exited 0 and its outputs passed its check (Stage.check, by default
drycoat.outputs.check_outputs: JSON that parses, LIGGGHTS dumps and logs complete); one
that fails the check is not recorded and is redone from its start on the next run.
"""
import difflib
import math
import os
import re
import shlex
import subprocess
import sys
import time

from drycoat import pythonpath
from drycoat.aircache import resolve_air
from drycoat.fileio import free_space, read_json, write_error, write_json_atomic
from drycoat.liggghts_run import core_setting
from drycoat.outputs import check_outputs
from drycoat.params import ParamError, format_value, split_pairs
from drycoat.records import check_record, portable, read_record, record_path, write_record
from drycoat.runfolder import HELD_LOCKS, RunLock, UsageError, check_name, default_name, lock_holder, versions


class Stage:
    """One step of a scene. cmd(paths) -> argv, run in the run folder; paths maps each
    stage's name to its output folder (absolute; a reused stage's lies in another run).
    kind + identity: what the stage makes and from which parameters (the air-field cache).
    show: its output is a table the user reads (the pitot table): printed on the console too.
    check(out) -> None or why the outputs in out are not complete (a sentence naming the file);
    run before the stage is recorded. Default: drycoat.outputs.check_outputs.
    """

    def __init__(self, name, out, cmd, deps=(), kind=None, identity=None, show=False, check=check_outputs):
        self.name, self.out, self.cmd, self.deps = name, out, cmd, list(deps)
        self.kind, self.identity, self.show, self.check = kind, identity, show, check
        self.external = None        # run folder holding this stage when it is reused


class Scene:
    """name (and old names kept as aliases); desc: one line; param_sets: the stages'
    ParamSets (names must not collide); build(p) -> the stages for typed parameters p;
    checks: functions of p run before the first stage (they raise ParamError); defaults:
    the scene's own defaults of its stages' parameters; reuses_air: the scene takes an air
    field from the runs folder (air=auto|new|RUN); runtime: what a run costs, for --list."""

    def __init__(self, name, desc, param_sets, build, checks=(), reuses_air=False, defaults=None, aliases=(),
                 runtime=""):
        self.name, self.desc, self.param_sets, self.build, self.checks = name, desc, param_sets, build, checks
        self.reuses_air, self.aliases, self.runtime = reuses_air, tuple(aliases), runtime
        self.scene_defaults = dict(defaults or {})
        owner = {}
        for ps in param_sets:
            for prm in ps:
                if prm.name in owner:
                    raise TypeError(f"scene {name}: parameter {prm.name} declared by stages {owner[prm.name]} and "
                                    f"{ps.stage}")
                owner[prm.name] = ps.stage
        self.owner = owner
        for k, v in self.scene_defaults.items():
            if k not in owner:
                raise TypeError(f"scene {name}: a default for {k}, which none of its stages has")
            self.param(k).check(v)

    def params(self):
        return [(ps.stage, prm) for ps in self.param_sets for prm in ps]

    def defaults(self):
        return {prm.name: self.scene_defaults.get(prm.name, prm.default) for _, prm in self.params()}

    def parse(self, values):
        """{key: text} -> typed dict with defaults; unknown keys refused (with the nearest name)."""
        p = self.defaults()
        for k, text in values.items():
            if k not in self.owner:
                near = difflib.get_close_matches(k, list(self.owner), n=1, cutoff=0.6)
                hint = f"; did you mean {near[0]}?" if near else ""
                raise UsageError(f"scene {self.name} has no parameter '{k}'{hint} (./Allrun {self.name} --help "
                                 f"lists its {len(self.owner)} parameters)")
            prm = self.param(k)
            try:
                p[k] = prm.parse(text)
            except ParamError as e:
                raise UsageError(str(e) + unit_hint(prm, text))
        return p

    def param(self, name):
        for ps in self.param_sets:
            if name in ps:
                return ps.params[name]
        raise KeyError(name)


def unit_hint(prm, text):
    """' (75 um is 7.5e-05 m?)' when a length was given in micrometres or millimetres and that
    reading would be accepted."""
    if prm.unit != "m" or prm.range is None:
        return ""
    try:
        v = float(text)
    except ValueError:
        return ""
    lo, hi = prm.range
    for factor, unit in ((1e-6, "um"), (1e-3, "mm")):
        if math.isfinite(v) and lo <= v * factor <= hi:
            return f" (lengths are in metres: {text} {unit} is {v * factor:g} m)"
    return ""


def parse_scene(sc, pairs):
    """key=value words -> (typed parameters, the given {key: text}, run name). Every check
    that needs no computed result runs here, before anything is written."""
    try:
        given = split_pairs(pairs)
    except ParamError as e:
        raise UsageError(str(e))
    name = given.pop("name", None)
    if name is not None:
        check_name(name)
    p = sc.parse(given)
    if "air" in p and p["air"] not in ("auto", "new"):
        check_name(p["air"], "air")
    return p, given, name or default_name(sc.name, given)


def run_checks(sc, p):
    try:
        for chk in sc.checks:
            chk(p)
    except ParamError as e:        # GeometryError is one
        raise UsageError(str(e))


def prepare(sc, pairs, force, runs_dir):
    """Everything a run decides before it writes anything: the typed parameters (checked), the
    run folder, the reused air field. Returns (p, run, external)."""
    p, given, name = parse_scene(sc, pairs)
    try:
        core_setting()              # $DRYCOAT_CORE, if set, names a core: checked before anything runs
    except ValueError as e:
        raise UsageError(str(e))
    run = os.path.join(os.path.abspath(runs_dir), name)
    external = None
    if sc.reuses_air and p["air"] not in ("auto", "new"):
        # air=RUN: the field owns its rpm and geometry; a clash with them is the first thing to say
        p, external = resolve_air(sc, p, given, runs_dir, run)
        run_checks(sc, p)
    else:
        run_checks(sc, p)
        if sc.reuses_air:
            p, external = resolve_air(sc, p, given, runs_dir, run)
            run_checks(sc, p)          # again with the field's own parameters
    rec_path = os.path.join(run, "params")
    if os.path.exists(run):
        holder = lock_holder(run)
        if holder:                 # a run at work there (maybe started a moment ago: no record yet)
            raise UsageError(f"run folder {run} is in use by {holder}; wait for it to finish, or choose name=...")
        try:
            old = read_json(rec_path) if os.path.exists(rec_path) else None
        except (OSError, ValueError):      # a folder, unreadable, garbled
            old = None
        if not isinstance(old, dict):
            old = None
        if old is not None and isinstance(old.get("params"), dict):
            # a parameter added to the scene after the folder was made counts as given its default there
            defaults = sc.defaults()
            old["params"] = {**{k: v for k, v in defaults.items() if k not in old["params"]}, **old["params"]}
        names = (sc.name,) + sc.aliases
        if not force and (old is None or old.get("scene") not in names or old.get("params") != p):
            what = "no drycoat parameter record" if old is None else \
                "another scene" if old.get("scene") not in names else "other parameters: " + ", ".join(
                    f"{k} {format_value(old['params'].get(k))} -> {format_value(v)}"
                    for k, v in p.items() if old["params"].get(k) != v)
            raise UsageError(f"run folder {run} exists with {what}; choose name=... or pass --force to redo it")
    return p, run, external


def run_scene(sc, pairs, force, runs_dir, dry_run=False):
    p, run, external = prepare(sc, pairs, force, runs_dir)
    if dry_run:
        return plan(sc, p, run, external, force)
    try:
        os.makedirs(run, exist_ok=True)
    except OSError as e:
        raise UsageError(f"cannot make the run folder {run}: {e.strerror} (--runs or DRYCOAT_RUNS)")
    lock = RunLock(run)
    lock.acquire()
    try:
        return execute(sc, p, run, external, force)
    finally:
        lock.release()


def stage_paths(sc, p, run, external):
    try:
        stages = sc.build(p)
    except ParamError as e:           # a build that looks at its inputs (air_field=) refuses in one line
        raise UsageError(str(e))
    paths = {st.name: st.external[1]["out"] if st.external else os.path.join(run, st.out) for st in stages}
    if external:
        other, mrec, rec = external
        for st in stages:
            if st.kind in ("mesh", "cfd"):
                st.external = (other, mrec if st.kind == "mesh" else rec)
                paths[st.name] = st.external[1]["out"]
    return stages, paths


def plan(sc, p, run, external, force):
    """--dry-run: every parameter and check passed; print what a run would do, write nothing."""
    stages, paths = stage_paths(sc, p, run, external)
    print(f"drycoat: scene {sc.name} -> {run} (dry run: parameters and checks passed; nothing is written)")
    if sc.reuses_air and not external and p.get("air") == "auto" and any(st.kind == "cfd" for st in stages):
        print("  no finished air field with this geometry and these air parameters under the runs folder: the cfd "
              f"stage computes one here (mesh={p.get('mesh')}, nprocs={p.get('nprocs')})")
    digests = {}
    for st in stages:
        if st.external:
            print(f"  {st.name:14s} reused from {st.external[1]['out']}")
            digests[st.name] = st.external[1]["digest"]
            continue
        cmd = st.cmd(paths)
        deps = {d: digests.get(d) for d in st.deps}
        why = "--force" if force else check_record(run, st.name, paths[st.name], cmd, deps)
        rec = read_record(run, st.name) if why is None else None
        digests[st.name] = rec["digest"] if rec else None
        if why is None:
            state = "up to date"
        elif why == "not run yet" and continues(run, st.name, cmd, deps):
            state = "would resume (interrupted)"
        else:
            state = "would run" + ("" if why == "not run yet" else f" ({why})")
        print(f"  {st.name:14s} {state}")
    return 0


def continues(run, name, cmd, deps):
    """True if the stage was interrupted with this command and these inputs (its started
    record says so: the command compared as recorded, `portable`, so also in a moved or
    copied run folder): a rerun continues it from its restart files."""
    try:
        was = read_json(record_path(run, name + ".started"))
    except (OSError, ValueError):
        return False
    return isinstance(was, dict) and was.get("deps") == deps and portable(was.get("command"), run) == portable(cmd, run)


def warning_line(line):
    """A line of a stage's output that the user must see (LIGGGHTS' and drycoat's warnings)."""
    return bool(re.match(r"\s*(\S+: )?(warning|WARNING)\b", line))


def execute(sc, p, run, external, force):
    stages, paths = stage_paths(sc, p, run, external)
    write_json_atomic(os.path.join(run, "params"),
                      {"scene": sc.name, "params": p, "command": " ".join(shlex.quote(a) for a in sys.argv),
                       "air_field": os.path.basename(external[0]) if external else None, "versions": versions(),
                       "date": time.strftime("%Y-%m-%d %H:%M:%S")})
    if external:
        print(f"drycoat: reusing the air field {external[2]['out']} (same geometry and air parameters; air=new "
              "computes one here)", flush=True)
    print(f"drycoat: scene {sc.name} -> {run}", flush=True)
    if sc.reuses_air and not external and p.get("air") == "auto" and \
            check_record(run, "cfd", paths.get("cfd", "")) is not None:
        print("drycoat: no finished air field with this geometry and these air parameters under the runs folder: "
              f"computing one here first (mesh={p.get('mesh')}: the coarse mesh takes 1-2 min on 2 cores, "
              "medium and fine longer; air=RUN names a run folder holding one)", flush=True)
    digests = {}
    warnings = []
    t_all = time.time()
    for st in stages:
        if st.external:
            other, erec = st.external
            why = None if erec.get("input_only") else check_record(other, erec["stage"], erec["out"])
            if why:
                print(f"drycoat: the reused air field in {other} is no longer valid: {why}", file=sys.stderr)
                return 2
            digests[st.name] = erec["digest"]
            print(f"  {st.name:12s} reused from {erec['out']}", flush=True)
            continue
        cmd = st.cmd(paths)
        deps = {d: digests[d] for d in st.deps}
        why = "--force" if force else check_record(run, st.name, paths[st.name], cmd, deps)
        if why is None:
            digests[st.name] = read_record(run, st.name)["digest"]
            print(f"  {st.name:12s} up to date (log.{st.name})", flush=True)
            continue
        if os.path.exists(record_path(run, st.name)):
            os.remove(record_path(run, st.name))
        # an interrupted stage may continue only with the same command and inputs it started
        # with (its started record says which); else, or if an output changed, afresh
        started = record_path(run, st.name + ".started")
        fresh = force or why != "not run yet" or not continues(run, st.name, cmd, deps)
        os.makedirs(os.path.dirname(started), exist_ok=True)
        write_json_atomic(started, {"command": portable(cmd, run), "deps": deps}, indent=None)
        t0 = time.time()
        reason = {"not run yet": "first run" if fresh else "continuing an interrupted run"}.get(why, why)
        print(f"  {st.name:12s} running ({reason}) ... (log.{st.name})", flush=True)
        log = os.path.join(run, f"log.{st.name}")
        rc, tail, warned = run_logged(cmd, run, log, st.name, fresh=fresh)
        warnings += [(st.name, w) for w in warned]
        wall = time.time() - t0
        # the outputs are checked before the stage counts as done: a full disk leaves files cut
        # short that no writer reported (LIGGGHTS'), and a record would make them final
        if rc == 0 and not os.path.isdir(paths[st.name]):
            incomplete = f"it wrote no {paths[st.name]}"
        else:
            incomplete = st.check(paths[st.name]) if rc == 0 and st.check else None
        if rc == 0 and not incomplete:
            print(f"  {st.name:12s} ok in {wall:.0f} s" + (f": {tail}" if tail else ""), flush=True)
        else:           # why: the one line on stderr below
            why = f"exit {rc}" if rc else "outputs incomplete"
            print(f"  {st.name:12s} FAILED ({why}) in {wall:.0f} s", flush=True)
        if rc != 0:
            print(f"drycoat: stage {st.name} failed: {failure_line(tail, run)}; see {log}", file=sys.stderr)
            return rc
        if incomplete:
            os.remove(started)          # not continued from these outputs: the next run redoes it from its start
            print(f"drycoat: stage {st.name} not recorded, its outputs are incomplete: {incomplete}; the next run "
                  "redoes it", file=sys.stderr)
            return 3
        if st.show:
            with open(log, errors="replace") as f:
                for line in f:
                    if not line.startswith(("#", "progress:")):
                        print(f"  | {line.rstrip()}")
        digests[st.name] = write_record(run, st, paths[st.name], cmd, deps, wall)["digest"]
        os.remove(started)
    print(f"drycoat: done in {time.time() - t_all:.0f} s. Results: {run}")
    for dirpath, _, files in sorted(os.walk(run)):
        for fn in sorted(files):
            if fn.endswith((".png", ".csv")) and "report" in dirpath:
                print(f"  result:   {os.path.join(dirpath, fn)}")
    if "view" in paths and os.path.exists(os.path.join(paths["view"], "view.pvsm")):
        print(f"  ParaView: cd {shlex.quote(paths['view'])} && paraview --state=view.pvsm")
    elif "view" in paths and os.path.exists(os.path.join(paths["view"], "view.py")):
        print(f"  ParaView (needs ParaView's Python): paraview --script="
              f"{shlex.quote(os.path.join(paths['view'], 'view.py'))}")
    if warnings:
        print(f"drycoat: {len(warnings)} warning(s) in this run's logs:")
        for name, w in warnings:
            print(f"  log.{name}: {w}")
    return 0


def failure_line(tail, run):
    """A failed stage's last log line for the one-line message; when the run folder's disk is
    nearly full (the stage may not have been able to write its own message), it says so."""
    try:
        free = free_space(run)
    except OSError:
        return tail
    if free < 50e6 and "MB free" not in tail:
        return f"{tail} ({free / 1e6:.1f} MB free on the run folder's disk)"
    return tail


def stage_env(fresh):
    """The environment of a stage: the package on PYTHONPATH (the stage scripts import it),
    DRYCOAT_FRESH=1 when it must not continue an interrupted run of itself."""
    env = dict(os.environ, PYTHONUNBUFFERED="1")
    env["PYTHONPATH"] = pythonpath(env.get("PYTHONPATH", ""))
    if fresh:
        env["DRYCOAT_FRESH"] = "1"
    if env.get("DRYCOAT_BUILD"):            # the stage runs in its own folder
        env["DRYCOAT_BUILD"] = os.path.abspath(env["DRYCOAT_BUILD"])
    return env


def run_logged(cmd, cwd, log, label, fresh=False):
    """Run a stage's command with its output in `log`; the lines it marks "progress:"
    (every ~10 s from the long stages: iteration and residuals, simulated time and rate,
    time left) and its warnings also go to the terminal. The stage writes into the log file
    itself (not into a pipe to this process), so a stage whose ./Allrun is killed runs on to
    its end, keeping the run folder locked (the lock's fd is inherited), instead of dying on
    its next line. Returns (exit code, the log's last line, the warnings)."""
    warned = []
    last = ""
    with open(log, "w") as logf:     # a stream the stage writes into: not atomic
        try:
            logf.write("# " + " ".join(shlex.quote(c) for c in cmd) + "\n")
            logf.flush()
        except OSError as e:
            raise write_error(log, e)
        proc = subprocess.Popen(cmd, cwd=cwd, stdout=logf, stderr=subprocess.STDOUT, env=stage_env(fresh),
                                pass_fds=tuple(HELD_LOCKS))
    with open(log, errors="replace") as follow:
        pending = ""
        while True:
            rc = proc.poll()
            chunk = follow.read()
            pending += chunk
            *lines, pending = pending.split("\n")
            for line in lines:
                if line.strip() and not line.startswith("# "):
                    last = line.strip()
                if line.startswith("progress:"):
                    print(f"  {label:12s} {line[len('progress:'):].strip()}", flush=True)
                elif warning_line(line) and line.strip() not in warned and len(warned) < 50:
                    warned.append(line.strip())
                    print(f"  {label:12s} {line.strip()}", flush=True)
            if rc is not None and not chunk:
                if pending.strip():
                    last = pending.strip()
                return rc, last, warned
            if not chunk:
                time.sleep(0.2)
