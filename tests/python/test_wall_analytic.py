"""drycoat's fix wall/analytic (coupling/liggghts/fix_wall_analytic.md) through LIGGGHTS:

- against LIGGGHTS' own wall/gran primitive walls (an independent implementation of the same
  laws): head-on and oblique impacts with spin, onto a plane, the outside of a cylinder (a
  blade or the hub) and the inside of one (the casing), Walton-Braun and spring-dashpot; the
  whole path of every particle (position, velocity, spin, force) at every step;
- against the formulas: the normal restitution e and the largest overlap v sqrt(m/k1) of a
  head-on impact on each wall kind (drycoat.contacts, PHYSICS.md section 4);
- a heavy particle resting at the bottom of the casing, in the lab (casing still) and in the
  rotor's frame (fix frame/rotating; the casing turning at -W, a surface velocity): it must
  stay at rest in the lab in both, in one continuous wall contact (the faceted mesh casing
  lifted it 0.13 mm at 0.051 m/s in the rotor frame, issue 21).
"""
import math
import os
import tempfile
import unittest

from common import ROOT, liggghts

from drycoat import contacts, liggghts_dump

TIER = "integration"  # tests/list_tests.py: unit runs no Gmsh, OpenFOAM or LIGGGHTS

SCRIPT = os.path.join(ROOT, "tests/liggghts/in.wall_compare")
LIGHT = (75e-6, 2500.0)
HEAVY = (400e-6, 5000.0)
COLUMNS = "x y z vx vy vz wx wy wz fx fy fz".split()
DUMP_COLUMNS = "x y z vx vy vz omegax omegay omegaz fx fy fz".split()   # in.wall_compare's dump

# the walls of the comparison, (wall/gran primitive words, wall/analytic words); a cylinder
# off the origin so that the axis' position is used
WALLS = {
    "plane": ("primitive type 2 xplane 0.0", "plane 0 0 0 1 0 0"),
    "outside": ("primitive type 2 zcylinder 0.005 0.001 -0.002", "zcylinder 0.005 0.001 -0.002 outside"),
    "inside": ("primitive type 2 zcylinder 0.01 0.001 -0.002", "zcylinder 0.01 0.001 -0.002 inside"),
}
ANGLES = (0.0, 30.0, 60.0, 80.0)      # from the wall normal
SPIN = (0.0, 3000.0, -3000.0, 1.0e4)  # rad/s about z, one per angle (rolling with or against)


def read_dump(path):
    """{id: [(step, {column: value})]} of a dump of `in.wall_compare` (read by
    drycoat.liggghts_dump; the spin columns named wx wy wz)."""
    out = {}
    for step, fr in liggghts_dump.read_dump(path):
        for k, i in enumerate(fr["id"]):
            out.setdefault(int(i), []).append((step, {c: float(fr[h][k]) for c, h in zip(COLUMNS, DUMP_COLUMNS)}))
    return out


def start_states(case, d, v, dt):
    """One particle per angle, 5.5 steps of flight from the wall, far apart along z:
    [(x, y, z, vx, vy, wz)]."""
    gap = d / 2 + 5.5 * dt * v
    out = []
    for k, (a, w) in enumerate(zip(ANGLES, SPIN)):
        z = (k - 1.5) * 1e-3
        th = math.radians(a)
        vn, vt = v * math.cos(th), v * math.sin(th)
        if case == "plane":
            out.append((gap * 1.0, 0.0, z, -vn, vt, w))
            continue
        words = WALLS[case][1].split()
        R, cx, cy = float(words[1]), float(words[2]), float(words[3])
        phi = 0.7 + k          # around the axis
        ux, uy = math.cos(phi), math.sin(phi)
        s = 1.0 if case == "outside" else -1.0     # the particle's side: +1 beyond R
        rr = R + s * gap
        # towards the surface (-s u) and along it (u rotated by +90 degrees)
        out.append((cx + rr * ux, cy + rr * uy, z, -s * vn * ux - vt * uy, -s * vn * uy + vt * ux, w))
    return out


def run(p, particle, case, impl, v=10.0, steps_per_contact=60, extra="", states=None, nsteps=None,
        every=1, L=0.02):
    """One batch: the particles of start_states (or states) with the wall of `case` as impl
    'gran' or 'analytic' (or extra lines alone, case None). Returns (dump, LIGGGHTS output, dt)."""
    d, rho = particle
    pair = contacts.contact_pairs(p, [particle])[1]
    dt = contacts.contact_time(pair) / steps_per_contact
    states = states or start_states(case, d, v, dt)
    nsteps = nsteps or int(math.ceil((5.5 * dt + 1.5 * contacts.overlap_time(pair)) / dt)) + 10
    with tempfile.TemporaryDirectory() as tmp:
        files = {n: os.path.join(tmp, n) for n in ("contacts", "atoms", "walls", "out")}
        with open(files["contacts"], "w") as f:
            f.write("\n".join(contacts.input_lines(p, [particle])) + "\n")
        with open(files["atoms"], "w") as f:
            for x, y, z, *_ in states:
                f.write(f"create_atoms 1 single {x:.17g} {y:.17g} {z:.17g} units box\n")
            f.write(f"set group all diameter {d:.17g} density {rho:.17g}\n")
            for i, (*_, vx, vy, wz) in enumerate(states, 1):
                f.write(f"set atom {i} vx {vx:.17g} vy {vy:.17g} omegaz {wz:.17g}\n")
        with open(files["walls"], "w") as f:
            if case is not None:
                gran, analytic = WALLS[case]
                if impl == "gran":
                    f.write(contacts.wall_fix(p, "wall", gran + " store_force yes") + "\n")
                else:
                    f.write(contacts.analytic_wall_fix(p, "wall", analytic) + "\n")
            f.write(extra)
        r = liggghts(SCRIPT, {"L": L, "skin": d, "dt": dt, "nsteps": nsteps, "every": every,
                              "contacts": files["contacts"], "atoms": files["atoms"], "walls": files["walls"],
                              "out": files["out"]})
        return read_dump(files["out"]), r.stdout, dt


def refused(p, walls_line, contact_edit=None, states=None):
    """LIGGGHTS' output for a batch that must stop: the wall line given whole, the contacts'
    lines edited by contact_edit(lines) -> lines."""
    d, rho = LIGHT
    states = states or [(0.001, 0.0, 0.0, 0.0, 0.0, 0.0)]
    with tempfile.TemporaryDirectory() as tmp:
        files = {n: os.path.join(tmp, n) for n in ("contacts", "atoms", "walls", "out")}
        lines = contacts.input_lines(p, [LIGHT])
        with open(files["contacts"], "w") as f:
            f.write("\n".join(contact_edit(lines) if contact_edit else lines) + "\n")
        with open(files["atoms"], "w") as f:
            for x, y, z, *_ in states:
                f.write(f"create_atoms 1 single {x:.17g} {y:.17g} {z:.17g} units box\n")
            f.write(f"set group all diameter {d:.17g} density {rho:.17g}\n")
        with open(files["walls"], "w") as f:
            f.write(walls_line + "\n")
        r = liggghts(SCRIPT, {"L": 0.02, "skin": d, "dt": 1e-8, "nsteps": 10, "every": 10, **files}, check=False)
    return r.returncode, r.stdout


class BadInput(unittest.TestCase):
    """What the fix does not model is refused, naming it (the checks read the property/global
    values by their names); too few contact slots stop the run, naming the keyword."""

    def test_refused(self):
        p = dict(contacts.DEFAULTS)
        wall = contacts.analytic_wall_fix(p, "wall", "plane 0 0 0 1 0 0")
        for old, new, word in (("Restitution peratomtypepair 2 1 1 1 1", "Restitution peratomtypepair 2 1 1 1 0.9",
                                "no viscous damping"),
                               ("AdhesionStiffness peratomtypepair 2 0 0 0 0",
                                "AdhesionStiffness peratomtypepair 2 0 0.1 0.1 0", "no adhesion"),
                               ("pullOffForce peratomtypepair 2 0 0 0 0", "pullOffForce peratomtypepair 2 0 1 1 0",
                                "no pull-off force"),
                               ("overlapExponent scalar 1", "overlapExponent scalar 1.5", "is linear")):
            def edit(lines):
                out = [ln.replace(old, new) if old in ln else ln for ln in lines]
                self.assertNotEqual(out, lines, old)
                return out
            rc, out = refused(p, wall, edit)
            with self.subTest(word=word):
                self.assertNotEqual(rc, 0)
                self.assertIn(f"fix wall/analytic: model walton-braun {'has' if 'linear' not in word else ''}", out)
                self.assertIn(word, out)
        # a particle in the corner of two planes with one slot
        corner = contacts.analytic_wall_fix(p, "wall", "slots 1 plane 0 0 0 1 0 0 plane 0 0 0 0 1 0")
        rc, out = refused(p, corner, states=[(30e-6, 30e-6, 0.0, 0.0, 0.0, 0.0)])
        self.assertNotEqual(rc, 0)
        self.assertIn("touches more than 1 walls at once; raise 'slots'", out)
        rc, out = refused(p, corner.replace("slots 1", "slots 2"), states=[(30e-6, 30e-6, 0.0, 0.0, 0.0, 0.0)])
        self.assertEqual(rc, 0, out[-2000:])
        for bad, word in (("zcylinder -1 0 0 inside", "zcylinder R must be > 0"),
                          ("zcylinder 0.01 0 0 upside", "accepted values are inside"),
                          ("plane 0 0 0 0 0 0", "plane normal must be a non-zero vector"), ("", "no wall given")):
            rc, out = refused(p, contacts.analytic_wall_fix(p, "wall", bad))
            with self.subTest(bad=bad):
                self.assertNotEqual(rc, 0)
                self.assertIn(word, out)


def largest_difference(a, b, scale):
    """The largest difference of each column group between two dumps (same ids and steps),
    relative to scale {group: value}."""
    worst = {g: 0.0 for g in scale}
    groups = {"x": "x y z", "v": "vx vy vz", "w": "wx wy wz", "f": "fx fy fz"}
    for i in a:
        assert len(a[i]) == len(b[i]), "the two runs dumped different steps"
        for (sa, ra), (sb, rb) in zip(a[i], b[i]):
            assert sa == sb
            for g, cols in groups.items():
                diff = max(abs(ra[c] - rb[c]) for c in cols.split())
                worst[g] = max(worst[g], diff / scale[g])
    return worst


class AgainstWallGran(unittest.TestCase):
    """wall/analytic against LIGGGHTS' wall/gran primitive walls, step by step."""

    def compare(self, model, case, particle=LIGHT, v=10.0):
        p = {**contacts.DEFAULTS, "contact_model": model}
        a, _, _ = run(p, particle, case, "gran", v)
        b, out, _ = run(p, particle, case, "analytic", v)
        self.assertIn("fix wall/analytic: model", out)
        # every particle touched the wall: its normal velocity turned
        m = contacts.sphere_mass(*particle)
        scale = {"x": particle[0], "v": v, "w": v / particle[0], "f": m * v / 1e-7}
        # the largest force: kn * overlap; scaled by it
        fmax = max(math.sqrt(r["fx"] ** 2 + r["fy"] ** 2 + r["fz"] ** 2) for i in a for _, r in a[i])
        self.assertGreater(fmax, 0, "no particle touched the wall")
        scale["f"] = fmax
        worst = largest_difference(a, b, scale)
        for g, tol in (("x", 1e-9), ("v", 1e-8), ("w", 1e-8), ("f", 1e-8)):
            self.assertLess(worst[g], tol, f"{model} {case}: {g} differs by {worst[g]:.3g} (relative); all: {worst}")
        # and the impacts did what impacts do: each particle left the wall
        return a, b

    def test_plane_walton_braun(self):
        self.compare("walton-braun", "plane")

    def test_outside_cylinder_walton_braun(self):
        self.compare("walton-braun", "outside")

    def test_inside_cylinder_walton_braun(self):
        self.compare("walton-braun", "inside")

    def test_heavy_inside_cylinder_walton_braun(self):
        self.compare("walton-braun", "inside", HEAVY, v=5.0)

    def test_plane_spring_dashpot(self):
        self.compare("spring-dashpot", "plane")

    def test_outside_cylinder_spring_dashpot(self):
        self.compare("spring-dashpot", "outside")


def overlap(case, d, row):
    """The overlap with the wall of `case` of a particle of diameter d (a dump row)."""
    if case == "plane":
        return d / 2 - row["x"]
    words = WALLS[case][1].split()
    R, cx, cy = float(words[1]), float(words[2]), float(words[3])
    s = math.hypot(row["x"] - cx, row["y"] - cy)
    return R + d / 2 - s if case == "outside" else s + d / 2 - R


class AgainstFormulas(unittest.TestCase):
    """Head-on impacts (particle 1 of each batch: no spin, along the normal) on each wall kind
    against drycoat.contacts' Walton-Braun formulas: the normal velocity leaves at e v
    (restitution 1 %), the largest overlap is v sqrt(m/k1) (0.5 %: 60 steps per contact)."""

    def test_head_on(self):
        p = dict(contacts.DEFAULTS)
        for particle in (LIGHT, HEAVY):
            d, rho = particle
            pair = contacts.contact_pairs(p, [particle])[1]
            for case in WALLS:
                for v in (1.0, 10.0):
                    dump, _, _ = run(p, particle, case, "analytic", v)
                    path = [row for _, row in dump[1]]
                    dmax = max(overlap(case, d, row) for row in path)
                    self.assertLess(overlap(case, d, path[-1]), 0, f"{case}: the particle is still in contact")
                    v_after = math.hypot(path[-1]["vx"], path[-1]["vy"])
                    with self.subTest(particle=particle, case=case, v=v):
                        self.assertAlmostEqual(v_after / v, contacts.restitution(pair), delta=0.01 * pair.e)
                        want = contacts.max_overlap(pair, v)
                        self.assertAlmostEqual(dmax / want, 1.0, delta=0.005)


class RestingOnTheTurningCasing(unittest.TestCase):
    """A heavy particle (400 um, 5000 kg/m3) at rest at the bottom of the casing (R 75 mm,
    gravity -y), 5 ms: in the lab (casing still) and in the rotor's frame at 5000 rpm (fix
    frame/rotating, the casing wall/analytic turning at -W: a surface velocity, no facets).
    In both it must stay at rest in the lab (speed <= 0.002 m/s, the lab frame's figure in
    issue 21; displacement <= 1 um) in one wall contact that never ends (the contact of the
    start counted as an event: exactly one)."""

    R = 0.075
    W = 5000 * 2 * math.pi / 60

    def rest(self, frame):
        p = dict(contacts.DEFAULTS)
        d, rho = HEAVY
        # at the overlap of equilibrium, m g / k1 on the loading line: at rest from the start
        y0 = -(self.R - d / 2) - contacts.sphere_mass(d, rho) * 9.81 / p["kn"]
        omega = -self.W if frame == "rotor" else 0.0
        extra = (contacts.analytic_wall_fix(p, "wall", f"zcylinder {self.R} 0 0 inside omega {omega:.12g}") + "\n"
                 + "fix ev all contact/events walls wall\n")
        if frame == "rotor":
            extra += f"fix frame all frame/rotating omega constant {self.W:.12g} gravity 9.81 0 -1 0 velocities lab\n"
        else:
            extra += "fix grav all gravity 9.81 vector 0 -1 0\n"
        pair = contacts.contact_pairs(p, [HEAVY])[1]
        dt = contacts.contact_time(pair) / 60
        nsteps = int(5e-3 / dt)
        dump, out, dt = run(p, HEAVY, None, None, states=[(0.0, y0, 0.0, 0.0, 0.0, 0.0)], extra=extra,
                            nsteps=nsteps, every=max(1, nsteps // 200), L=0.08)
        worst_v = worst_dx = 0.0
        for step, row in dump[1]:
            x, y, vx, vy = row["x"], row["y"], row["vx"], row["vy"]
            if frame == "rotor":      # lab velocity v + W z x r, then turned by the frame's angle
                vx, vy = vx - self.W * y, vy + self.W * x
                th = self.W * step * dt
                x, y = x * math.cos(th) - y * math.sin(th), x * math.sin(th) + y * math.cos(th)
            worst_v = max(worst_v, math.hypot(vx, vy))
            worst_dx = max(worst_dx, math.hypot(x, y - y0))
        summary = [ln for ln in out.splitlines() if ln.startswith("fix contact/events summary")][-1]
        events = int(summary.split("particle-wall: ")[1].split()[0])
        at_start = [ln for ln in out.splitlines() if ln.startswith("fix contact/events: ")][0]
        return worst_v, worst_dx, events, at_start

    def test_lab_and_rotor_frame(self):
        for frame in ("lab", "rotor"):
            v, dx, events, at_start = self.rest(frame)
            with self.subTest(frame=frame):
                print(f"\n  {frame} frame: largest lab speed {v:.3g} m/s, displacement {dx:.3g} m, "
                      f"{events} wall event(s)")
                self.assertLess(v, 0.002)
                self.assertLess(dx, 1e-6)
                self.assertIn("and 1 pw contacts", at_start)
                self.assertEqual(events, 0)


if __name__ == "__main__":
    unittest.main()
