#!/usr/bin/python3
"""Share of fix air/drag in a LIGGGHTS step: the chamber scene (dem/chamber.py's input) with
N particles; prints loop times and ratios measured in one invocation (goal: share <= 5 %).

Three runs of the same scene and start positions:
  A  without the fix;
  B  with the fix on the air field (the issue's comparison: B/A). The drag changes the
     particles' motion (they pick up the swirl, meet the blades more often), so B-A
     mixes the fix's cost with a different DEM workload;
  C  with the fix but rho_g = 1e-9 kg/m3: the fix does all its work (locate, frame
     transform, interpolation, drag law, update) while the force is ~1e-9 of B's, so
     the trajectories are A's: C-A is the fix's cost alone.
Each case runs `repeat` times, interleaved (A B C A B C ...), and the fastest loop time
of each is used: on a shared machine the minimum is the least disturbed measurement.
The fix also times itself (MPI_Wtime around its post_force) and prints the share of the
run it took in its summary line; that share is reported for B and C.

Usage: bench_drag_share.py CASE_DIR MESH_DIR [n=1500] [steps=2000] [repeat=3]"""
import os
import re
import sys
import tempfile

sys.path.insert(0, os.path.join(os.path.dirname(os.path.abspath(__file__)), "..", "python"))
from common import liggghts  # noqa: E402
from drycoat.fileio import read_json  # noqa: E402


def run(case, mesh, n, steps, drag, rho_g=None):
    """The chamber scene's input at dt = 2e-6 s (above the scene's time-step guard, which
    protects studies, not this cost measurement), n particles of 75 um from the hub zone."""
    from drycoat import airflow
    import chamber
    geo = read_json(os.path.join(mesh, "geometry.json"))
    p = chamber.parse_params([f"n={n}", "dt=9e-8", f"drag={drag}"])
    with tempfile.TemporaryDirectory() as tmp:
        path = chamber.prepare(tmp, p, geo, airflow.case_air(case), mesh, case, steps, steps, rho_g)
        r = liggghts(path, {}, cwd=tmp)
    loop = [float(x) for x in re.findall(r"Loop time of ([0-9.eE+-]+)", r.stdout)][-1]
    m = re.findall(r"time in the fix ([0-9.eE+-]+) s of ([0-9.eE+-]+) s", r.stdout)
    own = (float(m[-1][0]), float(m[-1][1])) if m else None
    return loop, own


def main():
    case, mesh = sys.argv[1], sys.argv[2]
    n = int(sys.argv[3]) if len(sys.argv) > 3 else 1500
    steps = int(sys.argv[4]) if len(sys.argv) > 4 else 2000
    repeat = int(sys.argv[5]) if len(sys.argv) > 5 else 3
    runs = {"A": [], "B": [], "C": []}
    for _ in range(repeat):
        runs["A"].append(run(case, mesh, n, steps, 0))
        runs["B"].append(run(case, mesh, n, steps, 1))
        runs["C"].append(run(case, mesh, n, steps, 1, rho_g=1e-9))
    ta, _ = min(runs["A"])
    tb, ob = min(runs["B"])
    tc, oc = min(runs["C"])
    print(f"chamber scene, {n} particles, {steps} steps, 1 rank, fastest of {repeat} interleaved runs each")
    print("  loop times (s): " + "; ".join(f"{k} " + " ".join(f"{t:.2f}" for t, _ in v) for k, v in runs.items()))
    print(f"  A without fix air/drag:        {ta:.3f} s  ({ta / steps * 1e3:.3f} ms/step)")
    print(f"  B with fix air/drag:           {tb:.3f} s  ({tb / steps * 1e3:.3f} ms/step)")
    print(f"  C with fix, rho_g = 1e-9:      {tc:.3f} s  ({tc / steps * 1e3:.3f} ms/step)")
    print(f"  B vs A (different motion):     share {100 * (tb - ta) / tb:.1f} %  (ratio {tb / ta:.3f})")
    print(f"  C vs A (same motion):          share {100 * (tc - ta) / tc:.1f} %  (ratio {tc / ta:.3f})")
    for name, o in (("B", ob), ("C", oc)):
        if o:
            print(f"  {name}: fix's own timer           {o[0]:.3f} s of {o[1]:.3f} s = {100 * o[0] / o[1]:.1f} %"
                  f"  ({o[0] / steps / n * 1e9:.0f} ns per particle-step)")
    print("  goal: share <= 5 %")


if __name__ == "__main__":
    main()
