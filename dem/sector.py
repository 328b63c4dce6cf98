#!/usr/bin/python3
"""Oscillating sectorial container: 2D DEM of unary and binary beds (thesis chapter 7;
PHYSICS.md section 5). No CFD and no drag: it runs Debian's plain `liggghts`.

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

sys.path.insert(0, os.path.join(os.path.dirname(os.path.dirname(os.path.abspath(__file__))), "postprocess"))
from params import Param, ParamError, ParamSet  # noqa: E402
sys.path.insert(0, os.path.dirname(os.path.abspath(__file__)))
import liggghts_run  # noqa: E402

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
    Param("g", 9.81, "m/s2", "gravity", (0.0, 1000.0)),
    Param("v_init", 100.0, "d/s", "half range of the random start velocities, particle diameters per second",
          (0.0, 1e4)),
])
DEFAULTS = PARAMS.defaults()


def parse_params(pairs):
    return PARAMS.parse(pairs)


def check(p):
    """Every check that needs no run: the bed fits the container, the contacts rebound
    (not overdamped) and give a time step."""
    b = bed_setup(p)
    time_step(b, p["steps_per_contact"])
    initial_particles(p, b, random.Random(1))
    return p


def bed_setup(p):
    """The bed's table values with the parameter overrides applied (all SI)."""
    b = json.loads(json.dumps(BEDS[p["bed"]]))
    nt = len(b["types"])
    ks, es = p["stiffness_scale"], p["damping_scale"]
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
        t["rho2d"] = 2.0 / 3.0 * p["rho_p"] * t["d"]
    if p["theta0_deg"] >= 0:
        b["theta0_deg"] = p["theta0_deg"]
    return b


def contact_time(kn, eta, mstar):
    """Duration of a linear spring-dashpot contact: pi / sqrt(kn/m* - (eta/2m*)^2)."""
    w2 = kn / mstar - (eta / (2 * mstar)) ** 2
    if w2 <= 0:
        raise ParamError("overdamped contact (eta too large for kn): no rebound; lower damping_scale")
    return math.pi / math.sqrt(w2)


def restitution(kn, eta, mstar):
    """Coefficient of restitution of the linear spring-dashpot: exp(-pi z / sqrt(1 - z^2)),
    z = eta / (2 sqrt(kn m*))."""
    z = eta / (2 * math.sqrt(kn * mstar))
    return math.exp(-math.pi * z / math.sqrt(1 - z * z))


def time_step(b, spc):
    tcs = []
    ts = b["types"]
    for i, ti in enumerate(ts):
        for j, tj in enumerate(ts):
            ms = ti["mass"] * tj["mass"] / (ti["mass"] + tj["mass"])
            tcs.append(contact_time(b["kn_pp"][i][j], b["eta_pp"][i][j], ms))
        tcs.append(contact_time(b["kn_pw"][i], b["eta_pw"][i], ti["mass"]))
    tc = min(tcs)
    return tc / spc, tc


# ----------------------------------------------------------------------------------
def container_to_lab(r, phi, theta=0.0):
    """Polar (r, phi from the downward vertical) in the container -> lab x, y."""
    a = phi + theta
    return r * math.sin(a), -r * math.cos(a)


def initial_particles(p, b, rng):
    """Discs on arcs from R2 inwards; binary: large layers first (at the bottom)."""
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
        while left > 0:
            r_c = r - d / 2 * gap if first else r - d * gap * math.sqrt(3) / 2
            first = False
            if r_c - d / 2 < R1:
                raise ParamError(f"n_scale={p['n_scale']:g}: the {t['n']} {t['name']} discs (d = {t['d']:g} m) do not fit in the "
                                 f"container of the {p['bed']} bed (R1 {R1:g} m, R2 {R2:g} m); lower n_scale")
            # angular room: keep the disc off the radial walls
            dphi = d * gap / r_c
            phi_max = half - (d * gap / 2) / r_c
            m = int(2 * phi_max / dphi) + 1
            n_row = min(left, m)               # rows centred on phi = 0: a symmetric bed
            for k in range(n_row):
                phi = (k - (n_row - 1) / 2) * dphi
                x, y = container_to_lab(r_c, phi)
                v = p["v_init"] * d
                out.append((ti + 1, d, t["rho2d"], x, y, rng.uniform(-v, v), rng.uniform(-v, v)))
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
    meshio.write(path, meshio.Mesh(np.array(pts), [("triangle", np.array(tris))]), file_format="stl", binary=False)


def write_data(path, parts, b, zw):
    R2 = b["R2"]
    with open(path, "w") as f:
        f.write("drycoat sector container initial state\n\n")
        f.write(f"{len(parts)} atoms\n{len(b['types']) + 1} atom types\n\n")
        f.write(f"{-1.2 * R2:.9g} {1.2 * R2:.9g} xlo xhi\n{-1.2 * R2:.9g} {0.5 * R2:.9g} ylo yhi\n"
                f"{-zw:.9g} {zw:.9g} zlo zhi\n\nAtoms\n\n")
        for i, (t, d, rho, x, y, vx, vy) in enumerate(parts, 1):
            f.write(f"{i} {t} {d:.9g} {rho:.9g} {x:.12g} {y:.12g} 0\n")
        f.write("\nVelocities\n\n")
        for i, (t, d, rho, x, y, vx, vy) in enumerate(parts, 1):
            f.write(f"{i} {vx:.9g} {vy:.9g} 0 0 0 0\n")


def matrix(values):
    return " ".join(f"{v:.9g}" for row in values for v in row)


FMT = "%d %d %.10g %.10g %.17g %.17g %.10g %.10g %.10g"   # full precision for positions


def write_input(path, p, b, dt, n_settle, n_osc, dump_every, theta0):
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
    period = 1.0 / p["f"]
    dmax = max(t["d"] for t in b["types"])
    txt = f"""# drycoat oscillating sectorial container ({p['bed']} bed), generated by dem/sector.py
atom_style      granular
atom_modify     map array sort 0 0
dimension       2
boundary        f f p
newton          off
communicate     single vel yes
units           si
read_data       initial.data
neighbor        {0.25 * dmax:.6g} bin
neigh_modify    delay 0
fix m_kn  all property/global kn peratomtypepair {W} {matrix(full_kn)}
fix m_kt  all property/global kt peratomtypepair {W} {matrix(full_kn)}
fix m_gn  all property/global gamman_abs peratomtypepair {W} {matrix(full_eta)}
fix m_gt  all property/global gammat_abs peratomtypepair {W} {matrix([[0.0] * W for _ in range(W)])}
fix m_mu  all property/global coefficientFriction peratomtypepair {W} {matrix(mu)}
pair_style      gran model hooke/stiffness tangential history absolute_damping on tangential_damping off
pair_coeff      * *
timestep        {dt:.9g}
fix             grav all gravity {p['g']:.9g} vector 0 -1 0
fix             box all mesh/surface file walls.stl type {W}
fix             walls all wall/gran model hooke/stiffness tangential history mesh n_meshes 1 meshes box absolute_damping on tangential_damping off
fix             integr all nve/sphere
fix             twod all enforce2d
compute         ke all ke
thermo_style    custom step time atoms c_ke cpu
thermo          {max(1000, n_settle // 10)}
thermo_modify   lost error norm no
# settle with the container still; the settled state goes to settled.dump
dump            settled all custom {max(1, n_settle)} settled.dump id type radius mass x y vx vy omegaz
dump_modify     settled sort id format "{FMT}"
run             {n_settle}
undump          settled
reset_timestep  0
# oscillate: theta = theta0 sin(2 pi f t) from theta = 0, theta' = 2 pi f theta0
fix             shake all move/mesh mesh box riggle origin 0 0 0 axis 0 0 1 period {period:.12g} amplitude {theta0:.12g}
dump            traj all custom {dump_every} dump.sector id type radius mass x y vx vy omegaz
dump_modify     traj sort id format "{FMT}"
dump            walls all mesh/stl {dump_every} walls_*.stl box
run             {n_osc}
"""
    open(path, "w").write(txt)


def main(argv=None):
    ap = argparse.ArgumentParser(description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter)
    ap.add_argument("--out", required=True)
    ap.add_argument("--force", action="store_true")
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
    if os.path.exists(os.path.join(a.out, "sector.json")) and not a.force:
        print(f"sector: {a.out} already holds a run; use --force to overwrite", file=sys.stderr)
        return 2
    os.makedirs(a.out, exist_ok=True)
    rng = random.Random(p["seed"])
    dmax = max(t["d"] for t in b["types"])
    zw = 2 * dmax       # box half-thickness (z periodic); the wall strip spans half of it
    try:
        parts = initial_particles(p, b, rng)
    except ParamError as e:
        print(f"sector: {e}", file=sys.stderr)
        return 2
    write_walls_stl(os.path.join(a.out, "walls.stl"), b, 0.5 * zw)
    write_data(os.path.join(a.out, "initial.data"), parts, b, zw)
    period = 1.0 / p["f"]
    n_settle = int(round(p["settle"] / dt))
    dump_every = max(1, int(round(period / p["dumps_per_cycle"] / dt)))
    n_osc = 0 if a.settle_only else int(round(p["cycles"] * p["dumps_per_cycle"])) * dump_every   # ends on a dump
    theta0 = b["theta0_deg"]
    write_input(os.path.join(a.out, "in.sector"), p, b, dt, n_settle, n_osc, dump_every, theta0)
    ts = b["types"]
    e_pp = restitution(b["kn_pp"][0][0], b["eta_pp"][0][0], ts[0]["mass"] / 2)
    e_pw = restitution(b["kn_pw"][0], b["eta_pw"][0], ts[0]["mass"])
    rec = {"params": p, "bed": {k: b[k] for k in ("R1", "R2", "psi_deg", "theta0_deg", "types", "kn_pp", "eta_pp",
                                                  "kn_pw", "eta_pw", "mu_pp", "mu_pw")},
           "dt": dt, "contact_time": tc, "n_settle": n_settle, "n_osc": n_osc, "dump_every": dump_every,
           "restitution_pp_type1": e_pp, "restitution_pw_type1": e_pw, "n_particles": len(parts)}
    print(f"sector: {p['bed']} bed, {len(parts)} discs, f = {p['f']} Hz, theta0 = {theta0} deg, "
          f"dt = {dt:.3g} s (t_c/{p['steps_per_contact']}), e_pp = {e_pp:.3f}, e_pw = {e_pw:.3f}; "
          f"{n_settle} settle + {n_osc} oscillation steps "
          f"(~{len(parts) * (n_settle + n_osc) / 5e6 / 60 / p['nprocs']:.0f} min at 5 M particle-steps/s per core)")
    if a.dry_run:
        json.dump(rec, open(os.path.join(a.out, "sector.json"), "w"), indent=1)
        return 0
    # (-screen none crashes the STL reader: the screen output goes to liggghts.out)
    cmd = liggghts_run.mpirun(p["nprocs"], "liggghts", "in.sector")
    rc, wall, _ = liggghts_run.run(cmd, a.out, [n_settle, n_osc], len(parts), dt, label="dem", reset_each_run=True)
    log = open(os.path.join(a.out, "log.liggghts"), errors="replace").read()
    rec["wall_s"] = wall
    rec["exit_code"] = rc
    loops = [float(l.split()[3]) for l in log.splitlines() if l.startswith("Loop time of")]
    rec["loop_s"] = loops
    steps = n_settle + n_osc
    rec["particle_steps_per_s"] = len(parts) * steps / sum(loops) if loops else None
    json.dump(rec, open(os.path.join(a.out, "sector.json"), "w"), indent=1)
    bad = [l for l in log.splitlines() if l.strip() and l.split()[0].isdigit() and
           any(w.lower() in ("nan", "-nan", "inf", "-inf") for w in l.split())]
    if bad:
        print(f"sector: the run diverged (NaN/inf in the thermo output, first at step {bad[0].split()[0]}); "
              f"lower the time step (steps_per_contact up); see {a.out}/log.liggghts", file=sys.stderr)
        return 3
    if rc != 0 or "ERROR" in log:
        err = [l for l in log.splitlines() if "ERROR" in l][:3]
        print(f"sector: LIGGGHTS failed (exit {rc}): {' '.join(err)}; see {a.out}/log.liggghts", file=sys.stderr)
        return 3
    print(f"sector: done in {wall:.0f} s ({rec['particle_steps_per_s']:.3g} particle-steps/s)")
    return 0


if __name__ == "__main__":
    sys.exit(main())
