#!/usr/bin/python3
"""The thesis' reduced hybridizer model for the DEM (ch. 3, table 3.1; PHYSICS.md section 4):
an axial slab (periodic front/back) between an inner cylinder (0.015 m) and the outer
casing (0.075 m), 6 blades each made of three overlapping cylinders along the radius,
gravity -y, and an exit zone on the casing: a particle that touches it leaves and
re-enters on the inner cylinder (the return through the recirculation pipe).

frame=rotor (default): the scene runs in the frame turning with the rotor (fix
frame/rotating omega constant W: centrifugal, Coriolis, Euler and gyroscopic terms, gravity
turning at -W). The blades and the inner cylinder stand still there; the casing is a
static mesh whose surface moves at -W (fix mesh/surface surface_ang_vel); the exit arc
turns at -W. No mesh moves. frame=lab: the blades and the inner cylinder are a mesh turned
by move/mesh rotate, the casing stands still -- the reference for the rotor frame.

Contacts: dem/contacts.py (the thesis' Walton-Braun spring or the spring-dashpot), the
walls one atom type; time step from thesis eq. 3.1 with the guard of contacts.py.

Usage: reduced_chamber.py --out DIR [particles=light n=1000 rpm=5000 t_end=0.01 ...]
Writes walls (rotor.stl, casing.stl), initial.data, in.chamber, dump.chamber, chamber.json.
"""
import argparse
import math
import os
import random
import sys

from drycoat.params import Param, ParamError, ParamSet
from drycoat import contacts
from drycoat import liggghts_run
from drycoat.fileio import atomic_open, atomic_path, read_json, read_text, run_stage, write_json_atomic

DRIVER = liggghts_run.driver_path()
# thesis text (table 3.1 says "radius" and 3.5 g/cc): light magnesium, heavy titanium
from drycoat.constants import GRAVITY  # noqa: E402
from drycoat.particles import PARTICLE_SETS, REDUCED_SETS  # noqa: E402
L = (1e-4, 10.0)
PARAMS = ParamSet("dem", [
    Param("particles", "light", "-", "particle set: light (75 um, 2500 kg/m3) or heavy (400 um, 5000 kg/m3)",
          choices=REDUCED_SETS),
    Param("n", 1000, "-", "number of particles (thesis 500-1500)", (1, 200000)),
    Param("rpm", 5000.0, "rpm", "rotor speed (positive: about +z)", (100.0, 20000.0)),
    Param("t_end", 0.005, "s", "simulated time (thesis 1-2 s)", (1e-6, 100.0)),
    Param("frame", "rotor", "-", "rotor: static walls in the rotor's frame (fix frame/rotating); lab: the rotor "
          "mesh turns", choices=("rotor", "lab")),
    Param("walls", "analytic", "-", "analytic: casing, inner cylinder and blades as exact cylinders in one fix "
          "wall/analytic (rotor frame: still, the casing's surface turning at -W; lab: the rotor's turning "
          "rigidly); rotor frame only: primitive (blades and inner cylinder as wall/gran cylinders, the casing a "
          "mesh) or mesh (the lab frame's tessellated walls, static); the lab frame's default is the rotor mesh "
          "turned by move/mesh", choices=("analytic", "primitive", "mesh")),
    Param("outer_radius", 0.075, "m", "casing radius (table 3.1)", L),
    Param("inner_radius", 0.015, "m", "inner cylinder radius (table 3.1)", L),
    Param("depth", 0.004, "m", "axial length of the periodic slab", L),
    Param("n_blades", 6, "-", "number of blades", (1, 24)),
    Param("blade_tip_gap", 0.003, "m", "gap between the blade tips and the casing", L),
    Param("blade_cylinder_radius", -1.0, "m", "radius of the three cylinders of a blade (-1: each overlapping the "
          "next by a third of its diameter over the span)", (-1.0, 10.0)),
    Param("exit_from_deg", 80.0, "deg", "exit arc on the casing, from (lab angle about +z from +x)", (-360.0, 360.0)),
    Param("exit_to_deg", 100.0, "deg", "exit arc on the casing, to (lab angle)", (-360.0, 360.0)),
    Param("v_init", 1.0, "m/s", "half range of the random start velocities (zero net momentum)", (0.0, 1000.0)),
    Param("seed", 1, "-", "random seed of the start", (1, 2 ** 31 - 1)),
    Param("dumps", 50, "-", "particle dumps over the run", (1, 100000)),
    Param("air_field", "none", "-", "air drag from a finished air field: a run folder of ./Allrun air (its cfd/ and "
          "mesh/), by name under the runs folder or a path; none: no air, no drag fix", kind=str),
    Param("air_z", -1.0, "m", "air_field: the lab z of the field's plane the slab takes its air from (-1: the "
          "field's mid-depth)", (-1.0, 100.0)),
    Param("contact_samples", 100, "-", "samples of every contact's force, overlap and branch vector over the run "
          "(compute pair/gran/local and, with walls=mesh, wall/gran/local; 0: none)", (0, 100000)),
    Param("restart_every", 100000, "-", "steps between LIGGGHTS restart files (a rerun after a kill continues "
          "from the latest)", (100, 10 ** 9)),
    Param("skin", 0.001, "m", "neighbour-list skin (at least 2 d is used): the mesh walls' lists are rebuilt when "
          "a particle has moved skin/2, and cost per step in proportion to it (tests/bench/history.md)", (1e-5, 0.01)),
])
DEFAULTS = PARAMS.defaults()


def omega(p):
    return 2 * math.pi * p["rpm"] / 60


def cylinder_radius(p):
    """The blade cylinders' radius: given, or the one at which three cylinders from the
    inner cylinder to the tip overlap by a third of their diameter (centres 4/3 r apart):
    r = 3 (r_tip - R_inner) / 14."""
    if p["blade_cylinder_radius"] > 0:
        return p["blade_cylinder_radius"]
    return 3 * (p["outer_radius"] - p["blade_tip_gap"] - p["inner_radius"]) / 14


def blade_cylinders(p):
    """(x, y) of the three overlapping cylinders of each blade at t = 0: blade k along the
    angle 2 pi k / n, cylinders centred from the inner cylinder to the tip, each
    overlapping the next by a third of its diameter (thesis: 'three overlapping
    cylinders along the radius')."""
    rb = cylinder_radius(p)
    r_tip = p["outer_radius"] - p["blade_tip_gap"]
    r0, r1 = p["inner_radius"] + rb, r_tip - rb          # first and last centre
    out = []
    for k in range(p["n_blades"]):
        a = 2 * math.pi * k / p["n_blades"]
        for j in range(3):
            r = r0 + (r1 - r0) * j / 2
            out.append((r * math.cos(a), r * math.sin(a)))
    return out


def air_source(p):
    """None, or {case, mesh, geo, air, z}: the air field of p['air_field'] (a run folder of
    ./Allrun air, by name under $DRYCOAT_RUNS or ~/drycoat-runs, or a path), converged, its
    rotor speed and casing radius those of the scene (the rotor speed is the air stage's: a
    different rpm is refused, naming both), and the plane z the slab samples."""
    if p["air_field"] == "none":
        return None
    from drycoat.aircache import air_run_folder
    run = air_run_folder(p["air_field"])
    case, mesh = os.path.join(run, "cfd"), os.path.join(run, "mesh")
    conv = os.path.join(case, "convergence.json")
    if not (os.path.isdir(case) and os.path.exists(os.path.join(mesh, "geometry.json"))):
        raise ParamError(f"air_field={p['air_field']}: {run} is not the folder of a finished ./Allrun air run "
                         "(no cfd/ and mesh/geometry.json)")
    if not os.path.exists(conv) or read_json(conv).get("status") != "converged":
        raise ParamError(f"air_field={p['air_field']}: the air field {case} has not converged (or not finished)")
    from drycoat import airflow
    air = airflow.case_air(case)
    geo = read_json(os.path.join(mesh, "geometry.json"))
    if abs(air["rpm"] - p["rpm"]) > 1e-6 * abs(p["rpm"]):
        raise ParamError(f"rpm={p['rpm']:g}: the air field {p['air_field']} turns at {air['rpm']:g} rpm (its "
                         f"MRFProperties); give rpm={air['rpm']:g} or a field made at {p['rpm']:g} rpm")
    rc = geo["regions"]["casing_radius"]
    if abs(rc - p["outer_radius"]) > 0.01 * p["outer_radius"]:
        raise ParamError(f"outer_radius={p['outer_radius']:g}: the air field {p['air_field']} has a casing of "
                         f"radius {rc:g} m (more than 1 % apart)")
    gp = geo.get("params", {})
    if gp.get("n_blades", p["n_blades"]) != p["n_blades"] or abs(gp.get("blade_start_angle_deg", 0.0)) > 1e-9:
        raise ParamError(f"air_field={p['air_field']}: its rotor has {gp.get('n_blades')} blades starting at "
                         f"{gp.get('blade_start_angle_deg')} deg; the scene's {p['n_blades']} blades start at 0 deg "
                         "(the field's frozen blade wakes would not sit behind the DEM's blades)")
    z = p["air_z"] if p["air_z"] >= 0 else 0.5 * geo["regions"]["chamber_depth"]
    return {"case": os.path.abspath(case), "mesh": os.path.abspath(mesh), "geo": geo, "air": air, "z": z}


def field_stamp(src):
    """A fingerprint of an air field (its convergence record), or None without air."""
    if not src:
        return None
    import hashlib
    with open(os.path.join(src["case"], "convergence.json"), "rb") as f:
        return hashlib.sha1(f.read()).hexdigest()[:16]


def check(p):
    """Geometry that can be built, a time step the contacts resolve, and an air field (if
    one is given) of the scene's rotor speed and casing."""
    rb, Ri, Ro = cylinder_radius(p), p["inner_radius"], p["outer_radius"]
    d = PARTICLE_SETS[p["particles"]][0]
    if Ri >= Ro - 4 * d:
        raise ParamError(f"inner_radius={Ri}: must be below outer_radius={Ro} by more than 4 particle diameters")
    r_tip = Ro - p["blade_tip_gap"]
    if not Ri + 2 * rb < r_tip:
        raise ParamError(f"blade_cylinder_radius={rb}: the blade (inner_radius + 2 x radius .. tip at "
                         f"{r_tip:.4g} m) does not fit; lower it or blade_tip_gap")
    spacing = (r_tip - Ri - 2 * rb) / 2
    if spacing > 4 * rb / 3 * 1.000001:
        raise ParamError(f"blade_cylinder_radius={rb}: three cylinders of this radius do not overlap over the "
                         f"span (centres {spacing:.4g} m apart); at least {0.75 * spacing:.4g} m")
    if p["blade_tip_gap"] < 2 * d:
        raise ParamError(f"blade_tip_gap={p['blade_tip_gap']}: at least two particle diameters ({2 * d:.3g} m)")
    if p["depth"] < 2 * d:
        raise ParamError(f"depth={p['depth']}: at least two particle diameters ({2 * d:.3g} m)")
    if not p["exit_from_deg"] < p["exit_to_deg"] <= p["exit_from_deg"] + 360:
        raise ParamError(f"exit_to_deg={p['exit_to_deg']}: must lie in (exit_from_deg, exit_from_deg + 360]")
    # the particles fit: a third of the free area's random packing
    free = math.pi * (Ro ** 2 - Ri ** 2) - 3 * p["n_blades"] * math.pi * rb ** 2
    cap = int(0.3 * free * p["depth"] / (math.pi * d ** 3 / 6 * 1.9))
    if p["n"] > cap:
        raise ParamError(f"n={p['n']}: {p['n']} particles of {d:.3g} m do not fit the chamber's slab at the start "
                         f"(room for about {cap}); lower n or raise depth")
    c = contacts.PARAMS.defaults() | {k: p[k] for k in contacts.PARAMS.names() if k in p}
    dt = time_step(p, c)
    pairs = contacts.contact_pairs(c, [PARTICLE_SETS[p["particles"]]])
    contacts.check_time_step(dt, pairs)
    v = omega(p) * p["outer_radius"]
    contacts.check_wall_impact(c, [q for q in pairs if q.wall][0], v, d,
                               f"meeting the casing at {v:.1f} m/s (the rotor's speed there)", "wall",
                               " (the thesis' 2000 N/m is soft for heavy particles at tip speed)")
    # a particle thrown off a blade tip meets the casing at up to (1 + e) x the tip speed: beyond
    # d/2 its centre crosses a mesh wall and it is lost (measured: 500 light particles, 8000 rpm,
    # kn 2000, at 1.1 ms; 10000 rpm, kn 5000, within 2.5 ms). Exact walls (walls=analytic) know
    # their side and cannot be passed: there it is a warning (the overlap is recorded)
    v_reb, ov_reb, kn_reb = rebound_impact(p, c)
    if ov_reb > 0.5 and p["walls"] != "analytic":
        raise ParamError(f"kn={c['kn']:g}: a particle thrown off a blade tip at (1 + e) x the tip speed = "
                         f"{v_reb:.1f} m/s would overlap the casing by {ov_reb:.2f} d and can pass through a mesh "
                         f"wall (walls={p['walls']}): kn >= {math.ceil(kn_reb):.0f} N/m keeps it below d/2, or "
                         "walls=analytic (exact walls cannot be passed)")
    air_source(p)
    return p


def kn_needed(p, c):
    """(kn for walls=analytic, kn for mesh walls): the least kn check() accepts for the scene
    p with contacts c, Walton-Braun (the direct impact at the casing's speed, and the rebound
    off a blade tip at (1 + e) x the tip speed)."""
    d = PARTICLE_SETS[p["particles"]][0]
    wall = wall_pair(p, c)
    direct = contacts.kn_for_speed(c, wall, omega(p) * p["outer_radius"], d)
    return direct, max(direct, rebound_impact(p, c)[2])


def wall_pair(p, c):
    """The particle-wall contact pair of the scene's particle set."""
    return contacts.wall_pair(c, PARTICLE_SETS[p["particles"]])


def tip_overlap(p, c):
    """(largest overlap / d, speed): a head-on impact on a wall at the casing's speed in the
    rotor frame, W R_out, the fastest direct wall contact of the scene."""
    v = omega(p) * p["outer_radius"]
    return contacts.max_overlap(wall_pair(p, c), v) / PARTICLE_SETS[p["particles"]][0], v


def rebound_impact(p, c):
    """contacts.rebound_impact at the blade tip's speed W (R_out - tip gap)."""
    return contacts.rebound_impact(c, wall_pair(p, c), omega(p) * (p["outer_radius"] - p["blade_tip_gap"]),
                                   PARTICLE_SETS[p["particles"]][0])


def time_step(p, c):
    d, rho = PARTICLE_SETS[p["particles"]]
    return contacts.thesis_time_step(contacts.sphere_mass(d, rho), c["kn"], c["restitution"], c["steps_per_collision"])


def cylinder_strip(cx, cy, r, z0, z1, nseg, outward=True, hidden_by=()):
    """Triangles of a cylinder's side (axis z) from z0 to z1: (points, triangles). A facet
    whose chord lies inside one of the discs hidden_by [(x, y, radius)] is left out: no
    particle can reach it, and near the crease of two overlapping cylinders it would give
    contacts with a surface inside the rotor. For the rotor's other (tessellated) cylinders
    give the radius of their polygon's inscribed circle, r cos(pi / nseg): a chord inside
    it is inside the polygon, so leaving it out opens no gap."""
    def inside(x, y):
        return any(math.hypot(x - hx, y - hy) < hr for hx, hy, hr in hidden_by)
    pts, tris = [], []
    for k in range(nseg):
        a0, a1 = 2 * math.pi * k / nseg, 2 * math.pi * (k + 1) / nseg
        e0, e1 = (cx + r * math.cos(a0), cy + r * math.sin(a0)), (cx + r * math.cos(a1), cy + r * math.sin(a1))
        if inside(*e0) and inside(*e1):     # a disc is convex: the whole chord is inside it
            continue
        i = len(pts)
        pts += [(*e0, z0), (*e1, z0), (*e1, z1), (*e0, z1)]
        tris += [(i, i + 1, i + 2), (i, i + 2, i + 3)] if outward else [(i, i + 2, i + 1), (i, i + 3, i + 2)]
    return pts, tris


def write_walls(out, p):
    """rotor.stl (inner cylinder + blade cylinders) and casing.stl, spanning the slab's
    depth exactly (the periodic box's z range): LIGGGHTS keeps a mesh of the full
    periodic length. Chords short against the particles' paths: 64 segments on the inner
    cylinder, 48 per blade cylinder (chords 26 um off the 12 mm cylinders), 180 on the casing;
    the rotor's facets hidden inside its other cylinders left out (cylinder_strip)."""
    import meshio
    import numpy as np
    D = p["depth"]
    rb = cylinder_radius(p)
    discs = [(0.0, 0.0, p["inner_radius"], 64)] + [(x, y, rb, 48) for x, y in blade_cylinders(p)]
    inscribed = [(x, y, r * math.cos(math.pi / n)) for x, y, r, n in discs]
    parts = [cylinder_strip(x, y, r, 0, D, n, hidden_by=inscribed[:k] + inscribed[k + 1:])
             for k, (x, y, r, n) in enumerate(discs)]
    for name, pieces in (("rotor", parts), ("casing", [cylinder_strip(0, 0, p["outer_radius"], 0, D, 180, False)])):
        pts, tris = [], []
        for q, t in pieces:
            off = len(pts)
            pts += q
            tris += [(a + off, b + off, c + off) for a, b, c in t]
        with atomic_path(os.path.join(out, f"{name}.stl")) as tmp:
            meshio.write(tmp, meshio.Mesh(np.array(pts), [("triangle", np.array(tris))]), file_format="stl",
                         binary=False)


def start_state(p, rng):
    """Random positions in the slab without overlaps (particles, walls), random velocities
    uniform in +-v_init with the mean removed (zero net momentum), no spin. Lab frame,
    t = 0 (the frames coincide)."""
    d, _ = PARTICLE_SETS[p["particles"]]
    r = d / 2
    Ri, Ro, D = p["inner_radius"], p["outer_radius"], p["depth"]
    blades = blade_cylinders(p)
    rb = cylinder_radius(p)
    h = 1.05 * d
    cells, pts = {}, []
    tries = 0
    while len(pts) < p["n"]:
        tries += 1
        if tries > 2000 * p["n"]:
            raise ParamError(f"n={p['n']}: could place only {len(pts)} particles without overlaps")
        rr = math.sqrt(rng.uniform((Ri + 1.05 * r) ** 2, (Ro - 1.05 * r) ** 2))
        a = rng.uniform(0, 2 * math.pi)
        x, y, z = rr * math.cos(a), rr * math.sin(a), rng.uniform(0, D)
        if any((x - bx) ** 2 + (y - by) ** 2 < (rb + 1.05 * r) ** 2 for bx, by in blades):
            continue
        key = (int(x // h), int(y // h), int(z // h))
        nz = max(1, int(D // h))
        near = []
        for i in (-1, 0, 1):
            for j in (-1, 0, 1):
                for k in (-1, 0, 1):
                    near += cells.get((key[0] + i, key[1] + j, (key[2] + k) % nz), [])
        ok = True
        for (qx, qy, qz) in near:
            dz = abs(z - qz)
            dz = min(dz, D - dz)                       # periodic in z
            if (x - qx) ** 2 + (y - qy) ** 2 + dz ** 2 < h * h:
                ok = False
                break
        if ok:
            pts.append((x, y, z))
            cells.setdefault((key[0], key[1], key[2] % nz), []).append((x, y, z))
    v = [[rng.uniform(-p["v_init"], p["v_init"]) for _ in range(3)] for _ in pts]
    mean = [sum(c[i] for c in v) / len(v) for i in range(3)]
    v = [[c[i] - mean[i] for i in range(3)] for c in v]
    return pts, v


def write_data(path, p, pts, v):
    """The start state as a LIGGGHTS data file. In the rotor frame the velocities are
    relative to it: v - W x r, spin -W (the particles do not spin in the lab)."""
    d, rho = PARTICLE_SETS[p["particles"]]
    w = omega(p) if p["frame"] == "rotor" else 0.0
    R = 1.05 * p["outer_radius"]
    with atomic_open(path) as f:
        f.write(f"drycoat reduced hybridizer start\n\n{len(pts)} atoms\n2 atom types\n\n"
                f"{-R:.9g} {R:.9g} xlo xhi\n{-R:.9g} {R:.9g} ylo yhi\n0 {p['depth']:.9g} zlo zhi\n\nAtoms\n\n")
        for i, (x, y, z) in enumerate(pts, 1):
            f.write(f"{i} 1 {d:.9g} {rho:.9g} {x:.15g} {y:.15g} {z:.15g}\n")
        f.write("\nVelocities\n\n")
        for i, ((x, y, _), (vx, vy, vz)) in enumerate(zip(pts, v), 1):
            f.write(f"{i} {vx + w * y:.15g} {vy - w * x:.15g} {vz:.15g} 0 0 {-w:.15g}\n")


def analytic_walls(p):
    """The walls as fix wall/analytic words (coupling/liggghts/fix_wall_analytic.md), all of the
    wall type: the casing (particles inside), the inner cylinder and each blade cylinder
    (particles outside). Rotor frame: all still, the casing's surface turning at -W; lab: the
    casing still, the rotor's cylinders turning rigidly at W (at their t = 0 places at t = 0)."""
    W = omega(p)
    rotor = p["frame"] == "rotor"
    casing = f"zcylinder {p['outer_radius']:.12g} 0 0 inside" + (f" omega {-W:.12g}" if rotor else "")
    turn = "" if rotor else f" rotate {W:.12g}"
    words = [casing, f"zcylinder {p['inner_radius']:.12g} 0 0 outside{turn}"]
    rb = cylinder_radius(p)
    words += [f"zcylinder {rb:.12g} {x:.12g} {y:.12g} outside{turn}" for x, y in blade_cylinders(p)]
    return " ".join(words)


def input_script(p, c, dt, nsteps, every, resume=None):
    """The LIGGGHTS input. Walls are wall/gran fixes with store_force (fix contact/events
    tells particle-wall contacts by the stored force): the casing (a mesh, its surface
    moving at -W in the rotor frame, still in the lab), and the rotor: in the rotor frame
    one primitive cylinder per blade cylinder and the inner cylinder (walls=primitive) or
    the static rotor mesh (walls=mesh); in the lab the rotor mesh turned by move/mesh."""
    d, rho = PARTICLE_SETS[p["particles"]]
    W = omega(p)
    rotor_frame = p["frame"] == "rotor"

    def wall(fid, walls):      # store_force before the model's settings (LIGGGHTS' keyword order)
        return contacts.wall_fix(c, fid, walls + " store_force yes")
    lines = [f"# drycoat reduced hybridizer (thesis ch. 3), frame {p['frame']}, written by dem/reduced_chamber.py",
             "atom_style      granular", "atom_modify     map array sort 0 0", "boundary        f f p",
             "newton          off", "communicate     single vel yes", "units           si",
             # skin: at tens of m/s past the casing a particle crosses a small skin in ~10^2
             # steps, and rebuilding the mesh neighbour lists dominates (159 builds and 59 % of
             # the time at 0.15 mm); a large one makes every step's wall search longer. 1000
             # light particles, 20150 steps, rotor frame: 4.15 s at 0.5 mm (80 builds), 2.86 s
             # at 1 mm (40), 3.70 s at 2 mm (20)
             f"read_restart    {resume}" if resume else "read_data       initial.data",
             f"neighbor        {max(2 * d, p['skin']):.6g} bin",
             "neigh_modify    delay 0"]
    lines += contacts.input_lines(c, [(d, rho)])
    lines.append(f"timestep        {dt:.9g}")
    walls = []
    src = air_source(p)
    # air drag (fix air/drag, before frame/rotating: its implicit Coriolis includes the forces
    # added before it): the field's MRF rotor zone stands still in the rotor frame, the stator
    # part turns at -W; the slab samples the field's plane z = air_z
    drag = [] if src is None else [
        f"fix             drag all air/drag field {src['case']} interpolation linear frame mrf z_plane {src['z']:.12g}"
        + (" frame_fix frame" if rotor_frame else "")]
    if rotor_frame and p["walls"] == "analytic":
        lines.append(contacts.analytic_wall_fix(c, "w_walls", analytic_walls(p)))
        walls.append("w_walls")
        lines += drag + ["fix             integr all nve/sphere",
                         f"fix             frame all frame/rotating omega constant {W:.12g} gravity {GRAVITY:g} 0 -1 0"]
    elif rotor_frame:
        lines.append(f"fix             casing all mesh/surface file casing.stl type 2 surface_ang_vel origin 0 0 0 "
                     f"axis 0 0 1 omega {-W:.12g}")
        if p["walls"] == "primitive":
            lines.append(wall("w_casing", "mesh n_meshes 1 meshes casing"))
            walls.append("w_casing")
            lines.append(wall("w_inner", f"primitive type 2 zcylinder {p['inner_radius']:.12g} 0 0"))
            walls.append("w_inner")
            rb = cylinder_radius(p)
            for k, (x, y) in enumerate(blade_cylinders(p)):
                lines.append(wall(f"w_blade{k}", f"primitive type 2 zcylinder {rb:.12g} {x:.12g} {y:.12g}"))
                walls.append(f"w_blade{k}")
        else:                  # LIGGGHTS takes one mesh wall fix: casing and rotor together
            lines.append("fix             rotor all mesh/surface file rotor.stl type 2")
            lines.append(wall("w_mesh", "mesh n_meshes 2 meshes casing rotor"))
            walls.append("w_mesh")
        lines += drag + ["fix             integr all nve/sphere",
                         f"fix             frame all frame/rotating omega constant {W:.12g} gravity {GRAVITY:g} 0 -1 0"]
    elif p["walls"] == "analytic":      # lab frame, the rotor's exact cylinders turning
        lines += [f"fix             grav all gravity {GRAVITY:g} vector 0 -1 0",
                  contacts.analytic_wall_fix(c, "w_walls", analytic_walls(p))]
        lines += drag + ["fix             integr all nve/sphere"]
        walls += ["w_walls"]
    else:
        lines += [f"fix             grav all gravity {GRAVITY:g} vector 0 -1 0",
                  "fix             casing all mesh/surface file casing.stl type 2",
                  "fix             rotor all mesh/surface file rotor.stl type 2",
                  wall("w_mesh", "mesh n_meshes 2 meshes casing rotor"),
                  "fix             spin all move/mesh mesh rotor rotate origin 0 0 0 axis 0 0 1 "
                  f"period {2 * math.pi / W:.12g}"]
        lines += drag + ["fix             integr all nve/sphere"]
        walls += ["w_mesh"]
    # the exit's re-entry points avoid the blades: the first blade cylinders meet the inner
    # cylinder, and a particle put inside one was pushed out at up to 4.7 x the tip speed
    # (exact walls) or sat inside the blade (mesh walls). The walls' shape is the fix
    # wall/analytic's; with mesh walls an inactive one (an empty group) gives it
    if p["walls"] != "analytic":
        lines += ["region          r_nowhere block 1e3 1.1e3 1e3 1.1e3 1e3 1.1e3 units box",   # outside the box
                  "group           no_particles region r_nowhere",
                  contacts.analytic_wall_fix(c, "w_shape", analytic_walls(p), group="no_particles")]
    shape = "w_walls" if p["walls"] == "analytic" else "w_shape"
    lines += [f"fix             exit all exit/zone outer {p['outer_radius']:.12g} arc {p['exit_from_deg']:.9g} "
              f"{p['exit_to_deg']:.9g} inner {p['inner_radius']:.12g} zrange 0 {p['depth']:.12g} "
              f"frame_omega {W if rotor_frame else 0.0:.12g} seed {p['seed']} avoid {shape}",
              f"fix             events all contact/events walls {' '.join(walls)}",
              # the turning walls: the rotor in the lab, the casing (at -W) in the rotor frame
              contacts.speed_watch_line(wall_pair(p, c), d, -W if rotor_frame else W,
                                        None if rotor_frame else p["outer_radius"] - p["blade_tip_gap"] + d),
              "compute         ke all ke",
              "thermo_style    custom step time atoms c_ke f_exit[2] f_events[3] f_events[4] f_events[7] f_events[8] "
              "f_fast[1] f_fast[5] cpu",
              f"thermo          {max(100, min(10000, nsteps // 100))}", "thermo_modify   lost error norm no flush yes",
              f"dump            out all custom {every} dump.chamber id type radius mass x y z vx vy vz "
              "omegax omegay omegaz f_events[1] f_events[2] f_events[3] f_exit",
              "dump_modify     out sort id" + (" append yes" if resume else ""),
              ] + contact_sampling(p, nsteps, resume) + [
              *liggghts_run.restart_lines(p['restart_every'], "run"), f"run             {nsteps} upto"]
    return "\n".join(lines) + "\n"


CONTACT_COLUMNS = ("x1 y1 z1 x2 y2 z2 id1 id2 id3 fnx fny fnz ftx fty ftz delta").split()
CONTACT_DUMPS = ("dump.contacts_pp", "dump.contacts_pw")
# dump.contacts_pw of walls=analytic: per particle in contact, its wall force split (sums over
# its walls) and its largest wall overlap
ANALYTIC_PW_COLUMNS = ("id x y z f_w_walls[1] f_w_walls[2] f_w_walls[3] f_w_walls[4] f_w_walls[5] f_w_walls[6] "
                       "f_w_walls[7]").split()


def contact_every(p, nsteps):
    return max(1, nsteps // p["contact_samples"]) if p["contact_samples"] > 0 else 0


def contact_sampling(p, nsteps, resume=None):
    """Every contact's force every contact_every steps (chamber_zones.py: mean normal and
    tangential forces, the contact virial): LIGGGHTS' compute pair/gran/local (pairs:
    positions of both, ids, normal and tangential force on the first, overlap) and
    wall/gran/local (contact point and particle position, mesh/triangle/particle ids, the
    same forces), which reports mesh walls of one wall/gran fix only -- walls=mesh, whose
    casing and rotor are one fix; with primitive walls only the pairs are sampled. With
    walls=analytic the wall contacts are fix wall/analytic's per-atom output (the particles
    in contact: id, position, normal and tangential force, overlap; ANALYTIC_PW_COLUMNS)."""
    every = contact_every(p, nsteps)
    if p["walls"] == "analytic":
        lines = contact_sampling_lines(every, False, resume)
        if every:
            lines += ["variable        w_touch atom f_w_walls_sample[7]",
                      f"dump            cpw all custom {every} {CONTACT_DUMPS[1]} " + " ".join(ANALYTIC_PW_COLUMNS),
                      "dump_modify     cpw thresh v_w_touch > 0" + (" append yes" if resume else "")]
        return lines
    return contact_sampling_lines(every, p["frame"] == "lab" or p["walls"] == "mesh", resume)


def contact_dumps(p, nsteps):
    """The contact sample files a run writes (contact_sampling): none without samples; the
    wall contacts' too except with primitive walls in the rotor frame."""
    if not contact_every(p, nsteps):
        return []
    pw = p["walls"] != "primitive" or p["frame"] == "lab"
    return [CONTACT_DUMPS[0]] + ([CONTACT_DUMPS[1]] if pw else [])


def contact_sampling_lines(every, mesh_walls, resume=None):
    """contact_sampling's lines for a sample every `every` steps (0: none); the wall
    contacts only with mesh_walls (dem/pipe.py uses it too)."""
    if not every:
        return []
    out = []
    for cid, style, path in (("cpp", "pair/gran/local", CONTACT_DUMPS[0]),
                             ("cpw", "wall/gran/local", CONTACT_DUMPS[1])):
        if style == "wall/gran/local" and not mesh_walls:
            continue
        out += [f"compute         {cid} all {style} pos id force_normal force_tangential delta",
                f"dump            {cid} all local {every} {path} "
                + " ".join(f"c_{cid}[{k}]" for k in range(1, len(CONTACT_COLUMNS) + 1))]
        if resume:
            out.append(f"dump_modify     {cid} append yes")
    return out


def main(argv=None):
    ap = argparse.ArgumentParser(description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter)
    ap.add_argument("--out", required=True)
    ap.add_argument("params", nargs="*")
    a = ap.parse_args(argv)
    mine = [x for x in a.params if x.partition("=")[0] in PARAMS]
    theirs = [x for x in a.params if x.partition("=")[0] not in PARAMS]
    try:
        p = PARAMS.parse(mine)
        c = contacts.PARAMS.parse(theirs)
        check(dict(p, **c))
    except ParamError as e:
        print(f"reduced_chamber: {e}", file=sys.stderr)
        return 2
    regions = None
    src = air_source(p) if p["air_field"] != "none" else None
    if src:                            # Inner / Middle / Blade from the field's speed profile, before the run
        from drycoat import air_regions
        try:
            regions = air_regions.radial_regions(src["case"], src["z"], p["inner_radius"],
                                                 p["outer_radius"] - p["blade_tip_gap"])
        except ValueError as e:
            print(f"reduced_chamber: air_field={p['air_field']}: {e}", file=sys.stderr)
            return 2
    os.makedirs(a.out, exist_ok=True)
    dt = time_step(p, c)
    nsteps = max(1, int(round(p["t_end"] / dt)))
    every = max(1, nsteps // p["dumps"])
    nsteps = every * max(1, nsteps // every)   # the last dump is the run's last step (its event counts are the run's)
    write_walls(a.out, p)
    pts, v = start_state(p, random.Random(p["seed"]))
    write_data(os.path.join(a.out, "initial.data"), p, pts, v)
    with atomic_open(os.path.join(a.out, "in.chamber")) as f:
        f.write(input_script(p, c, dt, nsteps, every))
    d = PARTICLE_SETS[p["particles"]][0]
    ov, vc = tip_overlap(p, c)
    print(f"reduced_chamber: {p['n']} {p['particles']} particles ({d:.3g} m), {p['rpm']:g} rpm, frame {p['frame']}, "
          f"dt = {dt:.3g} s (thesis eq. 3.1, n = {c['steps_per_collision']}), {nsteps} steps; an impact on a wall at "
          f"{vc:.1f} m/s overlaps by {ov:.3f} d", flush=True)
    v_reb, ov_reb, kn_reb = rebound_impact(p, c)
    if contacts.rebound_warning(c, v_reb, ov_reb, kn_reb):
        print("reduced_chamber: " + contacts.rebound_warning(c, v_reb, ov_reb, kn_reb), flush=True)
    rc, wall, restarted = liggghts_run.run_phase(a.out, "run", lambda resume: input_script(p, c, dt, nsteps, every,
                                                                                        resume),
                                                 ["dump.chamber"] + contact_dumps(p, nsteps),
                                                 nsteps, p["n"], dt, 1, DRIVER)
    log = read_text(os.path.join(a.out, "log.liggghts.run"), errors="replace")
    loops = liggghts_run.loop_times(log)
    fast = contacts.fastest_particle(log, c, wall_pair(p, c), d, omega(p) * (p["outer_radius"] - p["blade_tip_gap"]))
    rec = {"params": p, "fastest": fast, "contacts": c, "dt": dt, "nsteps": nsteps, "dump_every": every, "wall_s": wall,
           "loop_s": loops, "omega_rad_per_s": omega(p), "exit_code": rc, "restarted_from_step": restarted,
           # the steps of the last LIGGGHTS run (from its restart step, if it continued one)
           "particle_steps_per_s": p["n"] * (nsteps - (restarted or 0)) / sum(loops) if loops and sum(loops) > 0
           else None,
           "blade_cylinders": blade_cylinders(p), "blade_cylinder_radius": cylinder_radius(p),
           "tip_speed_overlap_over_d": ov, "casing_speed_m_per_s": vc,
           "rebound_speed_m_per_s": v_reb, "rebound_overlap_over_d": ov_reb}
    if src:
        rec["radial_regions"] = regions
        rec["air"] = {"case": src["case"], "z_plane": src["z"], "rpm": src["air"]["rpm"],
                      "geometry_id": src["geo"]["geometry_id"], "field_stamp": field_stamp(src)}
        m = [ln for ln in log.splitlines() if ln.startswith("fix air/drag summary:")]
        rec["air"]["summary"] = m[-1] if m else None
    write_json_atomic(os.path.join(a.out, "chamber.json"), rec, indent=1)
    if rc != 0 or "ERROR" in log:
        print("reduced_chamber: " + liggghts_run.failure_message(rc, log,
                                                                 contacts.lost_particle_message(log, kn_reb, c["kn"]),
                                                                 os.path.join(a.out, "log.liggghts.run")),
              file=sys.stderr)
        return 3
    if contacts.fastest_warning(fast):
        print("reduced_chamber: " + contacts.fastest_warning(fast), flush=True)
    print(f"reduced_chamber: done in {wall:.0f} s ({rec['particle_steps_per_s']:.3g} particle-steps/s)")
    return 0


if __name__ == "__main__":
    sys.exit(run_stage(main))
