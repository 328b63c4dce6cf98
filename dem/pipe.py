#!/usr/bin/python3
"""Particles in the recirculation pipe with its air (thesis ch. 5, "recirculation pipe DEM";
PHYSICS.md section 4): our bent pipe with the CFD field of the full chamber, or the thesis'
straight pipe of the same length with that air carried over (openfoam-cases/straight_pipe.py).

  pipe=bent      the pipe's wall from the one Gmsh model (hybridizer.write_dem_pipe_walls,
                 `wall_segments` per circle), the air of the chamber's CFD case (fix
                 air/drag, frame stationary: the pipe is outside the rotor zone);
  pipe=straight  a cylinder of the same radius and `wall_segments` facets along +z, of the
                 bent pipe's centreline length (its triangles as long as wide), the mapped
                 field of straight_pipe.py.

Both are closed into a loop by fix pipe/loop: a particle that passes the exit disc (the
front cover, or z = L) comes back at the same place of the inlet disc (the first whole
cross-section of the outlet leg, or z = 0), its velocity and spin turned with the
cross-section frame. So the pipe holds n particles at every moment (the thesis' "100-400
particles in the pipe"), and the statistics after the first transit do not depend on the
start. Gravity -y in both (the straight pipe lies horizontal, its cross-section's e1 up).

Start: n particles at random places of the pipe without overlap, uniform along the
centreline and over the cross-section (the same straight coordinates (X, Y, s) in both
pipes, kept clear of the facets and of each other in both), moving with the air there
(start=air: the bent field sampled, in the straight pipe mapped to its frame) or at rest.

Contacts: dem/contacts.py (the thesis' Walton-Braun spring by default), the wall one atom
type; time step from thesis eq. 3.1 with the guard of contacts.py; a head-on wall impact at
the field's largest speed in the pipe must stay below half a diameter of overlap.

Usage: pipe.py --mesh MESH_DIR --case BENT_CFD_CASE --field PIPE_FIELD_DIR --out DIR
               [pipe=bent particles=light n=200 t_end=0.05 ...]
Writes pipe_walls.stl, initial.data, in.pipe, dump.pipe, dump.contacts_pp/pw, pipe_dem.json.
"""
import argparse
import math
import os
import random
import sys

from drycoat.params import Param, ParamError, ParamSet
from drycoat import contacts
from drycoat import liggghts_run
from drycoat import reduced_chamber
from drycoat.constants import GRAVITY
from drycoat.particles import PARTICLE_SETS, REDUCED_SETS
from drycoat.reduced_chamber import CONTACT_DUMPS, cylinder_strip
from drycoat.fileio import atomic_open, atomic_path, read_json, read_text, run_stage, write_json_atomic
HERE = os.path.dirname(os.path.abspath(__file__))
ROOT = os.path.dirname(HERE)

DRIVER = liggghts_run.driver_path()
PARAMS = ParamSet("pipe-dem", [
    Param("pipe", "bent", "-", "bent: our pipe with its CFD field; straight: the thesis' straight pipe of the same "
          "length with that air mapped to it", choices=("bent", "straight")),
    Param("particles", "light", "-", "particle set: light (75 um, 2500 kg/m3) or heavy (400 um, 5000 kg/m3)",
          choices=REDUCED_SETS),
    Param("n", 200, "-", "particles in the pipe (thesis 100-400)", (1, 20000)),
    Param("t_end", 0.1, "s", "simulated time (a light particle crosses the bent pipe in ~0.04 s at 5000 rpm)",
          (1e-6, 100.0)),
    Param("start", "air", "-", "start velocity: the air's at each particle (air) or rest", choices=("air", "rest")),
    Param("wall_segments", 24, "-", "facets of the pipe's circle (both pipes)", (8, 360)),
    Param("seed", 1, "-", "random seed of the start", (1, 2 ** 31 - 1)),
    Param("dumps", 50, "-", "particle dumps over the run", (1, 100000)),
    Param("contact_samples", 5000, "-", "samples of every contact over the run (0: none); a wall contact lasts ~60 "
          "steps and a particle meets the wall every ~1e5-1e6 steps, so few samples catch few contacts",
          (0, 10 ** 6)),
    Param("restart_every", 100000, "-", "steps between LIGGGHTS restart files", (100, 10 ** 9)),
])
DEFAULTS = PARAMS.defaults()


def load_field(field_dir, mesh_dir):
    """straight_pipe.py's record (the pipe path, speeds), refused if made on another geometry."""
    rec_path = os.path.join(field_dir, "pipe.json")
    if not os.path.exists(rec_path):
        raise ParamError(f"--field {field_dir}: no pipe.json (not an output folder of openfoam-cases/straight_pipe.py)")
    rec = read_json(rec_path)
    geo = read_json(os.path.join(mesh_dir, "geometry.json"))
    if rec["geometry_id"] != geo["geometry_id"]:
        raise ParamError(f"--field {field_dir}: made on geometry {rec['geometry_id']}, the mesh folder is "
                         f"{geo['geometry_id']}")
    return rec, geo


def time_step(p, c):
    d, rho = PARTICLE_SETS[p["particles"]]
    return contacts.thesis_time_step(contacts.sphere_mass(d, rho), c["kn"], c["restitution"], c["steps_per_collision"])


def check(p, c, field):
    """A time step the contacts resolve, wall impacts at the pipe's largest air speed below d/2,
    and room for the particles."""
    d, rho = PARTICLE_SETS[p["particles"]]
    rp, L = field["radius_m"], field["length_m"]
    free = math.pi * (rp * math.cos(math.pi / p["wall_segments"]) - d) ** 2 * L
    cap = int(0.3 * free / (math.pi * d ** 3 / 6 * 1.9))
    if p["n"] > cap:
        raise ParamError(f"n={p['n']}: {p['n']} particles of {d:.3g} m do not fit the pipe at the start (room for "
                         f"about {cap})")
    dt = time_step(p, c)
    pairs = contacts.contact_pairs(c, [(d, rho)])
    contacts.check_time_step(dt, pairs)
    v = field["largest_speed_m_per_s"]
    ov = contacts.check_wall_impact(c, [q for q in pairs if q.wall][0], v, d,
                                    f"meeting the pipe wall head-on at {v:.1f} m/s (the field's largest speed in the "
                                    "pipe)", "pipe wall")
    return dt, ov


def straight_walls(path, rp, L, nseg, margin):
    """The STL file `path`: the straight pipe's facets: nseg around, rings as long as a facet is wide, from -margin
    to L + margin."""
    import meshio
    import numpy as np
    w = 2 * math.pi * rp / nseg
    nz = max(1, int(math.ceil((L + 2 * margin) / w)))
    pts, tris = [], []
    for k in range(nz):
        z0 = -margin + (L + 2 * margin) * k / nz
        z1 = -margin + (L + 2 * margin) * (k + 1) / nz
        q, t = cylinder_strip(0, 0, rp, z0, z1, nseg, outward=False)
        off = len(pts)
        pts += q
        tris += [(a + off, b + off, cc + off) for a, b, cc in t]
    with atomic_path(path) as tmp:
        meshio.write(tmp, meshio.Mesh(np.array(pts), [("triangle", np.array(tris))]), file_format="stl", binary=False)
    return len(tris)


def start_positions(p, field, rng):
    """n straight coordinates (X, Y, s) uniform in the pipe, clear of the facets (the inscribed
    polygon less 1.05 r) and, in both the straight and the bent pipe, of each other (1.05 d
    apart); with the bent points."""
    import numpy as np
    from drycoat import straight_pipe
    d = PARTICLE_SETS[p["particles"]][0]
    rp, L = field["radius_m"], field["length_m"]
    rmax = rp * math.cos(math.pi / p["wall_segments"]) - 1.05 * d / 2
    h = 1.05 * d
    straight, bent = [], []
    tries = 0
    while len(straight) < p["n"]:
        tries += 1
        if tries > 2000 * p["n"]:
            raise ParamError(f"n={p['n']}: could place only {len(straight)} particles without overlaps")
        rr, a = rmax * math.sqrt(rng.random()), 2 * math.pi * rng.random()
        q = (rr * math.cos(a), rr * math.sin(a), L * rng.random())
        b = straight_pipe.straight_to_bent(field["path"], [q])[0][0]
        if any((q[0] - s[0]) ** 2 + (q[1] - s[1]) ** 2 + (q[2] - s[2]) ** 2 < h * h for s in straight):
            continue
        if any(((b - o) ** 2).sum() < h * h for o in bent):
            continue
        straight.append(q)
        bent.append(b)
    return np.array(straight), np.array(bent)


def start_velocities(p, field, bent_case, straight, bent):
    """The air's velocity at each start place (straight frame for the straight pipe), or zero."""
    import numpy as np
    from drycoat import straight_pipe
    if p["start"] == "rest":
        return np.zeros((len(bent), 3))
    U, valid = straight_pipe.sample_case(bent_case, bent)
    if p["pipe"] == "bent":
        return U
    _, frames = straight_pipe.straight_to_bent(field["path"], straight)
    return straight_pipe.bent_to_straight_velocity(U, frames)


def write_data(path, p, pts, v, box):
    d, rho = PARTICLE_SETS[p["particles"]]
    with atomic_open(path) as f:
        f.write(f"drycoat pipe start ({p['pipe']})\n\n{len(pts)} atoms\n2 atom types\n\n"
                f"{box[0]:.9g} {box[1]:.9g} xlo xhi\n{box[2]:.9g} {box[3]:.9g} ylo yhi\n"
                f"{box[4]:.9g} {box[5]:.9g} zlo zhi"
                "\n\nAtoms\n\n")
        for i, (x, y, z) in enumerate(pts, 1):
            f.write(f"{i} 1 {d:.9g} {rho:.9g} {x:.15g} {y:.15g} {z:.15g}\n")
        f.write("\nVelocities\n\n")
        for i, (vx, vy, vz) in enumerate(v, 1):
            f.write(f"{i} {vx:.15g} {vy:.15g} {vz:.15g} 0 0 0\n")


def loop_words(p, field):
    """fix pipe/loop's exit, inlet, radius and rotation for the pipe."""
    rp, L = field["radius_m"], field["length_m"]
    if p["pipe"] == "straight":
        ex, en, ip, inn, rot = [0, 0, L], [0, 0, 1], [0, 0, 0], [0, 0, 1], [[1, 0, 0], [0, 1, 0], [0, 0, 1]]
    else:
        P = field["path"]
        ex, en = P["exit"]["point"], P["exit"]["direction"]
        ip, inn, rot = P["inlet"]["point"], P["inlet"]["direction"], P["rotation"]
    f = lambda v: " ".join(f"{x:.15g}" for x in v)   # noqa: E731
    return (f"exit {f(ex)} {f(en)} inlet {f(ip)} {f(inn)} radius {1.5 * rp:.9g} "
            f"rotation {f(rot[0])} {f(rot[1])} {f(rot[2])}")


def input_script(p, c, dt, nsteps, every, drag_case, field, resume=None):
    d, rho = PARTICLE_SETS[p["particles"]]
    lines = [f"# drycoat recirculation pipe ({p['pipe']}), written by dem/pipe.py",
             "atom_style      granular", "atom_modify     map array sort 0 0", "boundary        f f f",
             "newton          off", "communicate     single vel yes", "units           si",
             f"read_restart    {resume}" if resume else "read_data       initial.data",
             f"neighbor        {max(2 * d, 0.001):.6g} bin", "neigh_modify    delay 0"]
    lines += contacts.input_lines(c, [(d, rho)])
    every_c = max(1, nsteps // p["contact_samples"]) if p["contact_samples"] > 0 else 0
    wall = contacts.wall_pair(c, (d, rho))
    lines += [f"timestep        {dt:.9g}",
              f"fix             grav all gravity {GRAVITY:g} vector 0 -1 0",
              "fix             wall all mesh/surface file pipe_walls.stl type 2",
              contacts.wall_fix(c, "w_pipe", "mesh n_meshes 1 meshes wall store_force yes"),
              f"fix             drag all air/drag field {drag_case} interpolation linear frame stationary",
              "fix             integr all nve/sphere",
              f"fix             loop all pipe/loop {loop_words(p, field)}",
              "fix             events all contact/events walls w_pipe",
              contacts.speed_watch_line(wall, d),
              "compute         ke all ke",
              "thermo_style    custom step time atoms c_ke f_loop[2] f_loop[3] f_events[3] f_events[7] f_fast[1] cpu",
              f"thermo          {max(100, min(10000, nsteps // 100))}", "thermo_modify   lost error norm no flush yes",
              f"dump            out all custom {every} dump.pipe id type radius mass x y z vx vy vz "
              "omegax omegay omegaz f_events[1] f_events[2] f_loop[1]",
              "dump_modify     out sort id" + (" append yes" if resume else "")]
    lines += reduced_chamber.contact_sampling_lines(every_c, True, resume)
    lines += [*liggghts_run.restart_lines(p['restart_every'], "run"), f"run             {nsteps} upto"]
    return "\n".join(lines) + "\n"


def parse_summaries(log):
    """{passes, transits, transit_mean_s, transit_min_s, transit_max_s, shifted, backward} from fix
    pipe/loop's summary line, and the drag fix's line."""
    import re
    out = {}
    for line in log.splitlines():
        if line.startswith("fix pipe/loop summary:"):
            m = re.search(r"\((-?[\d.]+) since the fix was defined\); ([\d.]+) whole transits, "
                          r"mean ([\d.eE+-]+) s, min ([\d.eE+-]+) s, max ([\d.eE+-]+) s; "
                          r"([\d.]+) places moved on off a particle; ([\d.]+) back", line)
            if m:
                out.update(passes=int(float(m.group(1))), transits=int(float(m.group(2))),
                           transit_mean_s=float(m.group(3)), transit_min_s=float(m.group(4)),
                           transit_max_s=float(m.group(5)), shifted=int(float(m.group(6))),
                           backward=int(float(m.group(7))))
        if line.startswith("fix air/drag summary:"):
            out["drag_summary"] = line
    return out


def main(argv=None):
    ap = argparse.ArgumentParser(description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter)
    ap.add_argument("--mesh", required=True, help="mesh folder of the bent field (geometry.json)")
    ap.add_argument("--case", required=True, help="the bent pipe's CFD case (the full chamber with the pipe)")
    ap.add_argument("--field", required=True, help="output folder of openfoam-cases/straight_pipe.py")
    ap.add_argument("--out", required=True)
    ap.add_argument("params", nargs="*")
    a = ap.parse_args(argv)
    mine = [x for x in a.params if x.partition("=")[0] in PARAMS]
    theirs = [x for x in a.params if x.partition("=")[0] not in PARAMS]
    try:
        p = PARAMS.parse(mine)
        c = contacts.PARAMS.parse(theirs)
        field, geo = load_field(a.field, a.mesh)
        dt, ov = check(p, c, field)
    except ParamError as e:
        print(f"pipe: {e}", file=sys.stderr)
        return 2
    from drycoat import hybridizer
    os.makedirs(a.out, exist_ok=True)
    rp, L = field["radius_m"], field["length_m"]
    if p["pipe"] == "bent":
        import gmsh
        gmsh.initialize(["gmsh", "-v", "1"])
        try:
            n_tri = hybridizer.write_dem_pipe_walls(geo["params"], os.path.join(a.out, "pipe_walls.stl"),
                                                    p["wall_segments"])
        finally:
            gmsh.finalize()
        drag_case = os.path.abspath(a.case)
    else:
        n_tri = straight_walls(os.path.join(a.out, "pipe_walls.stl"), rp, L, p["wall_segments"], rp)
        drag_case = os.path.abspath(os.path.join(a.field, "case"))
    straight, bent = start_positions(p, field, random.Random(p["seed"]))
    v = start_velocities(p, field, os.path.abspath(a.case), straight, bent)
    pts = bent if p["pipe"] == "bent" else straight
    import meshio
    wall_pts = meshio.read(os.path.join(a.out, "pipe_walls.stl")).points
    lo, hi = wall_pts.min(axis=0) - rp, wall_pts.max(axis=0) + rp
    box = [lo[0], hi[0], lo[1], hi[1], lo[2], hi[2]]
    write_data(os.path.join(a.out, "initial.data"), p, pts, v, box)
    nsteps = max(1, int(round(p["t_end"] / dt)))
    every = max(1, nsteps // p["dumps"])
    nsteps = every * max(1, nsteps // every)
    make = lambda resume: input_script(p, c, dt, nsteps, every, drag_case, field, resume)   # noqa: E731
    with atomic_open(os.path.join(a.out, "in.pipe")) as f:
        f.write(make(None))
    d = PARTICLE_SETS[p["particles"]][0]
    print(f"pipe: {p['n']} {p['particles']} particles ({d:.3g} m) in the {p['pipe']} pipe (L = {L:.4f} m, "
          f"{n_tri} wall triangles), dt = {dt:.3g} s (thesis eq. 3.1), {nsteps} steps; a head-on wall impact at "
          f"{field['largest_speed_m_per_s']:.1f} m/s overlaps by {ov:.3f} d", flush=True)
    dumps = ["dump.pipe"] + (list(CONTACT_DUMPS) if p["contact_samples"] > 0 else [])
    rc, wall, restarted = liggghts_run.run_phase(a.out, "run", make, dumps, nsteps, p["n"], dt, 1, DRIVER)
    log = read_text(os.path.join(a.out, "log.liggghts.run"), errors="replace")
    loops = liggghts_run.loop_times(log)
    rec = {"params": p, "contacts": c, "dt": dt, "nsteps": nsteps, "dump_every": every, "wall_s": wall,
           "exit_code": rc, "restarted_from_step": restarted, "length_m": L, "radius_m": rp,
           "wall_triangles": n_tri, "drag_case": drag_case, "bent_case": os.path.abspath(a.case),
           # the field the report reads back: relative to this folder (a moved run folder finds its own)
           "field": os.path.relpath(os.path.abspath(a.field), os.path.abspath(a.out)),
           "geometry_id": geo["geometry_id"],
           "bulk_air_speed_m_per_s": field["bulk_axial_speed_m_per_s"],
           "head_on_overlap_over_d": ov,
           "particle_steps_per_s": p["n"] * (nsteps - (restarted or 0)) / sum(loops) if loops and sum(loops) > 0
           else None}
    rec.update(parse_summaries(log))
    d, rho = PARTICLE_SETS[p["particles"]]
    rec["fastest"] = contacts.fastest_particle(log, c, contacts.wall_pair(c, (d, rho)), d)
    write_json_atomic(os.path.join(a.out, "pipe_dem.json"), rec, indent=1)
    if rc != 0 or "ERROR" in log:
        print("pipe: " + liggghts_run.failure_message(rc, log, contacts.lost_particle_message(log),
                                                      os.path.join(a.out, "log.liggghts.run")), file=sys.stderr)
        return 3
    if contacts.fastest_warning(rec["fastest"]):
        print("pipe: " + contacts.fastest_warning(rec["fastest"]), flush=True)
    print(f"pipe: done in {wall:.0f} s ({rec['particle_steps_per_s']:.3g} particle-steps/s); "
          f"{rec.get('passes')} passes, mean transit {rec.get('transit_mean_s')} s")
    return 0


if __name__ == "__main__":
    sys.exit(run_stage(main))
