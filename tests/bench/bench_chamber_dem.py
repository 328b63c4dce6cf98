#!/usr/bin/python3
"""The reduced hybridizer DEM in the rotor frame (static walls, fix frame/rotating), with
its walls exact (walls=analytic: fix wall/analytic) and as static meshes (walls=mesh),
against the lab frame (the rotor mesh turned by move/mesh rotate): the same particles,
start and steps, run one after the other in this invocation on one core; prints the
particle-steps per second of each, the ratios, and where the time goes (LIGGGHTS' timer
breakdown). Goals (issue 21): walls=analytic >= 30 M particle-steps/s per core for 1000
light particles at 5000 rpm; the earlier goal of the mesh rotor frame was 5 M/s.

Usage: bench_chamber_dem.py [n=1000 particles=light t_end=0.0005 ...]"""
import os
import re
import subprocess
import sys
import tempfile

ROOT = os.path.abspath(os.path.join(os.path.dirname(__file__), "..", ".."))
# the stage scripts it runs import the drycoat package
sys.path.insert(0, os.path.join(ROOT, "coupling", "python"))
import drycoat  # noqa: E402
from drycoat.fileio import read_json, read_text  # noqa: E402
os.environ["PYTHONPATH"] = drycoat.pythonpath()


def run(args):
    with tempfile.TemporaryDirectory() as d:
        subprocess.run(["/usr/bin/python3", os.path.join(ROOT, "dem/reduced_chamber.py"), "--out", d] + args,
                       check=True, stdout=subprocess.DEVNULL)
        rec = read_json(os.path.join(d, "chamber.json"))
        log = read_text(os.path.join(d, "log.liggghts.run"))
    parts = dict(re.findall(r"^(Pair|Neigh|Comm|Outpt|Other)\s+time \(%\) = \S+ \((\S+)\)", log, re.M))
    return rec, parts


def main():
    args = sys.argv[1:] or ["n=1000", "particles=light", "t_end=0.0005"]
    res = {}
    for frame, extra in (("lab mesh", ["frame=lab", "walls=mesh"]), ("lab analytic", ["frame=lab", "walls=analytic"]),
                         ("rotor mesh", ["frame=rotor", "walls=mesh"]),
                         ("rotor analytic", ["frame=rotor", "walls=analytic"])):
        res[frame] = run(args + extra)
    rec = res["lab mesh"][0]
    print(f"reduced hybridizer, {rec['params']['n']} {rec['params']['particles']} particles, "
          f"{rec['params']['rpm']:g} rpm, {rec['nsteps']} steps of {rec['dt']:.3g} s, one core")
    for frame, (r, parts) in res.items():
        print(f"  {frame:14s}: {r['particle_steps_per_s'] / 1e6:6.2f} M particle-steps/s; time: "
              + ", ".join(f"{k} {float(v):.0f} %" for k, v in parts.items()))
    rate = {k: r["particle_steps_per_s"] for k, (r, _) in res.items()}
    print(f"  rotor mesh / lab mesh: {rate['rotor mesh'] / rate['lab mesh']:.2f}; rotor analytic / rotor mesh: "
          f"{rate['rotor analytic'] / rate['rotor mesh']:.2f}; rotor analytic / lab analytic: "
          f"{rate['rotor analytic'] / rate['lab analytic']:.2f}  (goal: rotor analytic >= 30 M particle-steps/s)")


if __name__ == "__main__":
    main()
