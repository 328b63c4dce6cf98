#!/usr/bin/python3
"""Independent runs of one drycoat stage script, `jobs` at a time, one core each (the
studies: sector-fcrit, sector-frames, sector-dt, chamber-study). A run whose record says
it finished with the same parameters is reused, not redone; each run's output goes to
OUT.log beside its folder, and a progress line (the runs' latest `progress:` lines) is
printed every ~10 s."""
import json
import os
import subprocess
import time

from drycoat.fileio import read_text

PY = "/usr/bin/python3"


def finished(out, record, params):
    """True if out/record exists, says exit_code 0 and was made with these (typed) params."""
    rec = os.path.join(out, record)
    if not os.path.exists(rec):
        return False
    with open(rec) as f:
        r = json.load(f)
    return r.get("params") == params and r.get("exit_code") == 0


def run_many(jobs, tasks, script, done=lambda out, args: False):
    """tasks: list of (out_dir, [script args]); `script` (a path) is run as
    `script --out out_dir args`, `jobs` at a time. done(out, args): True skips the task
    (already computed). Returns {out_dir: exit code}."""
    pending = list(tasks)
    running = {}
    codes = {}
    last_report = time.time()
    while pending or running:
        while pending and len(running) < jobs:
            out, args = pending.pop(0)
            if done(out, args):
                codes[out] = 0          # already computed with these parameters: reuse
                continue
            log = open(out + ".log", "w")
            # concurrent runs on a core each (a free slot's core, counted from $DRYCOAT_CORE
            # when this runner was itself given a core); one run at a time is bound only if
            # DRYCOAT_CORE asks for it (liggghts_run.mpirun)
            busy = {slot for _, _, slot in running.values()}
            slot = min(set(range(jobs)) - busy)
            env = dict(os.environ)
            if jobs > 1 or os.environ.get("DRYCOAT_CORE"):
                base = int(os.environ.get("DRYCOAT_CORE") or 0)
                env["DRYCOAT_CORE"] = str((base + slot) % (os.cpu_count() or 1))
            running[out] = (subprocess.Popen([PY, script, "--out", out] + args, stdout=log,
                                             stderr=subprocess.STDOUT, env=env), log, slot)
        for out, (proc, log, _) in list(running.items()):
            if proc.poll() is not None:
                log.close()
                codes[out] = proc.returncode
                del running[out]
        if running and time.time() - last_report > 10:
            last_report = time.time()
            state = []
            for out in running:
                lines = [ln for ln in read_text(out + ".log", errors="replace").splitlines()
                         if ln.startswith("progress:")]
                state.append(f"{os.path.basename(out)}: " + (lines[-1][len("progress:"):].strip().split(",")[0]
                                                             if lines else "starting"))
            print(f"progress: {len(codes)} of {len(tasks)} runs done; " + "; ".join(state), flush=True)
        time.sleep(0.5)
    return codes
