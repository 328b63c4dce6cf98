#!/usr/bin/python3
"""Particle-steps per second of the unary sector bed (1399 discs) on one core, for the
settling phase (container still) and the oscillation (moving mesh walls), from
LIGGGHTS' loop times of one run. Goal: >= 10 M particle-steps/s.

Usage: bench_sector.py [cycles=1] [settle=0.05] [bed=unary ...]"""
import json
import os
import subprocess
import sys
import tempfile

ROOT = os.path.abspath(os.path.join(os.path.dirname(__file__), "..", ".."))


def main():
    args = sys.argv[1:] or ["cycles=1", "settle=0.05"]
    with tempfile.TemporaryDirectory() as d:
        subprocess.run(["/usr/bin/python3", os.path.join(ROOT, "dem/sector.py"), "--out", d, "f=2.6",
                        "dumps_per_cycle=4"] + args, check=True)
        rec = json.load(open(os.path.join(d, "sector.json")))
    n = rec["n_particles"]
    (t_settle, t_osc) = rec["loop_s"][:2]
    print(f"{rec['params']['bed']} bed, {n} discs, dt = {rec['dt']:.3g} s")
    print(f"  settling (static walls):   {n * rec['n_settle'] / t_settle / 1e6:6.2f} M particle-steps/s")
    print(f"  oscillating (moving mesh): {n * rec['n_osc'] / t_osc / 1e6:6.2f} M particle-steps/s  (goal >= 10)")


if __name__ == "__main__":
    main()
