#!/usr/bin/python3
"""Fault injection: drycoat must survive bad input, kills, corrupted outputs, a full disk
and two runs on one folder. Prints every case with its verdict and the count of cases tried
and survived; exits 1 if one did not survive.

  faults.py [--only input,kill,corrupt,disk,lock,move] [--keep DIR]

  input    every scene x every kind of bad value (unknown key, not a number, below and
           above the range, empty, repeated, shell text, NaN/inf, path names): refused with
           exit 2 in under 20 s, the message naming the key, nothing written, no shell
           text executed
  kill     kill -9 the CFD solver in the middle (air stage, coarse mesh, 60 iterations
           written every 20): the rerun continues from the latest written iteration and
           its final fields equal an uninterrupted run's, bit for bit; kill -9 a sector
           DEM stage in the oscillation: the rerun continues from its latest restart file
           and the bed's final state matches an uninterrupted run's (tolerance below)
  corrupt  a truncated dump, a missing or garbled record: one line naming the file, exit
           non-zero, no traceback
  disk     a full disk (a 3 MB tmpfs as the runs folder; needs root to mount it): the sector
           DEM stage fails with one line naming the file and the free space, exit
           non-zero, no traceback, no stage recorded with outputs cut short; after the
           tmpfs is enlarged the same command redoes the stage and finishes. Then the
           disk filled again to 0.2 MB before the report stage: the same, for a stage
           whose outputs are JSON, CSV and PNG files written by Python
  lock     a second ./Allrun on a folder in use is refused, naming the holder
  move     a finished sector run folder copied (cp -a, cp -r) into its runs folder and into
           another, and moved (mv): the same command there says every stage up to date and
           runs nothing; a run killed in its DEM stage, copied to another runs folder: the
           copy continues from its restart file and finishes, the original left as it was;
           an air run copied and its cfd/ deleted: full-chamber air=COPY (--dry-run) is
           refused in one line naming COPY's cfd/ (it ran on the original's field)
"""
import argparse
import contextlib
import io
import os
import shutil
import signal
import subprocess
import sys
import tempfile
import time

import numpy as np

HERE = os.path.dirname(os.path.abspath(__file__))
ROOT = os.path.dirname(os.path.dirname(HERE))
ALLRUN = os.path.join(ROOT, "Allrun")
PY = "/usr/bin/python3"
sys.path[:0] = [os.path.join(ROOT, "coupling", "python")]
# the stage scripts it runs by hand import the drycoat package (./Allrun passes it itself)
import drycoat  # noqa: E402
from drycoat.fileio import read_bytes, read_json, read_text, write_json_atomic, write_text_atomic  # noqa: E402
os.environ["PYTHONPATH"] = drycoat.pythonpath()

results = []


def case(name, ok, detail=""):
    results.append((name, ok, detail))
    print(f"  {'survived' if ok else 'FAILED  '}  {name}" + (f"  -- {detail}" if detail and not ok else ""),
          flush=True)


def allrun(args, runs, timeout=60, cwd=None):
    return subprocess.run([ALLRUN, *args, "--runs", runs], capture_output=True, text=True, timeout=timeout,
                          cwd=cwd)


# ----------------------------------------------------------------------------------
BAD_VALUES = {   # kind -> function(param) -> list of bad key=value words
    "unknown key": lambda p: ["no_such_key=1"],
    "not a number": lambda p: [f"{p.name}=abc"] if p.kind in (int, float) else [],
    "below range": lambda p: [f"{p.name}={p.range[0] - abs(p.range[0]) - 1}"] if p.kind in (int, float) else [],
    "above range": lambda p: [f"{p.name}={p.range[1] * 10 + 1}"] if p.kind in (int, float) else [],
    "empty": lambda p: [f"{p.name}="] if p.kind is not str or p.choices else [],
    "NaN / inf": lambda p: [f"{p.name}=nan", f"{p.name}=inf"] if p.kind in (int, float) else [],
    "not a choice": lambda p: [f"{p.name}=bogus"] if p.choices else [],
    "repeated key": lambda p: [f"{p.name}={p.default}", f"{p.name}={p.default}"] if p.kind is not str else [],
    "list item out of range": lambda p: [f"{p.name}=1,{p.range[1] * 10 + 1}"] if p.kind == "floats" else [],
}
CROSS = [   # checks that need more than one value, or the geometry (scene, kind, key named, words)
    ("air", "blades nearly touching at the hub", "blade_thickness", ["n_blades=24", "blade_thickness=0.0078"]),
    ("air", "impossible geometry", "blade_tip_radius", ["blade_tip_radius=0.2"]),
    ("air", "ranks above the cores", "nprocs", [f"nprocs={(os.cpu_count() or 1) + 1}"]),
    ("full-chamber", "time step too long", "dt", ["d_p=1e-6", "dt=1e-7"]),
    ("full-chamber", "start zone too small", "n", ["n=100000", "d_p=1e-3"]),
    ("full-chamber", "air field missing", "air", ["air=nosuchrun"]),
    ("sector", "bed does not fit", "n_scale", ["n_scale=10"]),
    ("sector", "overdamped contact", "damping_scale", ["damping_scale=100"]),
    ("sector-fcrit", "one frequency", "freqs", ["freqs=2"]),
    ("sector-fcrit", "jobs=0", "jobs", ["jobs=0"]),
    ("sector-dt", "jobs=0", "jobs", ["jobs=0"]),
]
SHELL = ["name=$(touch INJECTED)", "name=`touch INJECTED`", "name=a;touch INJECTED", "air=$(touch INJECTED)",
         "name=../escaped", "name=/tmp/escaped", "name=a/b", "name=", "name=.hidden"]


def bad_input():
    from drycoat.scenes import all_scenes
    with tempfile.TemporaryDirectory() as runs, tempfile.TemporaryDirectory() as cwd:
        for scene, sc in {sc.name: sc for sc in all_scenes().values()}.items():
            tried = []
            # every kind of bad value, each on up to three parameters spread over the
            # scene's stages (one parser checks them all; the spread catches a stage whose
            # declaration lost its range), and the cross checks below
            params = sc.params()
            for kind, make in BAD_VALUES.items():
                cands = [(st, prm, make(prm)) for st, prm in params if make(prm)]
                picks = cands if len(cands) <= 3 else [cands[0], cands[len(cands) // 2], cands[-1]]
                for _, prm, words in picks[:1] if kind == "unknown key" else picks:
                    tried.append((kind, prm.name, words))
            tried += [("shell or path text", "name" if w.startswith("name") else "air", [w]) for w in SHELL
                      if not w.startswith("air") or "air" in sc.owner]
            tried += [(kind, key, words) for s2, kind, key, words in CROSS if s2 == scene]
            for kind, key, words in tried:
                t0 = time.time()
                r = allrun([scene, *words], runs, cwd=cwd)
                dt = time.time() - t0
                named = (key in r.stderr) or ("no_such_key" in r.stderr) or ("given twice" in r.stderr)
                ok = r.returncode == 2 and named and dt < 20 and "Traceback" not in r.stderr and not os.listdir(runs) \
                    and not os.path.exists(os.path.join(cwd, "INJECTED"))
                case(f"input  {scene:12s} {kind:22s} {' '.join(words)}", ok,
                     f"exit {r.returncode} in {dt:.1f} s: {r.stderr.strip()[-300:]}")
                for f in os.listdir(runs):
                    shutil.rmtree(os.path.join(runs, f), ignore_errors=True)


# ----------------------------------------------------------------------------------
def kill_when(proc, path, pattern, timeout):
    """SIGKILL the process group of proc once `pattern` (a string, or a function of the
    file's text) appears in the file at `path`."""
    t0 = time.time()
    test = pattern if callable(pattern) else (lambda text: pattern in text)
    while time.time() - t0 < timeout:
        if proc.poll() is not None:
            return False
        if os.path.exists(path) and test(read_text(path, errors="replace")):
            os.killpg(proc.pid, signal.SIGKILL)
            proc.wait()
            return True
        time.sleep(0.2)
    os.killpg(proc.pid, signal.SIGKILL)
    return False


def same_fields(a, b, time_dir, fields=("U", "p", "k", "epsilon")):
    diff = [f for f in fields if read_bytes(os.path.join(a, time_dir, f)).split(b"internalField", 1)[1]
            != read_bytes(os.path.join(b, time_dir, f)).split(b"internalField", 1)[1]]
    return diff


def kill_cfd(work):
    mesh = os.path.join(work, "mesh")
    subprocess.run([PY, os.path.join(ROOT, "meshes/hybridizer.py"), "--out", mesh, "mesh=coarse"], check=True,
                   capture_output=True)
    args = ["rpm=5000", "nprocs=2", "max_iter=60", "write_every=20", "tol_p=1e-9", "tol_U=1e-9"]
    straight = os.path.join(work, "straight")
    r = subprocess.run([PY, os.path.join(ROOT, "openfoam-cases/airflow.py"), "--mesh", mesh, "--case", straight] + args,
                       capture_output=True, text=True)
    # the uninterrupted reference must itself run its 60 iterations (it is stopped there unconverged, exit 3)
    ref = os.path.join(straight, "convergence.json")
    ref_its = read_json(ref).get("iterations") if os.path.exists(ref) else None
    case("kill   CFD uninterrupted reference runs its 60 iterations", ref_its == 60,
         f"exit {r.returncode}, iterations {ref_its}: {r.stderr.strip()[-300:]}")
    killed = os.path.join(work, "killed")
    proc = subprocess.Popen([PY, os.path.join(ROOT, "openfoam-cases/airflow.py"), "--mesh", mesh, "--case", killed]
                            + args, stdout=subprocess.DEVNULL, stderr=subprocess.DEVNULL, start_new_session=True)
    hit = kill_when(proc, os.path.join(killed, "log.simpleFoam"), "\nTime = 33\n", 600)
    before = sorted(os.listdir(os.path.join(killed, "processor0"))) if hit else []
    r2 = subprocess.run([PY, os.path.join(ROOT, "openfoam-cases/airflow.py"), "--mesh", mesh, "--case", killed] + args,
                        capture_output=True, text=True)
    conv = read_json(os.path.join(killed, "convergence.json")) if os.path.exists(
        os.path.join(killed, "convergence.json")) else {}
    ok = hit and conv.get("restarted_from") == "20" and conv.get("iterations") == 60
    case("kill   CFD killed at iteration 33, rerun continues from 20", ok,
         f"killed={hit}, times then {before}, rerun: {r2.stdout.strip()[-200:]} {r2.stderr.strip()[-300:]}; "
         f"restarted_from {conv.get('restarted_from')}, iterations {conv.get('iterations')}")
    if ok:
        diff = same_fields(straight, killed, "60")
        case("kill   CFD fields after the resumed run equal the uninterrupted run's, bit for bit", not diff,
             f"differ: {diff}")


def kill_cfd_stop(work):
    """A run that the probe-stop rule ends (residual targets out of reach), killed after the
    runner asked for the stop and before the solver reached it, then rerun: it must stop at
    the iteration the uninterrupted run stopped at, with the same fields and the same two
    written times (#20 defect 10: it stopped at 605 instead of 611 and left 200 and 300)."""
    mesh = os.path.join(work, "mesh")
    if not os.path.isdir(mesh):
        subprocess.run([PY, os.path.join(ROOT, "meshes/hybridizer.py"), "--out", mesh, "mesh=coarse"], check=True,
                       capture_output=True)
    args = ["rpm=5000", "nprocs=2", "max_iter=1500", "write_every=100", "tol_p=1e-9", "tol_U=1e-9",
            "probe_stop=0.005"]
    straight = os.path.join(work, "stop-straight")
    r = subprocess.run([PY, os.path.join(ROOT, "openfoam-cases/airflow.py"), "--mesh", mesh, "--case", straight] + args,
                       capture_output=True, text=True)
    ref = read_json(os.path.join(straight, "convergence.json")) if os.path.exists(
        os.path.join(straight, "convergence.json")) else {}
    rec = read_json(os.path.join(straight, "probe_stop.json")) if os.path.exists(
        os.path.join(straight, "probe_stop.json")) else {}
    ok = r.returncode == 0 and rec.get("stop_at") == ref.get("iterations") and not rec.get("late")
    case("kill   CFD probe-stopped reference stops where the rule asked", ok,
         f"exit {r.returncode}, iterations {ref.get('iterations')}, record {rec}: {r.stderr.strip()[-300:]}")
    if not ok:
        return
    killed = os.path.join(work, "stop-killed")
    proc = subprocess.Popen([PY, os.path.join(ROOT, "openfoam-cases/airflow.py"), "--mesh", mesh, "--case", killed]
                            + args, stdout=subprocess.DEVNULL, stderr=subprocess.DEVNULL, start_new_session=True)
    at = rec["iteration"] + 10       # the stop asked (record written), the solver short of it
    hit = kill_when(proc, os.path.join(killed, "log.simpleFoam"),
                    lambda text: os.path.exists(os.path.join(killed, "probe_stop.json")) and f"\nTime = {at}\n" in text,
                    900)
    r2 = subprocess.run([PY, os.path.join(ROOT, "openfoam-cases/airflow.py"), "--mesh", mesh, "--case", killed] + args,
                        capture_output=True, text=True)
    conv = read_json(os.path.join(killed, "convergence.json")) if os.path.exists(
        os.path.join(killed, "convergence.json")) else {}
    ok = hit and r2.returncode == 0 and conv.get("restarted_from") is not None and \
        conv.get("iterations") == ref["iterations"]
    case(f"kill   CFD killed after the stop was asked (iteration {at}), rerun stops at the same iteration", ok,
         f"killed={hit}, rerun exit {r2.returncode}: restarted from {conv.get('restarted_from')}, iterations "
         f"{conv.get('iterations')} against {ref['iterations']}; {r2.stderr.strip()[-300:]}")
    if not ok:
        return
    from drycoat import caserunner
    ta, tb = caserunner.written_times(straight), caserunner.written_times(killed)
    case("kill   CFD resumed run leaves the same written times (the last two)", ta == tb and len(ta) <= 3,
         f"{ta} against {tb}")
    diff = same_fields(straight, killed, str(ref["iterations"]))
    case("kill   CFD probe-stopped fields after the resumed run equal the uninterrupted run's, bit for bit", not diff,
         f"differ: {diff}")
    # a stop request that reaches the solver late: here never (the monitor's first poll after
    # the run has ended), so the solver runs on to max_iter; the run must still end at the
    # uninterrupted run's stop iteration with its fields (done again from the last time before it)
    late = os.path.join(work, "stop-late")
    r3 = subprocess.run([PY, os.path.join(ROOT, "openfoam-cases/airflow.py"), "--mesh", mesh, "--case", late]
                        + [a.replace("max_iter=1500", "max_iter=800") for a in args], capture_output=True, text=True,
                        env=dict(os.environ, DRYCOAT_STOP_POLL_S="1e6"))
    lconv = read_json(os.path.join(late, "convergence.json")) if os.path.exists(
        os.path.join(late, "convergence.json")) else {}
    redone = "was not written" in r3.stdout
    ok = r3.returncode == 0 and redone and lconv.get("iterations") == ref["iterations"] and \
        not same_fields(straight, late, str(ref["iterations"]))
    case("kill   CFD stop request never seen while the solver ran: ends at the same iteration, same fields", ok,
         f"exit {r3.returncode}, redone {redone}, iterations {lconv.get('iterations')} against {ref['iterations']}, "
         f"times {caserunner.written_times(late)}: {r3.stderr.strip()[-300:]}")
    keys = ("status", "probes_settled_at", "probe_speeds", "final_residuals")
    case("kill   CFD verdict of the resumed run equals the uninterrupted run's",
         all(conv.get(k) == ref.get(k) for k in keys),
         "; ".join(f"{k} {ref.get(k)} / {conv.get(k)}" for k in keys if conv.get(k) != ref.get(k)))


def kill_sector(work):
    # one cycle dumped every 100 steps: the resumed run must equal the uninterrupted one in every
    # frame, from the first after the restart (fix restart/exact; without it they parted at
    # once: 3.2 mm/s at the first step, 2.6 d at the end of a long run). Both runs write restart
    # files at the same steps: LAMMPS rebuilds the neighbour lists on every restart step
    # (Neighbor::decide, restart_requested), which changes the force summation order, so runs
    # with other restart intervals part at round-off.
    every = 2000
    args = ["sector", "n_scale=0.1", "f=4", "cycles=1", "settle=0.05", "steps_per_contact=10", "dumps_per_cycle=577",
            f"restart_every={every}"]
    runs = os.path.join(work, "runs")
    r = allrun(args + ["name=straight"], runs, timeout=900)
    if r.returncode != 0:
        case("kill   sector uninterrupted run", False, r.stderr[-300:])
        return
    dump_every = read_json(os.path.join(runs, "straight", "dem", "sector.json"))["dump_every"]
    if every % dump_every:
        case("kill   sector restarts on dump frames", False, f"dump_every {dump_every} does not divide {every}: "
             f"the sector's time step changed; choose dumps_per_cycle again")
        return
    proc = subprocess.Popen([ALLRUN, *args, "name=killed", "--runs", runs], stdout=subprocess.DEVNULL,
                            stderr=subprocess.DEVNULL, start_new_session=True)
    log = os.path.join(runs, "killed", "dem", "log.liggghts.oscillate")
    dem = os.path.join(runs, "killed", "dem")

    def mid_oscillation(text):         # a restart file written and the run well past it
        steps = [int(ln.split()[0]) for ln in text.splitlines() if ln.strip() and ln.split()[0].isdigit()]
        restarts = [f for f in os.listdir(dem) if f.startswith("restart.oscillate.")]
        return restarts and steps and steps[-1] > 3 * every
    hit = kill_when(proc, log, mid_oscillation, 600)
    time.sleep(0)
    t0 = time.time()
    r2 = allrun(args + ["name=killed"], runs, timeout=900)
    rec = read_json(os.path.join(runs, "killed", "dem", "sector.json")) if r2.returncode == 0 else {}
    ok = hit and r2.returncode == 0 and rec.get("restarted_from_step") is not None
    case("kill   sector DEM killed in the oscillation, rerun continues from its restart file", ok,
         f"killed={hit}, rerun exit {r2.returncode} in {time.time() - t0:.0f} s: {r2.stderr.strip()[-300:]}; "
         f"restarted from {rec.get('restarted_from_step')}")
    if ok:
        compare_resumed_sector(runs, rec["restarted_from_step"])


def kill_chamber(work):
    """The reduced chamber (rotor frame, exact walls: fix wall/analytic, contact/events,
    exit/zone re-entries) killed with a restart file written and resumed: the particle dump,
    both contact dumps and the report equal the uninterrupted run's, bit for bit."""
    every = 8062 * 4                   # 4 dump / contact-sample intervals (nsteps // 20 = 8062)
    args = ["chamber-dem", "particles=light", "n=200", "t_end=0.02", "dumps=100", "contact_samples=100",
            f"restart_every={every}"]
    runs = os.path.join(work, "runs")
    r = allrun(args + ["name=straight"], runs, timeout=900)
    if r.returncode != 0:
        case("kill   chamber uninterrupted run", False, r.stderr[-300:])
        return
    rec = read_json(os.path.join(runs, "straight", "dem", "chamber.json"))
    if every % rec["dump_every"]:
        case("kill   chamber restarts on dump frames", False, f"dump_every {rec['dump_every']} does not divide {every}")
        return
    proc = subprocess.Popen([ALLRUN, *args, "name=killed", "--runs", runs], stdout=subprocess.DEVNULL,
                            stderr=subprocess.DEVNULL, start_new_session=True)
    dem = os.path.join(runs, "killed", "dem")

    def past_a_restart(text):
        steps = [int(ln.split()[0]) for ln in text.splitlines() if ln.strip() and ln.split()[0].isdigit()]
        restarts = [f for f in os.listdir(dem) if f.startswith("restart.run.")]
        return restarts and steps and steps[-1] > 2 * every
    hit = kill_when(proc, os.path.join(dem, "log.liggghts.run"), past_a_restart, 600)
    r2 = allrun(args + ["name=killed"], runs, timeout=900)
    rec2 = read_json(os.path.join(dem, "chamber.json")) if r2.returncode == 0 else {}
    step = rec2.get("restarted_from_step")
    case("kill   chamber DEM killed mid-run, rerun continues from its restart file",
         hit and r2.returncode == 0 and step is not None,
         f"killed={hit}, rerun exit {r2.returncode}: {r2.stderr.strip()[-300:]}; restarted from {step}")
    if not (hit and step is not None):
        return
    differ = []
    for f in ("dump.chamber", "dump.contacts_pp", "dump.contacts_pw"):
        a = read_bytes(os.path.join(runs, "straight", "dem", f))
        b = read_bytes(os.path.join(dem, f))
        if a != b:
            differ.append(f)
    case(f"kill   chamber particle and contact dumps of the resumed run (from step {step}) equal the "
         f"uninterrupted run's, bit for bit", not differ, f"differ: {differ}")
    ra = read_json(os.path.join(runs, "straight", "report", "summary.json"))
    rb = read_json(os.path.join(runs, "killed", "report", "summary.json"))
    keys = sorted(k for k, v in ra.items() if isinstance(v, (int, float)) and not k.endswith("_s"))
    bad = [k for k in keys if ra[k] != rb.get(k)]
    case(f"kill   chamber report of the resumed run ({len(keys)} figures) equals the uninterrupted run's",
         keys and not bad, "; ".join(f"{k} {ra[k]} / {rb.get(k)}" for k in bad[:4]))


def compare_resumed_sector(runs, restart_step):
    """The resumed run against the uninterrupted one, frame by frame: the same bytes, before
    the restart step (the dump was truncated to the restart, nothing rewritten) and after it
    (fix restart/exact puts back the forces of the restart step, which LIGGGHTS' setup
    computes again from the full-step velocities; coupling/liggghts/fix_restart_exact.md),
    and the same records (asymmetry, swing)."""
    from drycoat.liggghts_dump import read_dump
    a = read_dump(os.path.join(runs, "straight", "dem", "dump.sector"))
    b = read_dump(os.path.join(runs, "killed", "dem", "dump.sector"))
    steps = len(a) == len(b) and all(fa[0] == fb[0] for fa, fb in zip(a, b))
    differ = [fa[0] for fa, fb in zip(a, b) if not all(np.array_equal(fa[1][c], fb[1][c]) for c in fa[1])]
    before = [fa[0] for fa in a if fa[0] <= restart_step]
    after = [fa[0] for fa in a if fa[0] > restart_step]
    case("kill   sector frames before and after the restart step equal the uninterrupted run's, bit for bit",
         steps and before and after and not differ,
         f"{len(a)} / {len(b)} frames ({len(before)} up to step {restart_step}, {len(after)} after), "
         f"first differing frame: step {differ[0] if differ else None}")
    ra = read_json(os.path.join(runs, "straight", "report", "summary.json"))
    rb = read_json(os.path.join(runs, "killed", "report", "summary.json"))
    keys = sorted(k for k, v in ra.items() if isinstance(v, (int, float)) and not k.endswith("_s"))
    differ = [k for k in keys if ra[k] != rb.get(k)]
    case(f"kill   sector diagnostics of the resumed run ({len(keys)} figures: heap asymmetry, swing, ...) equal the "
         f"uninterrupted run's", keys and not differ,
         "; ".join(f"{k} {ra[k]} / {rb.get(k)}" for k in differ[:4]))


# ----------------------------------------------------------------------------------
def corrupt(work):
    runs = os.path.join(work, "runs")
    args = ["sector", "n_scale=0.02", "f=8", "cycles=1", "settle=0.01", "steps_per_contact=5", "dumps_per_cycle=8"]
    r = allrun(args + ["name=c"], runs, timeout=600)
    if r.returncode != 0:
        case("corrupt  base run", False, r.stderr[-300:])
        return
    dem = os.path.join(runs, "c", "dem")
    dump = os.path.join(dem, "dump.sector")
    text = read_text(dump)
    with open(dump, "w") as f:
        f.write(text[:len(text) // 2])
    r = subprocess.run([PY, os.path.join(ROOT, "postprocess/sector_diagnostics.py"), dem, "--out",
                        os.path.join(work, "rep")], capture_output=True, text=True)
    ok = r.returncode == 3 and "dump.sector" in r.stderr and "Traceback" not in r.stderr and \
        len(r.stderr.strip().splitlines()) == 1
    case("corrupt  truncated dump -> one line naming the file", ok, r.stderr.strip()[-300:])
    os.remove(os.path.join(dem, "sector.json"))
    r = subprocess.run([PY, os.path.join(ROOT, "postprocess/sector_diagnostics.py"), dem], capture_output=True,
                       text=True)
    ok = r.returncode == 3 and "sector.json" in r.stderr and "Traceback" not in r.stderr
    case("corrupt  missing sector.json -> one line naming the file", ok, r.stderr.strip()[-300:])
    # the chamber stage handed a case that never finished
    fake = os.path.join(work, "fakecase")
    os.makedirs(fake)
    r = subprocess.run([PY, os.path.join(ROOT, "dem/chamber.py"), "--mesh", work, "--case", fake, "--out",
                        os.path.join(work, "dem")], capture_output=True, text=True)
    ok = r.returncode == 2 and "convergence.json" in r.stderr and "Traceback" not in r.stderr
    case("corrupt  air field without convergence.json -> one line naming it", ok, r.stderr.strip()[-300:])
    write_json_atomic(os.path.join(fake, "convergence.json"), {"status": "converged"}, indent=None)
    write_text_atomic(os.path.join(work, "geometry.json"), "{not json")
    r = subprocess.run([PY, os.path.join(ROOT, "dem/chamber.py"), "--mesh", work, "--case", fake, "--out",
                        os.path.join(work, "dem")], capture_output=True, text=True)
    ok = r.returncode == 2 and "geometry.json" in r.stderr and "Traceback" not in r.stderr
    case("corrupt  garbled geometry.json -> one line naming it", ok, r.stderr.strip()[-300:])
    # a garbled run record: the stage is redone, not trusted
    rec = os.path.join(runs, "c", "records", "diagnostics.json")
    write_text_atomic(rec, "{garbage")
    r = allrun(args + ["name=c"], runs, timeout=600)
    ok = r.returncode == 0 and "diagnostics  running (first run)" in r.stdout
    case("corrupt  garbled stage record -> the stage is redone", ok, r.stdout[-300:] + r.stderr[-300:])


FULL_DISK_MB = 3          # the tmpfs of the full-disk case (#20 defect 1: dump.sector needs ~3.3 MB)
FULL_DISK_ARGS = ["sector", "cycles=1", "n_scale=0.05"]


def records_hold(run):
    """None, or the first stage recorded as done whose outputs are cut short or gone."""
    from drycoat import outputs
    from drycoat.records import check_record, record_out
    rec_dir = os.path.join(run, "records")
    for fn in sorted(os.listdir(rec_dir)) if os.path.isdir(rec_dir) else []:
        if fn.endswith(".json") and not fn.endswith(".started.json"):
            try:
                rec = read_json(os.path.join(rec_dir, fn))
            except ValueError as e:
                return f"records/{fn}: {e}"
            out = record_out(run, rec)          # relative to the run folder
            if out is None:
                return f"records/{fn} names {rec.get('out')}, outside the run folder"
            why = check_record(run, rec["stage"], out) or outputs.check_outputs(out)
            if why:
                return f"stage {rec['stage']} recorded as done: {why}"
    return None


def one_line_naming_a_file(r, runs):
    """The failure as the user sees it: exit non-zero, no traceback, one line on stderr that
    names a file in the runs folder and the free space."""
    err = r.stderr.strip()
    return r.returncode != 0 and "Traceback" not in r.stdout + r.stderr and len(err.splitlines()) == 1 and \
        runs + os.sep in err and "MB free" in err


def full_disk(work):
    if os.geteuid() != 0:
        print("  skipped  disk (not root: cannot mount a tmpfs)", flush=True)
        return
    runs = os.path.join(work, "tmpfs")
    os.makedirs(runs)
    m = subprocess.run(["mount", "-t", "tmpfs", "-o", f"size={FULL_DISK_MB}m", "tmpfs", runs], capture_output=True,
                       text=True)
    if m.returncode != 0:
        case("disk   mount a tmpfs", False, m.stderr.strip())
        return
    env = dict(os.environ, DRYCOAT_RUNS=runs)
    try:
        def run():
            return subprocess.run([ALLRUN, *FULL_DISK_ARGS], capture_output=True, text=True, timeout=900, env=env)
        r = run()
        folder = os.path.join(runs, "sector-cycles1-n_scale0.05")
        case(f"disk   sector on a {FULL_DISK_MB} MB disk: exit non-zero, one line naming the file and the free space",
             one_line_naming_a_file(r, runs), f"exit {r.returncode}: {r.stderr.strip()[-400:]}")
        why = records_hold(folder)
        case("disk   ... no stage recorded as done with outputs cut short", why is None, why)
        subprocess.run(["mount", "-o", "remount,size=256m", runs], check=True)
        r = run()
        ok = r.returncode == 0 and "dem          running" in r.stdout and records_hold(folder) is None
        case("disk   ... after the disk is enlarged the same command redoes the stage and finishes", ok,
             f"exit {r.returncode}: {r.stdout.strip()[-300:]} {r.stderr.strip()[-300:]}")
        if not ok:
            return
        # the report stage (Python's JSON, CSV and PNG writes) on a disk with 0.2 MB left
        shutil.rmtree(os.path.join(folder, "report"))
        subprocess.run(["mount", "-o", f"remount,size={FULL_DISK_MB + 3}m", runs], check=True)
        fill = os.path.join(runs, "filler")
        free = shutil.disk_usage(runs).free - 200_000
        with open(fill, "wb") as f:
            f.write(b"\0" * max(0, free))
        r = run()
        ok = one_line_naming_a_file(r, runs) and "dem          up to date" in r.stdout and \
            not os.path.exists(os.path.join(folder, "records", "diagnostics.json"))
        case("disk   report stage on a full disk: one line naming the file and the free space, not recorded", ok,
             f"exit {r.returncode}: {r.stdout.strip()[-300:]} {r.stderr.strip()[-400:]}")
        os.remove(fill)
        r = run()
        ok = r.returncode == 0 and "diagnostics  running" in r.stdout and records_hold(folder) is None
        case("disk   ... after space is freed the rerun redoes it and finishes", ok,
             f"exit {r.returncode}: {r.stdout.strip()[-300:]} {r.stderr.strip()[-300:]}")
    finally:
        subprocess.run(["umount", runs], capture_output=True)
        if os.path.ismount(runs):
            subprocess.run(["umount", "-l", runs], capture_output=True)


AIR_DISK_MB = 16      # the tmpfs of the air run's full disk: the mesh fits, the solver's first writes do not
AIR_DISK_ARGS = ["air", "mesh=coarse", "tol_p=0.1", "tol_U=0.1", "probe_tol=0.5", "max_iter=200", "write_every=10"]


def full_disk_air(work):
    """The air scene (mesh, simpleFoam on 2 ranks, pitot report) on a disk too small for it:
    it fails with one line naming the file and the free space, records nothing with outputs
    cut short; on a larger disk the same command finishes, with the uninterrupted run's
    report (a rerun after a failed start used to lose the pitot report: an empty
    fieldMinMax.dat of the failed run made OpenFOAM write fieldMinMax_0.dat beside it)."""
    if os.geteuid() != 0:
        print("  skipped  disk air (not root: cannot mount a tmpfs)", flush=True)
        return
    runs = os.path.join(work, "tmpfs-air")
    os.makedirs(runs)
    ref = allrun(AIR_DISK_ARGS + ["name=straight"], os.path.join(work, "runs"), timeout=900)
    if ref.returncode != 0:
        case("disk   air uninterrupted reference", False, ref.stderr[-300:])
        return
    m = subprocess.run(["mount", "-t", "tmpfs", "-o", f"size={AIR_DISK_MB}m", "tmpfs", runs], capture_output=True,
                       text=True)
    if m.returncode != 0:
        case("disk   mount a tmpfs", False, m.stderr.strip())
        return
    try:
        r = allrun(AIR_DISK_ARGS + ["name=full"], runs, timeout=900)
        folder = os.path.join(runs, "full")
        case(f"disk   air on a {AIR_DISK_MB} MB disk: exit non-zero, one line naming the file and the free space",
             one_line_naming_a_file(r, runs), f"exit {r.returncode}: {r.stderr.strip()[-400:]}")
        why = records_hold(folder)
        case("disk   ... no air stage recorded as done with outputs cut short", why is None, why)
        subprocess.run(["mount", "-o", "remount,size=256m", runs], check=True)
        r = allrun(AIR_DISK_ARGS + ["name=full"], runs, timeout=900)
        a = read_json(os.path.join(work, "runs", "straight", "report", "pitot.json")) if ref.returncode == 0 else {}
        b = read_json(os.path.join(folder, "report", "pitot.json")) if r.returncode == 0 else {}

        def figures(d):       # the report's numbers (not its timings)
            return [(c.get("iterations"), c.get("pipe_bulk_velocity"), c.get("speed_percentiles"),
                     [row["computed"] for row in c.get("rows", [])]) for c in d.get("cases", [])]
        ok = r.returncode == 0 and records_hold(folder) is None and a and figures(a) == figures(b)
        case("disk   ... after the disk is enlarged the same command finishes, its pitot report the uninterrupted "
             "run's", ok, f"exit {r.returncode}: {r.stdout.strip()[-300:]} {r.stderr.strip()[-300:]}")
    finally:
        subprocess.run(["umount", runs], capture_output=True)
        if os.path.ismount(runs):
            subprocess.run(["umount", "-l", runs], capture_output=True)


def lock(work):
    runs = os.path.join(work, "runs")
    args = ["sector", "n_scale=0.3", "f=2", "cycles=2", "settle=0.05"]
    proc = subprocess.Popen([ALLRUN, *args, "name=busy", "--runs", runs], stdout=subprocess.PIPE,
                            stderr=subprocess.STDOUT, text=True, start_new_session=True)
    try:
        for line in proc.stdout:
            if "running" in line:
                break
        r = allrun(args + ["name=busy"], runs)
        ok = r.returncode == 2 and "in use by pid" in r.stderr and f"pid {proc.pid}" in r.stderr
        case("lock   a second ./Allrun on a folder in use is refused, naming the holder", ok, r.stderr[-300:])
        r = allrun(args + ["name=busy", "--force"], runs)
        ok = r.returncode == 2 and "in use by pid" in r.stderr
        case("lock   ... also with --force", ok, r.stderr[-300:])
        os.kill(proc.pid, signal.SIGKILL)      # Allrun alone: its stage goes on running
        proc.wait()
        r = allrun(args + ["name=busy"], runs)
        ok = r.returncode == 2 and "in use by pid" in r.stderr
        case("lock   ... also when only Allrun was killed and its stage still runs", ok, r.stderr[-300:])
    finally:
        try:
            os.killpg(proc.pid, signal.SIGKILL)       # the stage too
        except ProcessLookupError:
            pass
        proc.wait()
    r = allrun(args[:1] + ["n_scale=0.02", "f=8", "cycles=1", "settle=0.01", "steps_per_contact=5",
                           "name=busy", "--force"], runs, timeout=600)
    case("lock   released when the holder is killed (kill -9): the folder can be used again", r.returncode == 0,
         r.stderr[-300:])


MOVE_ARGS = ["sector", "n_scale=0.01", "f=10", "cycles=1", "settle=0.005", "steps_per_contact=5", "dumps_per_cycle=4"]
# long enough to be killed in its oscillation after a restart file (about 7 s of DEM here)
MOVE_KILL_ARGS = ["sector", "n_scale=0.02", "f=8", "cycles=2", "settle=0.01", "steps_per_contact=5",
                  "dumps_per_cycle=8", "restart_every=500"]


def stage_lines(out):
    """{stage: its state} from ./Allrun's stage lines ("  dem          up to date (log.dem)")."""
    return {ln.split()[0]: " ".join(ln.split()[1:]) for ln in out.splitlines() if ln.startswith("  ") and
            len(ln.split()) > 1 and not ln.split()[0].endswith(":")}


def fake_air_run(run):
    """A finished air run folder as ./Allrun air records it (mesh and cfd records, a converged
    cfd/), its files stand-ins: what full-chamber air=RUN checks before it runs anything."""
    from drycoat.aircache import air_identity
    from drycoat.engine import Stage
    from drycoat.records import write_record
    from drycoat.scenes import find
    p = find("full-chamber").defaults()
    mesh, cfd = os.path.join(run, "mesh"), os.path.join(run, "cfd")
    for d in (mesh, cfd):
        os.makedirs(d)
    write_text_atomic(os.path.join(mesh, "hybridizer.msh"), "a mesh\n")
    write_text_atomic(os.path.join(cfd, "U"), "a field\n")
    write_json_atomic(os.path.join(cfd, "convergence.json"), {"status": "converged"}, indent=None)
    mrec = write_record(run, Stage("mesh", "mesh", None, kind="mesh", identity={}), mesh, ["mesh"], {}, 1.0)
    write_record(run, Stage("cfd", "cfd", None, deps=["mesh"], kind="cfd", identity=air_identity(p)), cfd, ["cfd"],
                 {"mesh": mrec["digest"]}, 1.0)


def moved(work):
    runs, other = os.path.join(work, "runs"), os.path.join(work, "other")
    os.makedirs(other)
    r = allrun(MOVE_ARGS + ["name=orig"], runs, timeout=600)
    if r.returncode != 0:
        case("move   base run", False, r.stderr[-300:])
        return
    subprocess.run(["cp", "-a", os.path.join(runs, "orig"), os.path.join(runs, "copy")], check=True)
    subprocess.run(["cp", "-r", os.path.join(runs, "orig"), os.path.join(other, "orig")], check=True)
    shutil.move(os.path.join(runs, "orig"), os.path.join(runs, "moved"))
    for where, how, name in ((runs, "cp -a in its runs folder", "copy"), (other, "cp -r to another runs folder",
                                                                           "orig"), (runs, "mv", "moved")):
        t0 = time.time()
        r = allrun(MOVE_ARGS + [f"name={name}"], where)
        states = stage_lines(r.stdout)
        ok = r.returncode == 0 and sorted(states) == ["dem", "diagnostics", "view"] and \
            all(v.startswith("up to date") for v in states.values())
        case(f"move   sector run folder, {how}: every stage up to date", ok,
             f"exit {r.returncode} in {time.time() - t0:.1f} s: {states} {r.stderr.strip()[-300:]}")
    # killed in its DEM stage, then copied: the copy continues
    proc = subprocess.Popen([ALLRUN, *MOVE_KILL_ARGS, "name=killed", "--runs", runs], stdout=subprocess.DEVNULL,
                            stderr=subprocess.DEVNULL, start_new_session=True)
    dem = os.path.join(runs, "killed", "dem")

    def mid_oscillation(text):
        steps = [int(ln.split()[0]) for ln in text.splitlines() if ln.strip() and ln.split()[0].isdigit()]
        return steps and steps[-1] > 2000 and any(f.startswith("restart.oscillate.") for f in os.listdir(dem))
    hit = kill_when(proc, os.path.join(dem, "log.liggghts.oscillate"), mid_oscillation, 300)
    # the LIGGGHTS rank outlives the killed group (its own process group) and goes on writing
    # restart files there until a rerun in that folder stops it: stopped first, as that rerun
    # would, so that what is copied is the killed run's folder
    from drycoat.liggghts_run import stop_orphans
    with contextlib.redirect_stdout(io.StringIO()):
        stop_orphans(dem)
    before = sorted(os.listdir(dem))
    subprocess.run(["cp", "-a", os.path.join(runs, "killed"), os.path.join(other, "killed")], check=True)
    r = allrun(MOVE_KILL_ARGS + ["name=killed"], other, timeout=600)
    rec = read_json(os.path.join(other, "killed", "dem", "sector.json")) if r.returncode == 0 else {}
    after = sorted(os.listdir(dem))
    untouched = after == before
    ok = hit and r.returncode == 0 and "dem          running (continuing an interrupted run)" in r.stdout \
        and rec.get("restarted_from_step") is not None and untouched
    case("move   sector run killed in its DEM stage, copied to another runs folder: the copy continues from its "
         "restart file, the original untouched", ok,
         f"killed={hit}, exit {r.returncode}, restarted from {rec.get('restarted_from_step')}, the original's dem/ "
         f"{'untouched' if untouched else f'changed: {sorted(set(before) ^ set(after))}'}: "
         f"{r.stdout.strip()[-300:]} {r.stderr.strip()[-300:]}")
    # an air field's copy is its own: with its cfd/ deleted it is refused
    fake_air_run(os.path.join(runs, "air-orig"))
    subprocess.run(["cp", "-a", os.path.join(runs, "air-orig"), os.path.join(runs, "air-copy")], check=True)
    r = allrun(["full-chamber", "air=air-copy", "--dry-run"], runs)
    ok = r.returncode == 0 and f"reused from {os.path.join(runs, 'air-copy', 'cfd')}" in r.stdout
    case("move   full-chamber air=COPY (an air run copied): COPY's field is the one reused", ok,
         f"exit {r.returncode}: {r.stdout.strip()[-300:]} {r.stderr.strip()[-300:]}")
    shutil.rmtree(os.path.join(runs, "air-copy", "cfd"))
    listed = sorted(os.listdir(runs))
    t0 = time.time()
    r = allrun(["full-chamber", "air=air-copy", "name=on-copy", "--dry-run"], runs)     # a refusal: never for real
    err = r.stderr.strip()
    ok = r.returncode == 2 and len(err.splitlines()) == 1 and "Traceback" not in err and \
        os.path.join(runs, "air-copy") in err and "cfd/ is missing" in err and sorted(os.listdir(runs)) == listed
    case("move   ... its cfd/ deleted: refused in one line naming it", ok,
         f"exit {r.returncode} in {time.time() - t0:.1f} s: {err[-300:]}")


def main(argv=None):
    ap = argparse.ArgumentParser(description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter)
    ap.add_argument("--only", default="input,kill,corrupt,disk,lock,move")
    ap.add_argument("--keep", help="work folder to keep (default: a temporary one)")
    a = ap.parse_args(argv)
    work = a.keep or tempfile.mkdtemp(prefix="drycoat-faults-")
    os.makedirs(work, exist_ok=True)
    groups = a.only.split(",")
    t0 = time.time()
    try:
        if "input" in groups:
            print("bad input:", flush=True)
            bad_input()
        if "corrupt" in groups:
            print("corrupted outputs:", flush=True)
            corrupt(os.path.join(work, "corrupt"))
        if "disk" in groups:
            print("a full disk:", flush=True)
            full_disk(os.path.join(work, "disk"))
            full_disk_air(os.path.join(work, "disk"))
        if "lock" in groups:
            print("two runs on one folder:", flush=True)
            lock(os.path.join(work, "lock"))
        if "move" in groups:
            print("run folders moved and copied:", flush=True)
            moved(os.path.join(work, "move"))
        if "kill" in groups:
            print("kill -9 and resume:", flush=True)
            kill_cfd(os.path.join(work, "cfd"))
            kill_cfd_stop(os.path.join(work, "cfd"))
            kill_sector(os.path.join(work, "sector"))
            kill_chamber(os.path.join(work, "chamber"))
    finally:
        if not a.keep:
            shutil.rmtree(work, ignore_errors=True)
    bad = [r for r in results if not r[1]]
    print(f"faults: {len(results)} cases tried, {len(results) - len(bad)} survived, {len(bad)} failed "
          f"({time.time() - t0:.0f} s)")
    return 1 if bad else 0


if __name__ == "__main__":
    sys.exit(main())
