#!/usr/bin/python3
"""Oscillating sectorial container: 2D DEM of unary and binary beds (thesis chapter 7;
PHYSICS.md section 5). No CFD and no drag: it runs Debian's plain `liggghts` (frame=lab) or drycoat's
driver (frame=container, for fix frame/rotating).

Container: annular sector between R1 and R2, opening psi, pivot at the circles' centre
(the origin), symmetric about the downward vertical (-y, gravity). It turns about z
with theta(t) = theta0 sin(2 pi f t), theta = 0 and theta' = 2 pi f theta0 at the start
of the oscillation (LIGGGHTS `move/mesh riggle`; its angle is checked against the
formula by tests/python/test_sector.py).

Particles are discs (dimension 2, enforce2d). Their 2D density (per area) is chosen so
that a disc's mass equals the sphere's of the same diameter:
    rho_2d = rho * (pi d^3 / 6) / (pi d^2 / 4) = (2/3) rho d      [kg/m^2]
(default rho = 2500 kg/m^3, parameter `rho_p`).

Contact (LIGGGHTS `model hooke/stiffness tangential history`, `absolute_damping on`,
`tangential_damping off`): Fn = kn delta - eta_n v_n (Cundall-Strack linear
spring-dashpot; the table's eta_n is the absolute damping in N s/m, LIGGGHTS property
`gamman_abs`), tangential linear spring ks (= kn, property `kt`) capped by Coulomb
friction mu |Fn| (`coefficientFriction`). Particle-particle and particle-wall values
are per type pair: the wall is its own atom type. For the binary bed the table gives
small-small and large-large pairs; the mixed pair takes the geometric means
sqrt(k_s k_l), sqrt(eta_s eta_l) (our choice: the thesis does not state one).

Time step: dt = t_c / steps_per_contact with t_c = pi / sqrt(kn/m* - (eta/2m*)^2), the
shortest contact duration over all type pairs (m* = reduced mass; m for walls).

Initial state: discs on arcs from R2 inwards (binary: 4 layers of large under 15 of
small), random velocities uniform in +-100 d per second, no spin; then the bed settles
with the container still for `settle` seconds; then the oscillation starts.

Usage: sector.py --out DIR [bed=unary f=2.6 cycles=20 ...]
"""
import argparse
import json
import math
import os
import random
import sys

from drycoat import contacts
from drycoat.constants import GRAVITY
from drycoat.params import Param, ParamError, ParamSet
from drycoat import liggghts_run
from drycoat.fileio import atomic_open, atomic_path, read_json, read_text, run_stage, write_json_atomic


DRIVER = liggghts_run.driver_path()
# particle-steps/s per core of an oscillating bed (tests/bench/history.md: 3.9 / 4.9 M)
RATE = {"lab": 4e6, "container": 5e6}

BEDS = {
    # thesis table 7.1 (as printed)
    "unary": {"R1": 0.010, "R2": 0.030, "psi_deg": 60.0, "theta0_deg": 30.0,
              "types": [{"name": "particle", "d": 0.4e-3, "n": 1399}],
              "pp": {"kn": [[230.5]], "eta": [[0.0013]], "mu": 0.5},
              "pw": {"kn": [461.0], "eta": [0.0027], "mu": 0.5}},
    "binary": {"R1": 0.015, "R2": 0.060, "psi_deg": 60.0, "theta0_deg": 45.0,
               "types": [{"name": "small", "d": 0.6e-3, "n": 1320}, {"name": "large", "d": 1.2e-3, "n": 198}],
               "pp": {"kn": [[77.79, None], [None, 1556.0]], "eta": [[0.0045, None], [None, 0.0090]], "mu": 0.5},
               "pw": {"kn": [6224.0, 1245.0], "eta": [0.0361, 0.0723], "mu": 0.5},
               "layers": {"large": 4, "small": 15}},
}

CORES = os.cpu_count() or 1
PARAMS = ParamSet("dem", [
    Param("bed", "unary", "-", "bed of thesis table 7.1", choices=tuple(BEDS)),
    Param("f", 2.6, "Hz", "oscillation frequency", (0.05, 20.0)),
    Param("cycles", 20.0, "-", "oscillation cycles after settling", (1.0, 1000.0)),
    Param("settle", 0.3, "s", "settling time with the container still", (0.0, 100.0)),
    Param("seed", 1, "-", "random seed of the start velocities", (1, 2 ** 31 - 1)),
    Param("rho_p", 2500.0, "kg/m3", "particle density (not in the thesis)", (10.0, 50000.0)),
    Param("steps_per_contact", 20, "-", "time steps per shortest contact", (5, 1000)),
    Param("stiffness_scale", 1.0, "-", "multiplies every kn and ks of the table", (1e-3, 1e3)),
    Param("damping_scale", 1.0, "-", "multiplies every eta_n of the table", (0.0, 100.0)),
    Param("mu", -1.0, "-", "particle-particle friction (-1: the table's)", (-1.0, 10.0)),
    Param("mu_wall", -1.0, "-", "particle-wall friction (-1: the table's)", (-1.0, 10.0)),
    Param("n_scale", 1.0, "-", "multiplies the particle numbers (loading)", (1e-4, 10.0)),
    Param("dumps_per_cycle", 40, "-", "particle dumps per oscillation cycle", (4, 10000)),
    Param("theta0_deg", -1.0, "deg", "oscillation amplitude (-1: the table's)", (-1.0, 89.0)),
    Param("nprocs", 1, "-", "MPI ranks of LIGGGHTS (at most the cores)", (1, CORES)),
    Param("g", GRAVITY, "m/s2", "gravity", (0.0, 1000.0)),
    Param("v_init", 100.0, "d/s", "half range of the random start velocities, particle diameters per second",
          (0.0, 1e4)),
    Param("start", "thesis", "-", "thesis: random velocities given to the settled bed when the oscillation starts; "
          "presettle: drawn before settling (the oscillation starts from a still bed)",
          choices=("thesis", "presettle")),
    Param("frame", "lab", "-", "lab: the walls turn (move/mesh riggle); container: the walls stand still and the "
          "particles feel the frame's forces (fix frame/rotating)", choices=("lab", "container")),
    Param("walls", "mesh", "-", "mesh: the container's walls as a triangle mesh (wall/gran); analytic: exact arcs and "
          "radial walls (fix wall/analytic; frame=container only: there they stand still)",
          choices=("mesh", "analytic")),
    Param("contacts", "printed", "-", "table 7.1's contact values as printed, or derived consistently the way "
          "appendix C derives them (one e = 0.5; only the binary bed differs)", choices=("printed", "consistent")),
    Param("size_spread", 0.0, "-", "half range of a uniform spread of each disc's diameter about the table's, as a "
          "fraction (0: every disc of the table's nominal diameter, laid in hexagonal rows; > 0: laid in square rows "
          "(1 + spread) d apart, so that the bed settles into a random packing, not a crystal)", (0.0, 0.3)),
    Param("restart_every", 100000, "-", "steps between LIGGGHTS restart files (a rerun after a kill continues "
          "from the latest)", (100, 10 ** 9)),
])
DEFAULTS = PARAMS.defaults()


def parse_params(pairs):
    return PARAMS.parse(pairs)


def check(p):
    """Every check that needs no run: the bed fits the container, the contacts rebound
    (not overdamped) and give a time step."""
    if p["walls"] == "analytic" and p["frame"] != "container":
        raise ParamError("walls=analytic: exact walls stand still, so the oscillation needs frame=container "
                         "(in the lab the walls turn: walls=mesh)")
    b = bed_setup(p)
    time_step(b, p["steps_per_contact"])
    initial_particles(p, b, random.Random(1))
    return p


def appendix_c_factor(e):
    """Thesis appendix C: kn = m* (v_max / delta_max)^2 F(e), F = exp((atan(a) - a) / a)^2,
    a = pi / ln e; and eta_n = 2 sqrt(kn m* / (1 + a^2)). Returns (F, a)."""
    a = math.pi / math.log(e)
    return math.exp((math.atan(a) - a) / a) ** 2, a


def consistent_contacts(b, mass, e=0.5):
    """Table 7.1's contacts derived the way appendix C derives them, from one pair the table
    prints (the largest particles' pair) and one restitution e for every pair:
      kn = m* (v_max / delta_max)^2 F(e), delta_max proportional to the smaller diameter of
      the pair (to the particle's for a wall), v_max / (delta_max / d) the reference pair's;
      eta_n = 2 sqrt(kn m* / (1 + a^2)); m* = m_i m_j / (m_i + m_j), m for a wall.
    For the unary bed this reproduces the printed table (230.5 / 461.0 N/m, 0.0013 / 0.0027
    N s/m); for the binary bed small-small 778.0 N/m (half the printed large-large 1556) with
    0.00452 N s/m, the printed damping -- the printed 77.79 N/m looks like a misplaced decimal
    point -- and new large-large damping and wall pairs (PHYSICS.md section 5)."""
    F, a = appendix_c_factor(e)
    nt = len(b["types"])
    d = [t["d"] for t in b["types"]]
    ref = max(range(nt), key=lambda i: d[i])
    m_ref = mass[ref] / 2
    K = b["pp"]["kn"][ref][ref] * d[ref] ** 2 / (m_ref * F)        # (v_max / (delta_max / d))^2
    kn = [[0.0] * nt for _ in range(nt)]
    eta = [[0.0] * nt for _ in range(nt)]
    for i in range(nt):
        for j in range(nt):
            ms = mass[i] * mass[j] / (mass[i] + mass[j])
            kn[i][j] = ms * F * K / min(d[i], d[j]) ** 2
            eta[i][j] = 2 * math.sqrt(kn[i][j] * ms / (1 + a * a))
    kn_w = [mass[i] * F * K / d[i] ** 2 for i in range(nt)]
    eta_w = [2 * math.sqrt(kn_w[i] * mass[i] / (1 + a * a)) for i in range(nt)]
    return kn, eta, kn_w, eta_w


def bed_setup(p):
    """The bed's table values (printed, or derived consistently: `contacts`) with the
    parameter overrides applied (all SI)."""
    b = json.loads(json.dumps(BEDS[p["bed"]]))
    nt = len(b["types"])
    ks, es = p["stiffness_scale"], p["damping_scale"]
    if p.get("contacts", "printed") == "consistent":
        mass = [p["rho_p"] * math.pi * t["d"] ** 3 / 6 for t in b["types"]]
        kn, eta, kn_w, eta_w = consistent_contacts(b, mass)
        b["pp"]["kn"], b["pp"]["eta"], b["pw"]["kn"], b["pw"]["eta"] = kn, eta, kn_w, eta_w
    kn = [[0.0] * nt for _ in range(nt)]
    eta = [[0.0] * nt for _ in range(nt)]
    for i in range(nt):
        for j in range(nt):
            a, c = b["pp"]["kn"][i][i], b["pp"]["kn"][j][j]
            ea, ec = b["pp"]["eta"][i][i], b["pp"]["eta"][j][j]
            kn[i][j] = ks * (b["pp"]["kn"][i][j] or math.sqrt(a * c))
            eta[i][j] = es * (b["pp"]["eta"][i][j] or math.sqrt(ea * ec))
    b["kn_pp"], b["eta_pp"] = kn, eta
    b["kn_pw"] = [ks * k for k in b["pw"]["kn"]]
    b["eta_pw"] = [es * e for e in b["pw"]["eta"]]
    b["mu_pp"] = b["pp"]["mu"] if p["mu"] < 0 else p["mu"]
    b["mu_pw"] = b["pw"]["mu"] if p["mu_wall"] < 0 else p["mu_wall"]
    for t in b["types"]:
        t["n"] = max(1, int(round(t["n"] * p["n_scale"])))
        t["mass"] = p["rho_p"] * math.pi * t["d"] ** 3 / 6
        t["rho2d"] = disc_density(p["rho_p"], t["d"])
        t["mass_min"] = t["mass"] * (1 - p["size_spread"]) ** 3    # the smallest disc of the spread
    if p["theta0_deg"] >= 0:
        b["theta0_deg"] = p["theta0_deg"]
    return b


def disc_density(rho, d):
    """The area density LIGGGHTS' 2D discs of diameter d take (mass = pi r^2 rho2d) so that
    each has the mass of a sphere of density rho: pi d^3 rho / 6."""
    return 2.0 / 3.0 * rho * d


def time_step(b, spc):
    tcs = []
    ts = b["types"]
    for i, ti in enumerate(ts):
        for j, tj in enumerate(ts):
            mi, mj = ti.get("mass_min", ti["mass"]), tj.get("mass_min", tj["mass"])
            ms = mi * mj / (mi + mj)
            tcs.append(contacts.dashpot_contact_time(b["kn_pp"][i][j], b["eta_pp"][i][j], ms))
        tcs.append(contacts.dashpot_contact_time(b["kn_pw"][i], b["eta_pw"][i], ti.get("mass_min", ti["mass"])))
    tc = min(tcs)
    return tc / spc, tc


# ----------------------------------------------------------------------------------
def container_to_lab(r, phi, theta=0.0):
    """Polar (r, phi from the downward vertical) in the container -> lab x, y."""
    a = phi + theta
    return r * math.sin(a), -r * math.cos(a)


def initial_particles(p, b, rng):
    """Discs on arcs from R2 inwards; binary: large layers first (at the bottom). Without a
    size spread the rows are hexagonal (sqrt(3)/2 d apart): the settled monodisperse bed is a
    crystal with grain boundaries, whose shear strength no random packing has (issue 22).
    With size_spread s each disc's diameter is d (1 + s u), u uniform in [-1, 1] (a sphere's
    mass: rho2d = 2/3 rho d_i), and rows and discs are laid (1 + s) d gap apart, square: the
    bed settles into a random packing."""
    R1, R2 = b["R1"], b["R2"]
    half = math.radians(b["psi_deg"]) / 2
    order = list(range(len(b["types"])))
    if p["bed"] == "binary":
        order = [1, 0]          # large under small
    out = []
    r = R2
    gap = 1.02
    for ti in order:
        t = b["types"][ti]
        d = t["d"]
        left = t["n"]
        r -= 0  # continue from the last layer
        first = True
        s = p["size_spread"]
        if s > 0:
            d = t["d"] * (1 + s)       # the layout's disc: the largest of the spread
        while left > 0:
            row = d * gap if s > 0 else d * gap * math.sqrt(3) / 2
            r_c = r - d / 2 * gap if first else r - row
            first = False
            if r_c - d / 2 < R1:
                raise ParamError(f"n_scale={p['n_scale']:g}: the {t['n']} {t['name']} discs "
                                 f"(d = {t['d']:g} m) do not fit in the "
                                 f"container of the {p['bed']} bed (R1 {R1:g} m, R2 {R2:g} m); lower n_scale")
            # angular room: keep the disc off the radial walls
            dphi = d * gap / r_c
            phi_max = half - (d * gap / 2) / r_c
            m = int(2 * phi_max / dphi) + 1
            n_row = min(left, m)               # rows centred on phi = 0: a symmetric bed
            for k in range(n_row):
                phi = (k - (n_row - 1) / 2) * dphi
                x, y = container_to_lab(r_c, phi)
                di = t["d"] * (1 + s * rng.uniform(-1.0, 1.0)) if s > 0 else d
                v = p["v_init"] * t["d"]
                out.append((ti + 1, di, disc_density(p["rho_p"], di) if s > 0 else t["rho2d"], x, y,
                            rng.uniform(-v, v), rng.uniform(-v, v)))
                left -= 1
            r = r_c
        r = r - d / 2 * gap
    return out


WALL_SEGMENTS = 49   # odd: a flat facet at the bottom of each arc


def write_walls_stl(path, b, zw, nseg=WALL_SEGMENTS):
    """The container's four walls as a strip extruded in z (|z| <= zw), via meshio.
    49 chords per arc: the chord deviates from the arc by R (1 - cos(psi/98)), 1.1 um
    for R2 = 30 mm (0.3 % of a 0.4 mm disc); fewer wall elements keep the moving-mesh
    contact search cheap."""
    import meshio
    import numpy as np
    half = math.radians(b["psi_deg"]) / 2
    pts, tris = [], []

    def quad(a, c):
        i = len(pts)
        pts.extend([(a[0], a[1], -zw), (c[0], c[1], -zw), (c[0], c[1], zw), (a[0], a[1], zw)])
        tris.extend([(i, i + 1, i + 2), (i, i + 2, i + 3)])
    for R in (b["R1"], b["R2"]):
        for k in range(nseg):
            a = container_to_lab(R, -half + 2 * half * k / nseg)
            c = container_to_lab(R, -half + 2 * half * (k + 1) / nseg)
            quad(a, c)
    # radial walls: elements no longer than the outer arc's chords (LIGGGHTS' mesh
    # neighbour binning asserts on elements much larger than the bins)
    n = max(2, int(math.ceil((b["R2"] - b["R1"]) / (2 * half * b["R2"] / nseg))))
    for phi in (-half, half):
        for k in range(n):
            r0 = b["R1"] + (b["R2"] - b["R1"]) * k / n
            r1 = b["R1"] + (b["R2"] - b["R1"]) * (k + 1) / n
            quad(container_to_lab(r0, phi), container_to_lab(r1, phi))
    with atomic_path(path) as tmp:
        meshio.write(tmp, meshio.Mesh(np.array(pts), [("triangle", np.array(tris))]), file_format="stl", binary=False)


def write_data(path, parts, b, zw):
    """LIGGGHTS data file of the discs: parts = (type, d, rho2d, x, y, vx, vy[, omega_z])."""
    R2 = b["R2"]
    with atomic_open(path) as f:
        f.write("drycoat sector container state\n\n")
        f.write(f"{len(parts)} atoms\n{len(b['types']) + 1} atom types\n\n")
        f.write(f"{-1.2 * R2:.9g} {1.2 * R2:.9g} xlo xhi\n{-1.2 * R2:.9g} {0.5 * R2:.9g} ylo yhi\n"
                f"{-zw:.9g} {zw:.9g} zlo zhi\n\nAtoms\n\n")
        for i, q in enumerate(parts, 1):
            f.write(f"{i} {q[0]} {q[1]:.17g} {q[2]:.17g} {q[3]:.17g} {q[4]:.17g} 0\n")
        f.write("\nVelocities\n\n")
        for i, q in enumerate(parts, 1):
            wz = q[7] if len(q) > 7 else 0.0
            f.write(f"{i} {q[5]:.17g} {q[6]:.17g} 0 0 0 {wz:.17g}\n")


def matrix(values):
    return " ".join(f"{v:.9g}" for row in values for v in row)


FMT = "%d %d %.10g %.10g %.17g %.17g %.10g %.10g %.10g"   # full precision for positions


def contact_block(p, b):
    """Materials and contact model (the same in every phase and after a restart)."""
    nt = len(b["types"])
    W = nt + 1   # wall type
    full_kn = [[0.0] * W for _ in range(W)]
    full_eta = [[0.0] * W for _ in range(W)]
    mu = [[0.0] * W for _ in range(W)]
    for i in range(W):
        for j in range(W):
            if i < nt and j < nt:
                full_kn[i][j], full_eta[i][j], mu[i][j] = b["kn_pp"][i][j], b["eta_pp"][i][j], b["mu_pp"]
            elif i < nt or j < nt:
                k = min(i, j)
                full_kn[i][j], full_eta[i][j], mu[i][j] = b["kn_pw"][k], b["eta_pw"][k], b["mu_pw"]
            else:
                full_kn[i][j], full_eta[i][j], mu[i][j] = 1.0, 0.0, 0.0
    dmax = max(t["d"] for t in b["types"])
    return f"""neighbor        {0.25 * dmax:.6g} bin
neigh_modify    delay 0
fix m_kn  all property/global kn peratomtypepair {W} {matrix(full_kn)}
fix m_kt  all property/global kt peratomtypepair {W} {matrix(full_kn)}
fix m_gn  all property/global gamman_abs peratomtypepair {W} {matrix(full_eta)}
fix m_gt  all property/global gammat_abs peratomtypepair {W} {matrix([[0.0] * W for _ in range(W)])}
fix m_mu  all property/global coefficientFriction peratomtypepair {W} {matrix(mu)}
pair_style      gran model hooke/stiffness tangential history absolute_damping on tangential_damping off
pair_coeff      * *
""" + (analytic_walls_line(b, W) if p["walls"] == "analytic" else f"""fix             box all mesh/surface file walls.stl type {W}
fix             walls all wall/gran model hooke/stiffness tangential history mesh n_meshes 1 meshes box absolute_damping on tangential_damping off
""")  # noqa: E501  (a LIGGGHTS input line: wrapping it would change the input)


def analytic_walls_line(b, wall_type):
    """The container's walls as one fix wall/analytic (coupling/liggghts/fix_wall_analytic.md),
    the same law as the mesh walls' (hooke, the property/global values above): the inner arc
    R1 (particles beyond it), the outer arc R2 (particles within), and the radial walls at
    phi = +-psi/2 (from the downward vertical) as planes through the axis, their normals into
    the sector. Still: for the container frame."""
    h = math.radians(b["psi_deg"]) / 2
    c, s = math.cos(h), math.sin(h)
    return (f"fix             walls all wall/analytic model hooke type {wall_type} "
            f"zcylinder {b['R1']:.12g} 0 0 outside zcylinder {b['R2']:.12g} 0 0 inside "
            f"plane 0 0 0 {-c:.15g} {-s:.15g} 0 plane 0 0 0 {c:.15g} {-s:.15g} 0\n")


HEADER = """atom_style      granular
atom_modify     map array sort 0 0
dimension       2
boundary        f f p
newton          off
communicate     single vel yes
units           si
"""


def phase_input(p, b, dt, phase, nsteps, dump_every, theta0, restart_every, start_file, resume_file=None):
    """The input of one phase: `settle` (container still) or `oscillate`. It starts from
    the data file start_file, or continues from the LIGGGHTS restart file resume_file
    (`run ... upto`: to the same last step as an uninterrupted run). Restart files
    restart.<phase>.<step> are written every restart_every steps."""
    lab = p["frame"] == "lab"
    body = [f"# drycoat oscillating sectorial container ({p['bed']} bed, {phase}, frame {p['frame']}), "
            "generated by dem/sector.py\n", HEADER]
    body.append(f"read_restart    {resume_file}\n" if resume_file else f"read_data       {start_file}\n")
    body.append(contact_block(p, b))
    body.append(f"timestep        {dt:.9g}\n")
    if phase == "settle" or lab:
        body.append(f"fix             grav all gravity {p['g']:.9g} vector 0 -1 0\n")
    body.append("fix             integr all nve/sphere\n")
    if phase == "oscillate":
        if lab:
            body.append(f"# theta = theta0 sin(2 pi f t) from theta = 0, theta' = 2 pi f theta0: the walls turn\n"
                        f"fix             shake all move/mesh mesh box riggle origin 0 0 0 axis 0 0 1 "
                        f"period {1.0 / p['f']:.12g} amplitude {theta0:.12g}\n")
        else:
            body.append(f"# container frame: the walls stand still, gravity turns with -theta and the particles\n"
                        f"# feel the Euler, Coriolis and centrifugal forces (coupling/liggghts/fix_frame_rotating.md)\n"
                        f"fix             frame all frame/rotating omega oscillating {theta0:.12g} {p['f']:.12g} "
                        f"gravity {p['g']:.9g} 0 -1 0\n")
    body.append("fix             twod all enforce2d\n")
    body.append("compute         ke all ke\n")
    body.append("thermo_style    custom step time atoms c_ke cpu\n")
    body.append(f"thermo          {max(100, min(10000, nsteps // 100))}\n")
    body.append("thermo_modify   lost error norm no flush yes\n")
    append = " append yes" if resume_file else ""
    if phase == "settle":
        body.append(f"dump            settled all custom {max(1, nsteps)} settled.dump "
                    "id type radius mass x y vx vy omegaz\n"
                    f"dump_modify     settled sort id format \"{FMT}\"{append}\n")
    else:
        body.append(f"dump            traj all custom {dump_every} dump.sector id type radius mass x y vx vy omegaz\n"
                    f"dump_modify     traj sort id format \"{FMT}\"{append}\n")
        if lab:
            body.append(f"dump            walls all mesh/stl {dump_every} walls_*.stl box\n")
    body.append("".join(ln + "\n" for ln in liggghts_run.restart_lines(restart_every, phase)))
    body.append(f"run             {nsteps} upto\n")
    return "".join(body)


def oscillation_start(p, b, settled, zw, path, rng):
    """The data file the oscillation starts from: the settled bed; start=thesis gives it
    random velocities, uniform in +-v_init particle diameters per second, and no spin
    (thesis text after eq. 7.8), start=presettle keeps the settled velocities (the random
    ones were drawn before settling). In the container frame velocities are relative to
    the container, which starts turning at theta' = 2 pi f theta0: v_rel = v - Omega x r."""
    step, fr = settled
    w0 = 2 * math.pi * p["f"] * math.radians(b["theta0_deg"])
    parts = []
    rho2d = {i + 1: t["rho2d"] for i, t in enumerate(b["types"])}
    for k in range(len(fr["x"])):
        t, d = int(fr["type"][k]), 2 * fr["radius"][k]
        x, y = fr["x"][k], fr["y"][k]
        if p["start"] == "thesis":
            v = p["v_init"] * d
            vx, vy, wz = rng.uniform(-v, v), rng.uniform(-v, v), 0.0
        else:
            vx, vy, wz = fr["vx"][k], fr["vy"][k], fr["omegaz"][k]
        if p["frame"] == "container":
            vx, vy, wz = vx + w0 * y, vy - w0 * x, wz - w0
        parts.append((t, d, disc_density(p["rho_p"], d) if p["size_spread"] > 0 else rho2d[t], x, y, vx, vy, wz))
    write_data(path, parts, b, zw)


def run_phase(out, p, b, dt, phase, nsteps, dump_every, theta0, start_file, n_particles, exe):
    """Run one phase, continuing from its newest readable restart file if there is one.
    Returns (exit code, wall s, restarted-from step or None)."""
    dump = "settled.dump" if phase == "settle" else "dump.sector"
    return liggghts_run.run_phase(
        out, phase, lambda resume: phase_input(p, b, dt, phase, nsteps, dump_every, theta0, p["restart_every"],
                                               start_file, resume),
        [dump], nsteps, n_particles, dt, p["nprocs"], exe)


def check_log(out, phase):
    """None, or why the phase's run failed (NaN/inf in the thermo output, an ERROR)."""
    log = read_text(os.path.join(out, f"log.liggghts.{phase}"), errors="replace")
    bad = [ln for ln in log.splitlines() if ln.strip() and ln.split()[0].isdigit() and
           any(w.lower() in ("nan", "-nan", "inf", "-inf") for w in ln.split())]
    if bad:
        return (f"the run diverged (NaN/inf in the thermo output, first at step {bad[0].split()[0]} of the {phase}); "
                f"lower the time step (steps_per_contact up); see {out}/log.liggghts.{phase}")
    if "ERROR" in log:
        err = [ln for ln in log.splitlines() if "ERROR" in ln][:3]
        return f"LIGGGHTS failed in the {phase}: {' '.join(err)}; see {out}/log.liggghts.{phase}"
    return None


def main(argv=None):
    ap = argparse.ArgumentParser(description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter)
    ap.add_argument("--out", required=True)
    ap.add_argument("--force", action="store_true", help="start afresh (default: continue an interrupted run)")
    ap.add_argument("--dry-run", action="store_true", help="write the inputs, do not run")
    ap.add_argument("--settle-only", action="store_true", help="settle the bed, no oscillation (tests)")
    ap.add_argument("params", nargs="*")
    a = ap.parse_args(argv)
    try:
        p = parse_params(a.params)
        b = bed_setup(p)
        dt, tc = time_step(b, p["steps_per_contact"])
    except ParamError as e:
        print(f"sector: {e}", file=sys.stderr)
        return 2
    os.makedirs(a.out, exist_ok=True)
    if a.force:
        os.environ["DRYCOAT_FRESH"] = "1"
    done = os.path.join(a.out, "sector.json")
    if os.path.exists(done) and os.environ.get("DRYCOAT_FRESH") != "1" and not a.dry_run:
        try:
            finished = read_json(done)
        except ValueError:
            finished = {}
        if finished.get("params") == p and finished.get("exit_code") == 0 and \
                os.path.exists(os.path.join(a.out, "dump.sector" if finished.get("n_osc") else "settled.dump")):
            print(f"sector: {a.out} holds this run, finished; nothing to do (--force redoes it)")
            return 0
    # a run of other parameters in this folder is not continued: it is redone
    prev = os.path.join(a.out, "sector-params.json")
    if os.path.exists(prev) and read_json(prev) != p:
        os.environ["DRYCOAT_FRESH"] = "1"
    write_json_atomic(prev, p, indent=1)
    rng = random.Random(p["seed"])
    dmax = max(t["d"] for t in b["types"])
    zw = 2 * dmax       # box half-thickness (z periodic); the wall strip spans half of it
    try:
        parts = initial_particles(p, b, rng)
    except ParamError as e:
        print(f"sector: {e}", file=sys.stderr)
        return 2
    if p["start"] == "thesis":          # no velocities while settling: drawn when the oscillation starts
        parts = [q[:5] + (0.0, 0.0) for q in parts]
    write_walls_stl(os.path.join(a.out, "walls.stl"), b, 0.5 * zw)
    write_data(os.path.join(a.out, "initial.data"), parts, b, zw)
    period = 1.0 / p["f"]
    n_settle = int(round(p["settle"] / dt))
    dump_every = max(1, int(round(period / p["dumps_per_cycle"] / dt)))
    n_osc = 0 if a.settle_only else int(round(p["cycles"] * p["dumps_per_cycle"])) * dump_every   # ends on a dump
    theta0 = b["theta0_deg"]
    ts = b["types"]
    e_pp = contacts.dashpot_restitution(b["kn_pp"][0][0], b["eta_pp"][0][0], ts[0]["mass"] / 2)
    e_pw = contacts.dashpot_restitution(b["kn_pw"][0], b["eta_pw"][0], ts[0]["mass"])
    rec = {"params": p, "bed": {k: b[k] for k in ("R1", "R2", "psi_deg", "theta0_deg", "types", "kn_pp", "eta_pp",
                                                  "kn_pw", "eta_pw", "mu_pp", "mu_pw")},
           "dt": dt, "contact_time": tc, "n_settle": n_settle, "n_osc": n_osc, "dump_every": dump_every,
           "restitution_pp_type1": e_pp, "restitution_pw_type1": e_pw, "n_particles": len(parts),
           "frame": p["frame"], "start": p["start"]}
    print(f"sector: {p['bed']} bed, {len(parts)} discs, f = {p['f']} Hz, theta0 = {theta0} deg, frame {p['frame']}, "
          f"start {p['start']}, dt = {dt:.3g} s (t_c/{p['steps_per_contact']}), e_pp = {e_pp:.3f}, "
          f"e_pw = {e_pw:.3f}; {n_settle} settle + {n_osc} oscillation steps "
          f"(~{len(parts) * (n_settle + n_osc) / RATE[p['frame']] / 60 / p['nprocs']:.0f} min at "
          f"{RATE[p['frame']] / 1e6:.0f} M particle-steps/s per core)", flush=True)
    if os.path.exists(os.path.join(a.out, "sector.json")):
        os.remove(os.path.join(a.out, "sector.json"))       # written again when the run has finished
    for f in os.listdir(a.out):
        if f.startswith("walls_") and f.endswith(".stl") and os.environ.get("DRYCOAT_FRESH") == "1":
            os.remove(os.path.join(a.out, f))
    if a.dry_run:
        write_json_atomic(os.path.join(a.out, "sector.json"), rec, indent=1)
        return 0
    exe = DRIVER     # our fixes: frame/rotating, restart/exact (both frames)
    walls, restarted = 0.0, {}
    settled_ok = liggghts_run.dump_frames_steps(os.path.join(a.out, "settled.dump"))[-1:] == [n_settle] and \
        os.environ.get("DRYCOAT_FRESH") != "1" and n_settle > 0
    if not settled_ok:
        rc, wall, restarted["settle"] = run_phase(a.out, p, b, dt, "settle", n_settle, dump_every, theta0,
                                                  "initial.data", len(parts), exe)
        walls += wall
        why = check_log(a.out, "settle") or (f"LIGGGHTS failed (exit {rc}) in the settle" if rc else None)
        if why:
            print(f"sector: {why}", file=sys.stderr)
            return 3
        os.environ["DRYCOAT_FRESH"] = "1"     # a new settled bed: the oscillation starts afresh
    if n_osc:
        from drycoat.liggghts_dump import read_dump
        settled = read_dump(os.path.join(a.out, "settled.dump"))[-1]
        oscillation_start(p, b, settled, zw, os.path.join(a.out, "oscillation.data"), random.Random(p["seed"] + 1))
        rc, wall, restarted["oscillate"] = run_phase(a.out, p, b, dt, "oscillate", n_osc, dump_every, theta0,
                                                     "oscillation.data", len(parts), exe)
        walls += wall
        why = check_log(a.out, "oscillate") or (f"LIGGGHTS failed (exit {rc}) in the oscillation" if rc else None)
        if why:
            print(f"sector: {why}", file=sys.stderr)
            return 3
    loops = []
    for phase in ("settle", "oscillate"):       # the phases run now (a kept settled bed's log is older)
        log = os.path.join(a.out, f"log.liggghts.{phase}")
        if os.path.exists(log) and not (phase == "settle" and settled_ok):
            with open(log, errors="replace") as f:
                loops += liggghts_run.loop_times(f.read())
    rec.update(wall_s=walls, loop_s=loops, exit_code=0, restarted_from_step=restarted.get("oscillate"),
               restarted={k: v for k, v in restarted.items() if v is not None})
    # the steps the logs' loops ran: each phase from its restart step if it continued one
    steps = (0 if settled_ok else n_settle - (restarted.get("settle") or 0)) + \
        (n_osc - (restarted.get("oscillate") or 0) if n_osc else 0)
    rec["particle_steps_per_s"] = len(parts) * steps / sum(loops) if loops and sum(loops) > 0 else None
    write_json_atomic(os.path.join(a.out, "sector.json"), rec, indent=1)
    for phase in ("settle", "oscillate"):           # a finished run needs no restart files
        for _, f in liggghts_run.restart_files(a.out, phase):
            os.remove(f)
    print(f"sector: done in {walls:.0f} s"
          + (f" ({rec['particle_steps_per_s']:.3g} particle-steps/s)" if rec["particle_steps_per_s"] else "")
          + (f"; continued from restart files {rec['restarted']}" if rec["restarted"] else ""))
    return 0


if __name__ == "__main__":
    sys.exit(run_stage(main))
