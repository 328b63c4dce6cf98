#!/usr/bin/python3
"""Share of fix air/drag in a LIGGGHTS step: the chamber scene (dem/in.chamber_air) with
N particles, run with and without the fix in one invocation of this script; prints the
loop times and their ratio (goal: drag share <= 5 %).

Usage: bench_drag_share.py CASE_DIR MESH_DIR [n=1500] [steps=2000]"""
import os
import re
import sys
import tempfile

sys.path.insert(0, os.path.join(os.path.dirname(os.path.abspath(__file__)), "..", "python"))
from common import ROOT, liggghts  # noqa: E402


def loop_time(case, mesh, n, steps, drag):
    import chamber
    with tempfile.TemporaryDirectory() as tmp:
        chamber.write_start_positions(os.path.join(tmp, "atoms.in"), n, 75e-6, seed=1)
        r = liggghts(os.path.join(ROOT, "dem/in.chamber_air"),
                     {"case": case, "rotor_stl": os.path.join(mesh, "rotor.stl"),
                      "chamber_stl": os.path.join(mesh, "chamber.stl"), "rpm": 5000, "atoms": "atoms.in",
                      "d": 75e-6, "rho": 2500, "dt": 2e-6, "nsteps": steps, "dump": os.path.join(tmp, "d"),
                      "drag": drag, "thermo_every": steps, "dump_every": steps}, cwd=tmp)
    times = [float(x) for x in re.findall(r"Loop time of ([0-9.eE+-]+)", r.stdout)]
    return times[-1]


def main():
    case, mesh = sys.argv[1], sys.argv[2]
    n = int(sys.argv[3]) if len(sys.argv) > 3 else 1500
    steps = int(sys.argv[4]) if len(sys.argv) > 4 else 2000
    t0 = loop_time(case, mesh, n, steps, 0)
    t1 = loop_time(case, mesh, n, steps, 1)
    print(f"chamber scene, {n} particles, {steps} steps, 1 rank")
    print(f"  without fix air/drag: {t0:.3f} s  ({t0 / steps * 1e3:.3f} ms/step)")
    print(f"  with fix air/drag:    {t1:.3f} s  ({t1 / steps * 1e3:.3f} ms/step)")
    print(f"  drag share of a step: {100 * (t1 - t0) / t1:.1f} %  (ratio with/without {t1 / t0:.3f}; goal share <= 5 %)")


if __name__ == "__main__":
    main()
