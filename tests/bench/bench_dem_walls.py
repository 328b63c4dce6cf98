#!/usr/bin/python3
"""DEM walls for the full chamber: the CFD's surface mesh (walls=cfd: rotor.stl, chamber.stl
of the mesh stage) against the DEM's own coarse tessellation of the same Gmsh model
(walls=dem: rotor_dem.stl, chamber_dem.stl, meshes/hybridizer.write_dem_walls). The same
scene (dem/chamber.py's input: rotor turning, air drag on the field, same start positions,
particles, contacts and steps) with each; prints the loop times, the particle-steps/s and
their ratio, all measured in this one invocation, plus LIGGGHTS' own split of a step (Pair,
Neigh, and Other = the fixes: the mesh walls with their neighbour lists, the moving rotor,
the drag fix).

Each case runs `repeat` times, interleaved (cfd dem cfd dem ...), and the fastest loop time
of each is used (the least disturbed on a shared machine).

Usage: bench_dem_walls.py CASE_DIR MESH_DIR [n=1000] [steps=4000] [repeat=2] [key=value ...]
(key=value: chamber-air DEM parameters, e.g. d_p=1e-3 kn=2e5 start=chamber)"""
import os
import re
import sys
import tempfile

sys.path.insert(0, os.path.join(os.path.dirname(os.path.abspath(__file__)), "..", "python"))
from common import liggghts  # noqa: E402,F401  (sets the module path to dem/, meshes/, postprocess/)
from drycoat.fileio import read_json  # noqa: E402


def split(text, what):
    """LIGGGHTS 3.8.0's timing line 'Pair  time (%) = 0.445 (1.85)': the percentage."""
    m = re.search(rf"^{what}\s+time \(%\) = [0-9.eE+-]+ \(([0-9.eE+-]+)\)", text, re.M)
    return float(m.group(1)) if m else None


def run(case, mesh, walls, n, steps, extra):
    from drycoat import airflow
    import chamber
    geo = read_json(os.path.join(mesh, "geometry.json"))
    p = chamber.parse_params([f"n={n}", f"walls={walls}"] + extra)
    with tempfile.TemporaryDirectory() as tmp:
        path = chamber.prepare(tmp, p, geo, airflow.case_air(case), mesh, case, steps, steps)
        r = liggghts(path, {}, cwd=tmp)
        tri = read_json(os.path.join(tmp, "dem_walls.json"))["triangles"] if walls == "dem" else \
            geo.get("stl_triangles")
    loop = [float(x) for x in re.findall(r"Loop time of ([0-9.eE+-]+)", r.stdout)][-1]
    return loop, {k: split(r.stdout, k) for k in ("Pair", "Neigh", "Other")}, tri


def main():
    pos = [a for a in sys.argv[1:] if "=" not in a]
    kv = [a for a in sys.argv[1:] if "=" in a]
    case, mesh = pos[0], pos[1]
    n = int(pos[2]) if len(pos) > 2 else 1000
    steps = int(pos[3]) if len(pos) > 3 else 4000
    repeat = int(pos[4]) if len(pos) > 4 else 2
    res = {"cfd": [], "dem": []}
    for _ in range(repeat):
        for walls in ("cfd", "dem"):
            res[walls].append(run(case, mesh, walls, n, steps, kv))
    print(f"full chamber + pipe, {n} particles, {steps} steps, 1 rank, rotor turning, air drag; "
          f"{' '.join(kv) or 'chamber-air defaults'}; fastest of {repeat} interleaved runs each")
    best = {}
    for walls in ("cfd", "dem"):
        loop, sp, tri = min(res[walls], key=lambda x: x[0])
        best[walls] = loop
        print(f"  walls={walls}: triangles {tri}; loop {loop:.2f} s "
              f"({', '.join(f'{t:.2f}' for t, _, _ in res[walls])});"
              f" {n * steps / loop / 1e6:.3f} M particle-steps/s; % of the loop: "
              + ", ".join(f"{k} {v:.1f}" for k, v in sp.items() if v is not None))
    print(f"  ratio dem / cfd throughput: {best['cfd'] / best['dem']:.2f}x")


if __name__ == "__main__":
    main()
