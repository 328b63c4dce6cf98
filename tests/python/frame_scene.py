"""A sector-like 2D container for the fix frame/rotating tests and benchmark: the shape of
dem/sector.py's unary bed (annular sector R1..R2, opening psi, pivot at the origin, symmetric
about -y; 49 chords per arc, so the bottom of each arc is a flat facet), its particle-wall
contact (hooke/stiffness, absolute damping) and a bed of discs on arcs from R2 inwards.
Walls, bed and data file are the scene's own (dem/sector.py); the LIGGGHTS input is the
test's.

The LIGGGHTS input is tests/liggghts/in.frame_container; `frame=0` runs it in the lab with
the walls turned by move/mesh riggle and fix gravity, `frame=1` with static walls, fix
frame/rotating (gravity in it) and the lab velocities converted to the frame, `frame=2`
with the container standing still (settling)."""
import math
import os

from common import ROOT
from drycoat import sector

INPUT = os.path.join(ROOT, "tests", "liggghts", "in.frame_container")

# dem/sector.py's unary bed (thesis table 7.1)
_U = sector.BEDS["unary"]
UNARY = {"R1": _U["R1"], "R2": _U["R2"], "psi_deg": _U["psi_deg"], "d": _U["types"][0]["d"],
         "kn_pp": _U["pp"]["kn"][0][0], "eta_pp": _U["pp"]["eta"][0][0], "kn_pw": _U["pw"]["kn"][0],
         "eta_pw": _U["pw"]["eta"][0], "mu": _U["pp"]["mu"], "density": 2500.0}
NSEG = sector.WALL_SEGMENTS


def polar_to_xy(r, phi):
    """Polar (r, phi from the downward vertical) -> x, y (container = lab at theta = 0)."""
    return r * math.sin(phi), -r * math.cos(phi)


def disc_mass(b):
    return b["density"] * math.pi * b["d"] ** 3 / 6


def rho2d(b):
    """2D density (per area) that gives a disc the mass of the sphere of the same diameter."""
    return 2.0 / 3.0 * b["density"] * b["d"]


def time_step(b, steps_per_contact=20):
    """t_c / steps_per_contact, t_c the particle-wall contact duration (the shorter one)."""
    m = disc_mass(b)
    tcs = []
    for kn, eta, ms in ((b["kn_pw"], b["eta_pw"], m), (b["kn_pp"], b["eta_pp"], m / 2)):
        tcs.append(math.pi / math.sqrt(kn / ms - (eta / (2 * ms)) ** 2))
    return min(tcs) / steps_per_contact


def write_walls_stl(path, b, zw, nseg=NSEG):
    """The four walls as a strip extruded in z (|z| <= zw): the scene's own (dem/sector.py)."""
    sector.write_walls_stl(path, b, zw, nseg)


def resting_disc(b, nseg=NSEG):
    """Centre of a disc resting under gravity (9.81, -y) on the outer arc's bottom facet, at
    the equilibrium overlap m g / kn."""
    half = math.radians(b["psi_deg"]) / 2
    floor = b["R2"] * math.cos(half / nseg)       # distance of the middle chord from the pivot
    overlap = disc_mass(b) * 9.81 / b["kn_pw"]
    return 0.0, -(floor - b["d"] / 2 + overlap)


def bed(b, n, rng, v_init=100.0):
    """n discs on arcs from R2 inwards (rows centred on phi = 0), random velocities uniform in
    +-v_init d per second, as dem/sector.py places its unary bed: (x, y, vx, vy)."""
    p = sector.parse_params(["bed=unary", f"n_scale={n / sector.BEDS['unary']['types'][0]['n']!r}",
                             f"v_init={v_init!r}", f"rho_p={b['density']!r}"])
    parts = sector.initial_particles(p, sector.bed_setup(p), rng)
    if len(parts) != n:
        raise ValueError(f"{n} discs asked, {len(parts)} placed")
    return [q[3:7] for q in parts]


def write_data(path, parts, b, zw):
    """parts: (x, y, vx, vy) or (x, y, vx, vy, wz) per disc; one particle type."""
    sector.write_data(path, [(1, b["d"], rho2d(b)) + tuple(q) for q in parts], {"R2": b["R2"], "types": [b]}, zw)


def prepare(folder, b, parts):
    """walls.stl and initial.data in folder; returns the variables in.frame_container needs
    besides frame, th0, f, dt, nsteps, every, out."""
    zw = 2 * b["d"]
    write_walls_stl(os.path.join(folder, "walls.stl"), b, 0.5 * zw)
    write_data(os.path.join(folder, "initial.data"), parts, b, zw)
    return {"data": os.path.join(folder, "initial.data"), "stl": os.path.join(folder, "walls.stl"),
            "kn_pp": b["kn_pp"], "eta_pp": b["eta_pp"], "kn_pw": b["kn_pw"], "eta_pw": b["eta_pw"], "mu": b["mu"],
            "skin": 0.25 * b["d"]}


def riggle_angle(th0_deg, f, dt, steps):
    """The angle move/mesh riggle has turned the mesh by after each step in `steps`: it adds
    theta0 w cos(w t_k) dt at t_k = k dt, k = 1..n (LIGGGHTS 3.8.0 mesh_mover_rotation.cpp)."""
    import numpy as np
    w = 2 * math.pi * f
    n = int(max(steps))
    inc = math.radians(th0_deg) * w * np.cos(w * dt * np.arange(1, n + 1)) * dt
    cum = np.concatenate([[0.0], np.cumsum(inc)])
    return cum[np.asarray(steps, dtype=int)]


def last_snapshot(path):
    """The last snapshot of in.frame_container's dump (id x y vx vy omegaz, sorted by id):
    a list of (x, y, vx, vy, wz)."""
    with open(path) as f:
        lines = f.read().splitlines()
    start = max(i for i, ln in enumerate(lines) if ln.startswith("ITEM: ATOMS")) + 1
    return [tuple(map(float, ln.split()[1:6])) for ln in lines[start:] if ln.strip()]
