#!/usr/bin/python3
"""Two identical DEM runs side by side against one alone (#20 defect 7): the rate of each
side-by-side run over the lone run's, particle-steps per second from LIGGGHTS' loop time
(the sector stage's record). LIGGGHTS runs unbound unless DRYCOAT_CORE is set, so on a
machine with two idle cores each of two runs should keep near the lone rate (ratio near 1).
old=yes also runs the pair the way every run was bound before, both on core 0
(DRYCOAT_CORE=0 for both), where they share one core (ratio near 0.5).

Usage: bench_parallel_dem.py [old=yes] [sector key=value ...]
  default sector run: n_scale=0.1 f=4 cycles=1 settle=0.05 steps_per_contact=10 dumps_per_cycle=8
Run it on an otherwise idle machine with at least two cores (it prints the load average)."""
import os
import subprocess
import sys
import tempfile
import time

ROOT = os.path.abspath(os.path.join(os.path.dirname(__file__), "..", ".."))
# the stage script it runs imports the drycoat package
sys.path.insert(0, os.path.join(ROOT, "coupling", "python"))
import drycoat  # noqa: E402
from drycoat.fileio import read_json  # noqa: E402
os.environ["PYTHONPATH"] = drycoat.pythonpath()

DEFAULT = ["n_scale=0.1", "f=4", "cycles=1", "settle=0.05", "steps_per_contact=10", "dumps_per_cycle=8"]


def start(out, args, core=None):
    env = {k: v for k, v in os.environ.items() if k != "DRYCOAT_CORE"}
    if core is not None:
        env["DRYCOAT_CORE"] = str(core)
    return subprocess.Popen(["/usr/bin/python3", os.path.join(ROOT, "dem/sector.py"), "--out", out, "--force"] + args,
                            stdout=subprocess.DEVNULL, stderr=subprocess.PIPE, text=True, env=env)


def runs(n, args, core=None):
    """n identical runs started together; their records (sector.json)."""
    with tempfile.TemporaryDirectory() as d:
        outs = [os.path.join(d, f"run{k}") for k in range(n)]
        procs = [start(out, args, core) for out in outs]
        for out, proc in zip(outs, procs):
            _, err = proc.communicate()
            if proc.returncode != 0:
                raise SystemExit(f"bench_parallel_dem: the run in {out} failed (exit {proc.returncode}): "
                                 f"{err.strip()[-300:]}")
        return [read_json(os.path.join(out, "sector.json")) for out in outs]


def main():
    words = sys.argv[1:]
    old = "old=yes" in words
    args = [w for w in words if not w.startswith("old=")] or DEFAULT
    if (os.cpu_count() or 1) < 2:
        print("bench_parallel_dem: needs at least two cores")
        return 1
    print(f"{os.cpu_count()} cores; load average before: {os.getloadavg()[0]:.2f}; sector {' '.join(args)}")
    t0 = time.time()
    alone = runs(1, args)[0]
    rate = alone["particle_steps_per_s"]
    print(f"  {alone['n_particles']} discs, {alone['n_settle']} + {alone['n_osc']} steps, one rank per run")
    print(f"  alone (unbound):                     {rate / 1e6:6.2f} M particle-steps/s")
    cases = [("side by side (unbound):", None)] + ([("side by side, both on core 0 (before):", 0)] if old else [])
    for label, core in cases:
        pair = [r["particle_steps_per_s"] for r in runs(2, args, core)]
        print(f"  {label:36s} {pair[0] / 1e6:6.2f}, {pair[1] / 1e6:6.2f} M/s; per run / alone: "
              f"{pair[0] / rate:.2f}, {pair[1] / rate:.2f} (mean {sum(pair) / 2 / rate:.2f})")
    print(f"  ({time.time() - t0:.0f} s; load average after: {os.getloadavg()[0]:.2f})")
    return 0


if __name__ == "__main__":
    sys.exit(main())
