#!/usr/bin/python3
"""Particle-steps per second of the sector bed on one core: the settling phase (container
still) and the oscillation, in the lab frame (walls turned by move/mesh riggle) and in
the container frame (static walls, fix frame/rotating) with mesh walls and with exact walls
(walls=analytic, fix wall/analytic), the same bed, steps and start, run one after the other
in this invocation; prints each and the ratios. Goal (issue 21, oscillating, container frame):
>= 10 M particle-steps/s per core.

Usage: bench_sector.py [cycles=1] [settle=0.05] [bed=unary ...]"""
import os
import subprocess
import sys
import tempfile

ROOT = os.path.abspath(os.path.join(os.path.dirname(__file__), "..", ".."))
# the stage scripts it runs import the drycoat package
sys.path.insert(0, os.path.join(ROOT, "coupling", "python"))
import drycoat  # noqa: E402
from drycoat.fileio import read_json  # noqa: E402
os.environ["PYTHONPATH"] = drycoat.pythonpath()


def run(frame, walls, args):
    with tempfile.TemporaryDirectory() as d:
        subprocess.run(["/usr/bin/python3", os.path.join(ROOT, "dem/sector.py"), "--out", d, "f=2.6",
                        "dumps_per_cycle=4", f"frame={frame}", f"walls={walls}"] + args, check=True,
                       stdout=subprocess.DEVNULL)
        return read_json(os.path.join(d, "sector.json"))


def main():
    args = sys.argv[1:] or ["cycles=1", "settle=0.05"]
    rates = {}
    for frame, walls in (("lab", "mesh"), ("container", "mesh"), ("container", "analytic")):
        rec = run(frame, walls, args)
        n = rec["n_particles"]
        t_settle, t_osc = rec["loop_s"][:2]
        rates[f"{frame} {walls}"] = (n * rec["n_settle"] / t_settle, n * rec["n_osc"] / t_osc)
    print(f"{rec['params']['bed']} bed, {n} discs, dt = {rec['dt']:.3g} s, {rec['n_settle']} settling + "
          f"{rec['n_osc']} oscillating steps, one core")
    for frame, (s, o) in rates.items():
        print(f"  {frame:18s}: settling {s / 1e6:6.2f} M, oscillating {o / 1e6:6.2f} M particle-steps/s")
    osc = {k: v[1] for k, v in rates.items()}
    print(f"  oscillating, container mesh / lab mesh: {osc['container mesh'] / osc['lab mesh']:.2f}; container "
          f"analytic / container mesh: {osc['container analytic'] / osc['container mesh']:.2f}  (goal: container "
          "analytic >= 10 M/s per core)")


if __name__ == "__main__":
    main()
