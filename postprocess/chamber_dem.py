#!/usr/bin/python3
"""Diagnostics of a chamber DEM run (dem/chamber.py): particle number in the radial
regions over time, mean swirl (tangential) and axial velocity, and the particles as a
ParaView time series (particles.pvd: one .vtu of points per dump, positions as geometry).

Radial regions (thesis ch. 5, PHYSICS.md section 4): Inner, Middle and Blade, separated by
the air field's speed profile at mid-depth (the slow, middle and fast thirds of the range of
its azimuthal-mean speed over the blade span: postprocess/air_regions.py, written into
chamber.json by the DEM stage; a record from before has the geometry's thirds of the span).

Usage: chamber_dem.py RUN_DIR MESH_DIR --out DIR
"""
import argparse
import csv
import json
import math
import os
import sys

import numpy as np

from drycoat.liggghts_dump import DumpError, read_dump
from drycoat.particle_series import ParticleSeries
from drycoat.fileio import atomic_open, read_json, run_stage, save_figure


def write_rotor_series(stl, omega, times, base):
    """The rotor at each particle time: its STL (the t = 0 position, the CFD's and the DEM's
    start) turned by omega t about +z through the origin, the way the DEM turns it (fix
    move/mesh rotate, dem/chamber.py), as a ParaView time series (base.pvd) beside the
    particles'."""
    import meshio
    m = meshio.read(stl)
    tri = m.cells_dict["triangle"]
    pts = np.asarray(m.points, float)
    rotor = ParticleSeries(base)
    for t in times:
        c, s = math.cos(omega * t), math.sin(omega * t)
        rotor.add_surface(t, np.column_stack([c * pts[:, 0] - s * pts[:, 1], s * pts[:, 0] + c * pts[:, 1], pts[:, 2]]),
                          tri)
    return rotor.close()


def main(argv=None):
    ap = argparse.ArgumentParser(description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter)
    ap.add_argument("run")
    ap.add_argument("mesh")
    ap.add_argument("--out", required=True)
    ap.add_argument("--rotor-series", default="rotor", help="name of the rotor's time series in --out (.pvd): the "
                    "mesh's rotor turned with the particle time, for the ParaView view")
    a = ap.parse_args(argv)
    os.makedirs(a.out, exist_ok=True)
    try:
        rec = read_json(os.path.join(a.run, "chamber.json"))
        zones = rec["radial_zones"]
        frames = read_dump(os.path.join(a.run, "dump.chamber"))
    except DumpError as e:
        print(f"chamber_dem: FAILED: {e}", file=sys.stderr)
        return 3
    except (OSError, ValueError, KeyError) as e:
        print(f"chamber_dem: FAILED: {os.path.join(a.run, 'chamber.json')}: not the DEM stage's record ({e})",
              file=sys.stderr)
        return 3
    if not frames or len(frames[-1][1]["x"]) != len(frames[0][1]["x"]):
        print(f"chamber_dem: FAILED: {os.path.join(a.run, 'dump.chamber')}: particles lost "
              f"({len(frames[0][1]['x'])} -> {len(frames[-1][1]['x'])})", file=sys.stderr)
        return 3
    edges = [zones["inner"][1], zones["middle"][1]]
    dt = rec["dt"]              # the step used (params' dt = -1 means thesis eq. 3.1)
    rows = []
    series = ParticleSeries(os.path.join(a.out, "particles"))
    for step, fr in frames:
        x, y, z = fr["x"], fr["y"], fr["z"]
        r = np.hypot(x, y)
        vt = (x * fr["vy"] - y * fr["vx"]) / np.maximum(r, 1e-12)
        zone = np.digitize(r, edges)
        rows.append({"t": step * dt, "n": len(x), "inner": int((zone == 0).sum()), "middle": int((zone == 1).sum()),
                     "blade": int((zone == 2).sum()), "mean_swirl_m_per_s": float(vt.mean()) if len(x) else 0.0,
                     "mean_axial_m_per_s": float(fr["vz"].mean()) if len(x) else 0.0})
        v = np.column_stack([fr["vx"], fr["vy"], fr["vz"]])
        series.add(step * dt, np.column_stack([x, y, z]), {"velocity": v, "speed": np.linalg.norm(v, axis=1),
                                                           "id": fr["id"].astype(float), "zone": zone.astype(float)})
    series.close()
    write_rotor_series(os.path.join(a.mesh, "rotor.stl"), rec["omega_rad_per_s"], [step * dt for step, _ in frames],
                       os.path.join(a.out, a.rotor_series))
    with atomic_open(os.path.join(a.out, "regions.csv"), newline="") as f:
        wr = csv.DictWriter(f, fieldnames=list(rows[0]))
        wr.writeheader()
        wr.writerows(rows)
    import matplotlib
    matplotlib.use("Agg")
    import matplotlib.pyplot as plt
    t = [1e3 * r["t"] for r in rows]            # ms: the ticks of a few-ms run stay apart
    fig, ax = plt.subplots(1, 2, figsize=(10, 4))
    for k in ("inner", "middle", "blade"):
        ax[0].plot(t, [r[k] for r in rows], label=k)
    ax[0].set_xlabel("t (ms)")
    ax[0].set_ylabel("particles")
    ax[0].legend()
    ax[1].plot(t, [r["mean_swirl_m_per_s"] for r in rows], label="swirl")
    ax[1].plot(t, [r["mean_axial_m_per_s"] for r in rows], label="axial")
    ax[1].set_xlabel("t (ms)")
    ax[1].set_ylabel("mean particle velocity (m/s)")
    ax[1].legend()
    fig.tight_layout()
    save_figure(fig, os.path.join(a.out, "regions.png"), dpi=100)
    last = rows[-1]
    summary = dict(last, n_start=rows[0]["n"], lost=rows[0]["n"] - last["n"], rpm=rec["rpm"],
                   drag=rec["params"]["drag"], wall_s=rec["wall_s"], nsteps=rec["nsteps"])
    with atomic_open(os.path.join(a.out, "summary.json")) as f:
        json.dump(summary, f, indent=1)
    print(f"chamber_dem: t = {last['t']:.4g} s, {last['n']} particles (inner {last['inner']}, middle {last['middle']}, "
          f"blade {last['blade']}), mean swirl {last['mean_swirl_m_per_s']:.2f} m/s; ParaView: "
          f"{os.path.join(a.out, 'particles.pvd')}")
    return 0


if __name__ == "__main__":
    sys.exit(run_stage(main))
