#!/usr/bin/python3
"""Particles in the hybridizer chamber: LIGGGHTS (drycoat-liggghts) with the rotor STL
turning at the air field's rotor speed and fix air/drag sampling the converged OpenFOAM
case (one-way coupling). The walls are the STL files of the same Gmsh model as the CFD
mesh; the input script `in.chamber` is written here, from one place (no template).

One owner per quantity (PHYSICS.md section 2): the rotor speed and sense come from the
case's constant/MRFProperties, the air's density and viscosity from its
transportProperties (read there by fix air/drag); the simulation box, the start zones
and the radial zones from the geometry record of the mesh folder. A field made on
another geometry than the walls is refused, naming both.

Usage: chamber.py --mesh MESH_DIR --case CFD_CASE --out DIR [n=200 d_p=75e-6 rho_p=2500 ...]
Writes in.chamber, atoms.in, dump.chamber (id x y z vx vy vz), log.liggghts, chamber.json.
"""
import argparse
import json
import math
import os
import sys

from drycoat.params import Param, ParamError, ParamSet
from drycoat import contacts
from drycoat.constants import GRAVITY
from drycoat.particles import PARTICLE_SETS
from drycoat import liggghts_run
from drycoat.fileio import atomic_open, read_text, run_stage, write_json_atomic
ROOT = os.path.dirname(os.path.dirname(os.path.abspath(__file__)))

DRIVER = liggghts_run.driver_path()
CORES = os.cpu_count() or 1

PARAMS = ParamSet("dem", [
    Param("n", 200, "-", "number of particles", (1, 10 ** 6)),
    Param("d_p", PARTICLE_SETS["light"][0], "m", "particle diameter", (1e-6, 5e-3)),
    Param("rho_p", PARTICLE_SETS["light"][1], "kg/m3", "particle density", (10.0, 30000.0)),
    Param("t_end", 0.01, "s", "simulated time", (1e-6, 100.0)),
    Param("dt", -1.0, "s", "DEM time step (-1: thesis eq. 3.1 from the contacts; a given one must resolve the "
          "stiffest contact in 10 steps)", (-1.0, 1e-3)),
    Param("seed", 1, "-", "random seed of the start positions", (0, 2 ** 31 - 1)),
    Param("drag", 1, "-", "1: air drag from the field (fix air/drag); 0: no drag fix, no air", (0, 1)),
    Param("interpolation", "linear", "-", "how the field is sampled at a particle",
          choices=("nearest", "cell", "linear")),
    Param("frame", "mrf", "-", "how the frozen MRF field turns with the rotor",
          choices=("mrf", "stationary", "sector")),
    Param("dem_nprocs", 1, "-", "MPI ranks of LIGGGHTS (at most the cores)", (1, CORES)),
    Param("dumps", 20, "-", "number of particle dumps over the run", (1, 10000)),
    Param("start", "hub", "-", "start zone of the geometry record (regions.dem_start): hub (in front of the hub), "
          "front_gap, chamber (all of it but the rotor)", choices=("hub", "front_gap", "chamber")),
    Param("walls", "cfd", "-", "DEM walls: the CFD's surface mesh (rotor.stl, chamber.stl of the mesh stage) or a "
          "coarser tessellation of the same Gmsh model for the DEM (dem: rotor_dem.stl, chamber_dem.stl, written "
          "here)", choices=("cfd", "dem")),
    Param("dem_wall_size", 0.5, "-", "walls=dem: largest triangle, relative to the casing radius", (0.01, 2.0)),
    Param("dem_wall_segments", 36, "-", "walls=dem: segments of the casing's circles (curved surfaces: at least a "
          "third of it per full circle)", (8, 720)),
    Param("restart_every", 100000, "-", "steps between LIGGGHTS restart files (a rerun after a kill continues "
          "from the latest)", (100, 10 ** 9)),
    Param("speed_bound", 3.0, "-", "the fastest particle expected, in tip speeds: the worst head-on wall impact "
          "warned about before the run (measured on original-size, fix speed/max: 2.35 at 5000 rpm, 2.45-2.83 at "
          "10000; PHYSICS.md section 4)", (1.0, 20.0)),
    Param("kn_rule", "given", "-", "given: kn as given; tunnel: kn raised (if needed) to the smallest value, rounded "
          "up to 2 digits, at which a head-on wall impact at speed_bound x tip speed overlaps d/2",
          choices=("given", "tunnel")),
])
DEFAULTS = PARAMS.defaults()

# Contacts: dem/contacts.py (the thesis' Walton-Braun spring by default, PHYSICS.md section
# 4): particles type 1, the walls (rotor and chamber meshes) type 2.


def parse_params(pairs):
    """The stage's own parameters and the contacts' (contacts.PARAMS), as one dict."""
    mine = [x for x in pairs if x.partition("=")[0] not in contacts.PARAMS]
    theirs = [x for x in pairs if x.partition("=")[0] in contacts.PARAMS]
    return dict(PARAMS.parse(mine), **contacts.PARAMS.parse(theirs))


def contact_params(p):
    return contacts.PARAMS.defaults() | {k: p[k] for k in contacts.PARAMS.names() if k in p}


def radial_zones(case, reg):
    """Inner / Middle / Blade from the air field's speed profile at mid-depth over the blade span
    (postprocess/air_regions.py), as {inner, middle, blade: [r_lo, r_hi], rule, edges}; the
    geometry's thirds of the span are kept beside them in the record."""
    from drycoat import air_regions
    got = air_regions.radial_regions(case, 0.5 * reg["chamber_depth"], reg["hub_radius"], reg["tip_radius"])
    e1, e2 = got["edges"]
    return {"inner": [0.0, e1], "middle": [e1, e2], "blade": [e2, reg["casing_radius"]], "rule": got["rule"],
            "u_min": got["u_min"], "u_max": got["u_max"]}


def caserunner_error():
    from drycoat import caserunner
    return caserunner.FoamError


def time_step(p):
    """The DEM step: the one given, or thesis eq. 3.1 (contacts.thesis_time_step)."""
    if p["dt"] > 0:
        return p["dt"]
    c = contact_params(p)
    return contacts.thesis_time_step(contacts.sphere_mass(p["d_p"], p["rho_p"]), c["kn"], c["restitution"],
                                     c["steps_per_collision"])


def round_up(x, digits=2):
    f = 10 ** (math.floor(math.log10(x)) - digits + 1)
    return math.ceil(x / f - 1e-9) * f


def apply_kn_rule(p, tip_speed):
    """kn_rule=tunnel: p with kn raised to the smallest 2-digit value keeping a head-on wall
    impact at speed_bound x tip speed at d/2 (contacts.kn_for_speed); None if kn stays."""
    if p["kn_rule"] != "tunnel":
        return None
    c = contact_params(p)
    wall = contacts.wall_pair(c, (p["d_p"], p["rho_p"]))
    need = round_up(contacts.kn_for_speed(c, wall, p["speed_bound"] * tip_speed, p["d_p"]))
    if need <= p["kn"]:
        return None
    was, p["kn"] = p["kn"], need
    return was


def check_time_step(p, tip_speed):
    """The step must resolve the stiffest contact (contacts.check_time_step), and a particle
    struck by a blade tip must not overlap the blade by more than d/2 (it would pass
    through). Returns (dt, largest tip-speed overlap / d)."""
    if not (p["dt"] == -1 or p["dt"] >= 1e-9):
        raise ParamError(f"dt={p['dt']:g}: give -1 (thesis eq. 3.1) or a step in [1e-09, 0.001] s")
    c = contact_params(p)
    pairs = contacts.contact_pairs(c, [(p["d_p"], p["rho_p"])])
    dt = time_step(p)
    contacts.check_time_step(dt, pairs)
    ratio = contacts.check_wall_impact(c, [q for q in pairs if q.wall][0], tip_speed, p["d_p"],
                                       f"struck by a blade tip at {tip_speed:.1f} m/s", "blade",
                                       "" if p["kn_rule"] == "tunnel" else
                                       "; or kn_rule=tunnel, which raises kn for impacts at speed_bound x tip speed")
    return dt, ratio


def zone_capacity(zone, d):
    """How many particles fit in a start zone at the spacing 2 d (a sphere of diameter 2 d
    each, random close packing 0.64 of the zone's volume shrunk by d at every face). For a
    zone with avoid_rotor the rotor's volume is counted as room (an overestimate of about
    10 % for the default device): write_start_positions then stops with a clear error if
    the particles do not fit."""
    r0, r1 = zone["r_min"] + d, zone["r_max"] - d
    h = zone["z_max"] - zone["z_min"] - 2 * d
    if r1 <= r0 or h <= 0:
        return 0
    return int(0.64 * math.pi * (r1 * r1 - r0 * r0) * h / (math.pi * (2 * d) ** 3 / 6))


def check_start_zone(p, regions):
    zone = regions["dem_start"][p["start"]]
    cap = zone_capacity(zone, p["d_p"])
    # random sequential placement reaches about half of close packing: allow 40 % of it
    if p["n"] > 0.4 * cap:
        raise ParamError(f"n={p['n']}: {p['n']} particles of d_p={p['d_p']:.3g} m do not fit the start zone "
                         f"'{p['start']}' (room for about {int(0.4 * cap)} at the spacing 2 d_p); "
                         "lower n or d_p, or choose another start zone")


def check(p):
    """Every check of the DEM stage that needs no computed field: the start zone's room and
    the time step at the tip speed of the rpm and geometry asked for (the field's own rpm is
    checked again when the stage starts)."""
    from drycoat import hybridizer
    from drycoat import airflow
    geo = hybridizer.validate({**hybridizer.DEFAULTS, **{k: p[k] for k in hybridizer.DEFAULTS if k in p}})
    air = {**airflow.DEFAULTS, **{k: p[k] for k in airflow.DEFAULTS if k in p}}
    check_start_zone(p, hybridizer.regions(geo))
    tip = airflow.tip_speed(air, hybridizer.scaled(geo))
    q = dict(p)
    apply_kn_rule(q, tip)           # kn_rule=tunnel: checked at the kn the stage will run with
    check_time_step(q, tip)
    return p


def write_start_positions(path, n, d, seed, zone, in_solid=None):
    """n particle centres in an annular start zone (r_min < r < r_max, z_min < z < z_max),
    at least 2 d apart, as LIGGGHTS create_atoms lines; in_solid(x): True where a centre
    must not be (a zone with avoid_rotor). Deterministic for a seed."""
    import random
    rng = random.Random(seed)
    R, R0 = zone["r_max"], zone["r_min"]
    z0, z1 = zone["z_min"], zone["z_max"]
    pts, tries, cells = [], 0, {}
    h = 2 * d                      # hash cells of the minimum spacing: neighbours are in 27 cells
    while len(pts) < n:
        tries += 1
        if tries > 1000 * n:
            raise ParamError(f"n={n}: that many particles of d={d} do not fit the start zone")
        x, y, z = rng.uniform(-R, R), rng.uniform(-R, R), rng.uniform(z0 + d, z1 - d)
        if not (R0 + d) ** 2 < x * x + y * y < (R - d) ** 2:
            continue
        if in_solid is not None and in_solid((x, y, z)):
            continue
        key = (int(x // h), int(y // h), int(z // h))
        near = (q for i in (-1, 0, 1) for j in (-1, 0, 1) for k in (-1, 0, 1)
                for q in cells.get((key[0] + i, key[1] + j, key[2] + k), ()))
        if all((x - a) ** 2 + (y - b) ** 2 + (z - c) ** 2 > h * h for a, b, c in near):
            pts.append((x, y, z))
            cells.setdefault(key, []).append((x, y, z))
    with atomic_open(path) as f:
        for x, y, z in pts:
            f.write(f"create_atoms 1 single {x:.12g} {y:.12g} {z:.12g} units box\n")


def input_script(p, box, skin, rotor_period, case, rotor_stl, chamber_stl, nsteps, every, rho_g=None, resume=None,
                 rotor_radius=None):
    """The LIGGGHTS input of the chamber scene. skin: neighbour-list skin (m);
    rotor_period: signed period (s) of the rotor's rotation about +z (LIGGGHTS turns a mesh
    positively for a positive period); rho_g: overrides the case's air density in the drag
    fix (benchmarks); resume: a restart file to continue from (the box, the particles and
    the rotor's angle come from it; the dump is appended to); rotor_radius: the blade tip
    radius (m), within which (plus a diameter) fix speed/max takes speeds relative to the
    rotor too (None: everywhere)."""
    if resume:
        start = f"read_restart    {resume}\n"
        atoms = ""
    else:
        x0, x1, y0, y1, z0, z1 = box
        start = (f"region          box block {x0:.9g} {x1:.9g} {y0:.9g} {y1:.9g} {z0:.9g} {z1:.9g} units box\n"
                 "create_box      2 box\n")
        atoms = ("# particles start at rest in the start zone (create_atoms lines of dem/chamber.py): the\n"
                 "# same start on any number of MPI ranks, unlike insert/pack\n"
                 "include         atoms.in\n"
                 f"set             group all diameter {p['d_p']:.9g} density {p['rho_p']:.9g}\n")
    c = contact_params(p)
    contact_lines = "\n".join(contacts.input_lines(c, [(p["d_p"], p["rho_p"])]))
    wall_line = contacts.wall_fix(c, "walls", "mesh n_meshes 2 meshes rotor chamber")
    wall_pair = contacts.wall_pair(c, (p["d_p"], p["rho_p"]))
    watch = ("# the fastest particle, and the particle-steps faster than the speed whose head-on wall\n"
             "# impact overlaps d/2, relative to the still walls and to the rotor "
             "(coupling/liggghts/fix_speed_max.md)\n"
             + contacts.speed_watch_line(wall_pair, p["d_p"], 2 * math.pi / rotor_period,
                                         rotor_radius + p["d_p"] if rotor_radius else None))
    drag = ""
    thermo = "thermo_style    custom step time atoms f_fast[1] f_fast[5] cpu"
    if p["drag"]:
        extra = f" rho_g {rho_g:.9g}" if rho_g is not None else ""
        drag = (f"# one-way air drag from the field (rho, mu and omega read from the case)\n"
                f"fix             drag all air/drag field {case} interpolation {p['interpolation']} "
                f"frame {p['frame']}{extra}\n")
        thermo = ("thermo_style    custom step time atoms f_drag[1] f_drag[2] f_drag[3] f_drag[4] "
                  "f_fast[1] f_fast[5] cpu")
    restart_lines = "\n".join(liggghts_run.restart_lines(p["restart_every"], "run"))
    return f"""# drycoat: particles in the hybridizer chamber (written by dem/chamber.py)
atom_style      granular
atom_modify     map array sort 0 0
boundary        f f f
newton          off
communicate     single vel yes
units           si
{start}neighbor        {skin:.6g} bin
neigh_modify    delay 0
# contacts (dem/contacts.py): particles type 1, walls type 2
{contact_lines}
timestep        {time_step(p):.9g}
fix             grav all gravity {GRAVITY:g} vector 0 -1 0
# walls: the same Gmsh model as the CFD mesh (meshes/hybridizer.py; walls={p['walls']})
fix             rotor all mesh/surface file {rotor_stl} type 2 curvature 1e-6
fix             chamber all mesh/surface file {chamber_stl} type 2 curvature 1e-6
{wall_line}
fix             spin all move/mesh mesh rotor rotate origin 0 0 0 axis 0 0 1 period {rotor_period:.12g}
{atoms}fix             integr all nve/sphere
{watch}
{drag}{thermo}
thermo          {every}
thermo_modify   lost error flush yes
dump            out all custom {every} dump.chamber id x y z vx vy vz
dump_modify     out sort id{" append yes" if resume else ""}
{restart_lines}
run             {nsteps} upto
"""


def dem_walls(out, p, geo, mesh):
    """(rotor STL, chamber STL) for the scene: the mesh stage's (walls=cfd), or, for
    walls=dem, a coarse surface mesh of the same Gmsh model (meshes/hybridizer.py
    write_dem_walls, from the geometry record's parameters) written into `out` once."""
    if p["walls"] == "cfd":
        return os.path.join(mesh, "rotor.stl"), os.path.join(mesh, "chamber.stl")
    rotor, cham = os.path.join(out, "rotor_dem.stl"), os.path.join(out, "chamber_dem.stl")
    stamp = os.path.join(out, "dem_walls.json")
    want = {"geometry_id": geo["geometry_id"], "size": p["dem_wall_size"], "segments": p["dem_wall_segments"]}
    if os.path.exists(stamp) and os.path.exists(rotor) and os.path.exists(cham):
        with open(stamp) as f:
            if json.load(f).get("walls") == want:
                return rotor, cham
    import gmsh
    from drycoat import hybridizer
    os.makedirs(out, exist_ok=True)
    gmsh.initialize(["gmsh", "-v", "0"])
    try:
        n_rot, n_ch = hybridizer.write_dem_walls(hybridizer.check(dict(geo["params"])), out, p["dem_wall_size"],
                                                 p["dem_wall_segments"])
    finally:
        gmsh.finalize()
    with atomic_open(stamp) as f:
        json.dump({"walls": want, "triangles": {"rotor": n_rot, "chamber": n_ch},
                   "cfd_triangles": geo.get("stl_triangles")}, f, indent=1)
    print(f"chamber: DEM walls from the Gmsh model: rotor {n_rot}, chamber + pipe {n_ch} triangles (the CFD's: "
          f"{geo.get('stl_triangles')})", flush=True)
    return rotor, cham


def prepare(out, p, geo, air, mesh, case, nsteps, every, rho_g=None, resume=None):
    """Write the scene's input (in.chamber) and start positions (atoms.in) into `out`:
    walls of `mesh`, box and start zone of its geometry record, the rotor turning at the
    field's omega (signed: the DEM rotor turns the way the MRF zone does)."""
    os.makedirs(out, exist_ok=True)
    reg = geo["regions"]
    # skin: a particle at tip speed crosses 2 mm in ~40 us (hundreds of steps) between list
    # rebuilds; the bins (skin + diameter) stay few enough for LIGGGHTS' limit
    skin = max(4 * p["d_p"], 0.02 * reg["casing_radius"])
    rotor_stl, chamber_stl = dem_walls(out, p, geo, mesh)
    script = input_script(p, reg["dem_box"], skin, 2 * math.pi / air["omega"], os.path.abspath(case),
                          os.path.abspath(rotor_stl), os.path.abspath(chamber_stl), nsteps, every, rho_g, resume,
                          geo["scaled"]["blade_tip_radius"])
    with atomic_open(os.path.join(out, "in.chamber")) as f:
        f.write(script)
    zone = reg["dem_start"][p["start"]]
    in_solid = None
    if zone.get("avoid_rotor"):
        from drycoat import hybridizer
        in_solid = lambda x: hybridizer.in_rotor(geo["params"], x, margin=1.01 * p["d_p"])  # noqa: E731
    write_start_positions(os.path.join(out, "atoms.in"), p["n"], p["d_p"], p["seed"], zone, in_solid)
    return os.path.join(out, "in.chamber")


def read_json(path, what):
    """A JSON record another stage wrote; ParamError naming the file if it is missing or
    not JSON."""
    try:
        with open(path) as f:
            return json.load(f)
    except OSError as e:
        raise ParamError(f"{path}: cannot be read ({e.strerror}); {what}")
    except ValueError as e:
        raise ParamError(f"{path}: not a JSON record ({e}); {what}")


def check_field_finished(case):
    """A converged single-phase field (convergence.json) or a statistically steady mixture
    field (mixture.json, openfoam-cases/mixture.py: the particles feel the mixture velocity
    U of its last written time, with the air's rho and mu); anything else is refused."""
    conv_path, mix_path = os.path.join(case, "convergence.json"), os.path.join(case, "mixture.json")
    if os.path.exists(conv_path):
        status, want = read_json(conv_path, "the air stage writes it").get("status"), "converged"
    elif os.path.exists(mix_path):
        status, want = read_json(mix_path, "the mixture stage writes it").get("status"), "steady"
    else:
        raise ParamError(f"{conv_path} is missing: the air field {case} has not finished")
    if status != want:
        raise ParamError(f"the air field {case} is {status}: refusing to couple to it")


def field_of(case, mesh):
    """The air field's own quantities, and a refusal if it was made on other walls."""
    from drycoat import airflow
    geo = read_json(os.path.join(mesh, "geometry.json"), "the mesh stage writes it (meshes/hybridizer.py)")
    rec_path = os.path.join(case, airflow.CASE_RECORD)
    if not os.path.exists(rec_path):
        raise ParamError(f"{rec_path} is missing: {case} is not an air field written by drycoat's air stage")
    rec = read_json(rec_path, "the air stage writes it")
    if rec["geometry_id"] != geo["geometry_id"]:
        diff = [f"{k}: field {rec['geometry'][k]} / walls {geo['params'][k]}" for k in geo["params"]
                if k != "mesh" and rec["geometry"].get(k) != geo["params"][k]]
        raise ParamError(f"the air field {case} was made on another geometry (id {rec['geometry_id']}) than the "
                         f"walls of {mesh} (id {geo['geometry_id']}): " + "; ".join(diff))
    air = airflow.case_air(case)
    return geo, air


def main(argv=None):
    ap = argparse.ArgumentParser(description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter)
    ap.add_argument("--mesh", required=True)
    ap.add_argument("--case", required=True)
    ap.add_argument("--out", required=True)
    ap.add_argument("--rho-g", type=float, default=None, help="override the case's air density (benchmarks)")
    ap.add_argument("params", nargs="*")
    a = ap.parse_args(argv)
    try:
        p = parse_params(a.params)
        check_field_finished(a.case)
        geo, air = field_of(a.case, a.mesh)
        reg = geo["regions"]
        tip = abs(air["omega"]) * geo["scaled"]["blade_tip_radius"]
        kn_given = apply_kn_rule(p, tip)
        if kn_given is not None:
            print(f"chamber: kn = {p['kn']:.3g} N/m (kn_rule=tunnel: a head-on wall impact at speed_bound x tip speed "
                  f"= {p['speed_bound'] * tip:.1f} m/s overlaps d/2 at it; kn={kn_given:g} was given)", flush=True)
        dt, tip_overlap = check_time_step(p, tip)
        check_start_zone(p, reg)
        try:
            zones = radial_zones(a.case, reg)       # before the run: a field that cannot give them is refused
        except ValueError as e:
            raise ParamError(f"--case {a.case}: Inner / Middle / Blade from its speed profile: {e}")
    except (ParamError, caserunner_error()) as e:    # FoamError: the case's MRF/transport files
        print(f"chamber: {e}", file=sys.stderr)
        return 2
    except KeyError as e:
        print(f"chamber: {os.path.join(a.mesh, 'geometry.json')}: no {e} (not written by this drycoat's mesh stage: "
              "rerun with air=new)",
              file=sys.stderr)
        return 2
    nsteps = max(1, int(round(p["t_end"] / dt)))
    every = max(1, nsteps // p["dumps"])
    c = contact_params(p)
    wall_pair = contacts.wall_pair(c, (p["d_p"], p["rho_p"]))
    v_reb, ov_reb, kn_reb = contacts.rebound_impact(c, wall_pair, tip, p["d_p"], p["speed_bound"])
    warn = contacts.rebound_warning(c, v_reb, ov_reb, kn_reb, f"speed_bound x tip speed ({p['speed_bound']:g} x)")
    if warn:
        print("chamber: " + warn, flush=True)
    prepare(a.out, p, geo, air, a.mesh, a.case, nsteps, every, a.rho_g)       # atoms.in, in.chamber (fresh)

    def make_input(resume):
        prepare(a.out, p, geo, air, a.mesh, a.case, nsteps, every, a.rho_g, resume)
        return read_text(os.path.join(a.out, "in.chamber"))
    r_code, wall, restarted = liggghts_run.run_phase(a.out, "run", make_input, ["dump.chamber"], nsteps, p["n"], dt,
                                                     p["dem_nprocs"], DRIVER)
    out = read_text(os.path.join(a.out, "log.liggghts.run"), errors="replace")
    loops = liggghts_run.loop_times(out)
    fast = contacts.fastest_particle(out, c, wall_pair, p["d_p"], tip)
    rec = {"params": p, "kn_given": kn_given, "fastest": fast, "rpm": air["rpm"],
           "steps_in_last_run": nsteps - (restarted or 0), "omega_rad_per_s": air["omega"], "rho_g": air["rho"],
           "mu_g": air["mu"],
           "tip_speed_m_per_s": tip, "dt": dt, "tip_overlap_d": tip_overlap,
           "rebound_speed_m_per_s": v_reb, "rebound_overlap_d": ov_reb, "nsteps": nsteps, "wall_s": wall,
           "loop_s": loops, "exit_code": r_code,
           "geometry_id": geo["geometry_id"], "radial_zones": zones,
           "radial_zones_thirds": reg["radial_zones"], "restarted_from_step": restarted}
    write_json_atomic(os.path.join(a.out, "chamber.json"), rec, indent=1)
    if r_code != 0:
        print("chamber: " + liggghts_run.failure_message(r_code, out,
                                                         contacts.lost_particle_message(out, kn_reb, c["kn"]),
                                                         os.path.join(a.out, "log.liggghts.run")), file=sys.stderr)
        return 3
    if contacts.fastest_warning(fast):
        print("chamber: " + contacts.fastest_warning(fast), flush=True)
    print(f"chamber: {p['n']} particles, {nsteps} steps in {wall:.0f} s ({'with' if p['drag'] else 'without'} air "
          f"drag), rotor {air['rpm']:.0f} rpm from the field")
    return 0


if __name__ == "__main__":
    sys.exit(run_stage(main))
