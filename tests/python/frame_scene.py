"""A sector-like 2D container for the fix frame/rotating tests and benchmark: the shape of
dem/sector.py's unary bed (annular sector R1..R2, opening psi, pivot at the origin, symmetric
about -y; 49 chords per arc, so the bottom of each arc is a flat facet), its particle-wall
contact (hooke/stiffness, absolute damping) and a bed of discs on arcs from R2 inwards.
Built here (meshio, numpy) so the tests do not depend on the scene's driver.

The LIGGGHTS input is tests/liggghts/in.frame_container; `frame=0` runs it in the lab with
the walls turned by move/mesh riggle and fix gravity, `frame=1` with static walls, fix
frame/rotating (gravity in it) and the lab velocities converted to the frame, `frame=2`
with the container standing still (settling)."""
import math
import os

ROOT = os.path.abspath(os.path.join(os.path.dirname(__file__), "..", ".."))
INPUT = os.path.join(ROOT, "tests", "liggghts", "in.frame_container")

# dem/sector.py's unary bed (SPEC.md section 5)
UNARY = {"R1": 0.010, "R2": 0.030, "psi_deg": 60.0, "d": 0.4e-3, "kn_pp": 230.5, "eta_pp": 0.0013,
         "kn_pw": 461.0, "eta_pw": 0.0027, "mu": 0.5, "density": 2500.0}
NSEG = 49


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
    """The four walls as a strip extruded in z (|z| <= zw); radial walls cut into elements no
    longer than the outer chords (LIGGGHTS' mesh binning dislikes long elements)."""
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
            quad(polar_to_xy(R, -half + 2 * half * k / nseg), polar_to_xy(R, -half + 2 * half * (k + 1) / nseg))
    n = max(2, int(math.ceil((b["R2"] - b["R1"]) / (2 * half * b["R2"] / nseg))))
    for phi in (-half, half):
        for k in range(n):
            r0 = b["R1"] + (b["R2"] - b["R1"]) * k / n
            r1 = b["R1"] + (b["R2"] - b["R1"]) * (k + 1) / n
            quad(polar_to_xy(r0, phi), polar_to_xy(r1, phi))
    meshio.write(path, meshio.Mesh(np.array(pts), [("triangle", np.array(tris))]), file_format="stl", binary=False)


def resting_disc(b, nseg=NSEG):
    """Centre of a disc resting under gravity (9.81, -y) on the outer arc's bottom facet, at
    the equilibrium overlap m g / kn."""
    half = math.radians(b["psi_deg"]) / 2
    floor = b["R2"] * math.cos(half / nseg)       # distance of the middle chord from the pivot
    overlap = disc_mass(b) * 9.81 / b["kn_pw"]
    return 0.0, -(floor - b["d"] / 2 + overlap)


def bed(b, n, rng, v_init=100.0):
    """n discs on arcs from R2 inwards (rows centred on phi = 0), random velocities uniform in
    +-v_init d per second: (x, y, vx, vy)."""
    R1, R2, d = b["R1"], b["R2"], b["d"]
    half = math.radians(b["psi_deg"]) / 2
    gap = 1.02
    out, r, first = [], R2, True
    while len(out) < n:
        r_c = r - d / 2 * gap if first else r - d * gap * math.sqrt(3) / 2
        first = False
        if r_c - d / 2 < R1:
            raise ValueError("the discs do not fit in the container")
        dphi = d * gap / r_c
        phi_max = half - (d * gap / 2) / r_c
        m = min(n - len(out), int(2 * phi_max / dphi) + 1)
        for k in range(m):
            x, y = polar_to_xy(r_c, (k - (m - 1) / 2) * dphi)
            v = v_init * d
            out.append((x, y, rng.uniform(-v, v), rng.uniform(-v, v)))
        r = r_c
    return out


def write_data(path, parts, b, zw):
    """parts: (x, y, vx, vy) or (x, y, vx, vy, wz) per disc."""
    R2, d, rho = b["R2"], b["d"], rho2d(b)
    with open(path, "w") as f:
        f.write("drycoat frame/rotating container scene\n\n")
        f.write(f"{len(parts)} atoms\n2 atom types\n\n")
        f.write(f"{-1.2 * R2:.9g} {1.2 * R2:.9g} xlo xhi\n{-1.2 * R2:.9g} {0.5 * R2:.9g} ylo yhi\n"
                f"{-zw:.9g} {zw:.9g} zlo zhi\n\nAtoms\n\n")
        for i, q in enumerate(parts, 1):
            f.write(f"{i} 1 {d:.9g} {rho:.9g} {q[0]:.17g} {q[1]:.17g} 0\n")
        f.write("\nVelocities\n\n")
        for i, q in enumerate(parts, 1):
            wz = q[4] if len(q) > 4 else 0.0
            f.write(f"{i} {q[2]:.17g} {q[3]:.17g} 0 0 0 {wz:.17g}\n")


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
    start = max(i for i, l in enumerate(lines) if l.startswith("ITEM: ATOMS")) + 1
    return [tuple(map(float, l.split()[1:6])) for l in lines[start:] if l.strip()]
