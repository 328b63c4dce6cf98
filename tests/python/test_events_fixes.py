"""fix contact/events and fix exit/zone through the LIGGGHTS driver, against expectations that
do not use them: contacts and their onsets recounted from a dump of every step (and the
analytic contact time of the linear spring-dashpot), arrival steps from free flight, arcs and
frame angles from the geometry.
(a) contact/events: a head-on collision of two spheres, a resting contact (pushed together,
    overdamped; from apart and from an initial overlap), a sphere bouncing between two
    primitive walls, a sphere bouncing to rest on a mesh floor; one and two MPI ranks (the
    collision across the ranks' boundary; a bed with migration, the same counts);
(b) exit/zone: spheres flying radially into the casing, half of it an exit arc: exactly the
    ones that reach the arc re-enter, on the inner cylinder, without overlaps, at rest; the
    number of particles is conserved; a seed gives one result; with frame_omega the arc stays
    in the lab while the scene turns; a re-entry that cannot be placed stops the run;
(c) bad arguments refused with a message naming the keyword and the accepted values;
(d) speed/max: the fastest of four free spheres under gravity and the particle-steps above a
    limit, against the free-flight speeds, also relative to walls turning about z; continued
    from a restart file; on one and two ranks."""
import math
import os
import re
import sys
import tempfile
import unittest

import numpy as np

from common import ROOT, liggghts

TIER = "integration"  # tests/list_tests.py: unit runs no Gmsh, OpenFOAM or LIGGGHTS

LIG = os.path.join(ROOT, "tests", "liggghts")
PAIR = os.path.join(LIG, "in.events_pair")
WALL = os.path.join(LIG, "in.events_wall")
EXIT = os.path.join(LIG, "in.exit_zone")
BED = os.path.join(LIG, "in.events_bed")

D = 0.001                 # sphere diameter (m) in all three inputs
R = D / 2
M = 2500 * math.pi / 6 * D ** 3
KN = 100.0                # N/m
DT = 5e-6


def log(msg):
    print(msg, file=sys.stderr)


def read_dump(path):
    """LIGGGHTS custom dump (sorted by id) -> (steps, frames): frames[k] = array (natoms, ncols)."""
    steps, frames = [], []
    with open(path) as f:
        lines = f.read().splitlines()
    i = 0
    while i < len(lines):
        if lines[i].startswith("ITEM: TIMESTEP"):
            steps.append(int(lines[i + 1]))
            i += 2
        elif lines[i].startswith("ITEM: NUMBER OF ATOMS"):
            n = int(lines[i + 1])
            i += 2
        elif lines[i].startswith("ITEM: ATOMS"):
            frames.append(np.array([[float(v) for v in ln.split()] for ln in lines[i + 1:i + 1 + n]]))
            i += 1 + n
        else:
            i += 1
    return np.array(steps), frames


def parse_line(out, key):
    """'KEY name value name value ...' printed by the input -> dict."""
    for line in out.splitlines():
        if line.startswith(key + " "):
            v = line.split()[1:]
            return {v[k]: float(v[k + 1]) for k in range(0, len(v) - 1, 2)}
    raise AssertionError(f"no '{key}' line in the output:\n{out[-3000:]}")


def onsets(flags):
    """Per-step contact flags (steps 0..N) -> (contacts that begin in steps 1..N, contact-steps in 1..N)."""
    f = np.asarray(flags, dtype=bool)
    return int(np.sum(f[1:] & ~f[:-1])), int(np.sum(f[1:]))


def contact_time(m_eff, k, gamma):
    """Duration of positive overlap of the linear spring-dashpot: pi / omega_d."""
    return math.pi / math.sqrt(k / m_eff - (gamma / (2 * m_eff)) ** 2)


class PairEvents(unittest.TestCase):
    def run_pair(self, x1, x2, v1, v2, push, gn, nsteps, initial="skip", nprocs=1):
        with tempfile.TemporaryDirectory() as tmp:
            out = os.path.join(tmp, "traj")
            r = liggghts(PAIR, {"x1": x1, "x2": x2, "v1": v1, "v2": v2, "push": push, "kn": KN, "gn": gn, "dt": DT,
                                "nsteps": nsteps, "initial": initial, "out": out, "px": nprocs}, nprocs=nprocs)
            steps, frames = read_dump(out)
            _, counts = read_dump(out + ".counts")
        self.assertTrue(np.array_equal(steps, np.arange(nsteps + 1)))
        gap = np.array([np.linalg.norm(f[1, 1:4] - f[0, 1:4]) for f in frames]) - D
        self.last_gap = gap
        ev = parse_line(r.stdout, "EVENTS")
        return ev, gap < 0, counts[-1], r.stdout

    def test_head_on_collision(self):
        gn = 0.002
        ev, touch, counts, out = self.run_pair(-0.00055, 0.00055, 0.1, -0.1, 0, gn, 400)
        n_on, n_steps = onsets(touch)
        tc = contact_time(M / 2, KN, gn) / DT
        log(f"\n  (a) head-on, 0.2 m/s: {ev['pp']:.0f} pp event(s), {ev['pp_csteps']:.0f} contact-steps; dump: "
            f"{n_on} onset(s), {n_steps} steps with overlap; analytic t_c/dt {tc:.2f}; pw events {ev['pw']:.0f}")
        self.assertEqual(n_on, 1)
        self.assertEqual(ev["pp"], 1)
        self.assertEqual(ev["pp_csteps"], n_steps)
        self.assertLessEqual(abs(n_steps - tc), 1.0)
        self.assertEqual(ev["pw"], 0)
        self.assertEqual(ev["pw_csteps"], 0)
        self.assertEqual(ev["pp_now"], 0)
        self.assertEqual(counts[:, 1].tolist(), [1, 1])      # each sphere took part in one event
        self.assertEqual(counts[:, 2].tolist(), [0, 0])
        self.assertIn("fix contact/events summary: 400 steps, 2 particles in the group; particle-particle: 1 "
                      "events", out)
        # contact area of the ended contact (coating time): pi a^2, a^2 = 2 delta_max R* = delta_max
        # D/2 for equal spheres (the circle where they meet; the thesis' a = sqrt(d R)), with
        # delta_max the largest overlap the dump shows (every step), itself within 2 % of the
        # damped spring's v/w0 exp(-z/s atan(s/z)) (z = gn / (2 sqrt(k m*)), s = sqrt(1 - z^2))
        delta_max = float(-self.last_gap[touch].min())
        self.assertAlmostEqual(ev["pp_area"], math.pi * delta_max * D / 2, delta=1e-9 * ev["pp_area"])
        # the same circle from the two spheres' geometry at the largest overlap (exact)
        dc = D - delta_max
        a2 = (D / 2) ** 2 - (dc / 2) ** 2
        self.assertAlmostEqual(ev["pp_area"] / (math.pi * a2), 1.0, delta=delta_max / D)   # first order in delta/R
        z = gn / (2 * math.sqrt(KN * M / 2))
        s = math.sqrt(1 - z * z)
        analytic = 0.2 * math.sqrt(M / 2 / KN) * math.exp(-z / s * math.atan(s / z))
        self.assertLess(abs(delta_max / analytic - 1), 0.02)

    def test_collision_across_two_ranks(self):
        # px = 2: the spheres, either side of x = 0, are owned by different ranks
        ev1, _, c1, _ = self.run_pair(-0.00055, 0.00055, 0.1, -0.1, 0, 0.002, 400)
        ev2, _, c2, out = self.run_pair(-0.00055, 0.00055, 0.1, -0.1, 0, 0.002, 400, nprocs=2)
        self.assertIn("2 by 1 by 1 MPI processor grid", out)
        self.assertEqual(ev2, ev1)
        self.assertEqual(ev2["pp"], 1)
        self.assertTrue(np.array_equal(c1, c2))

    def test_resting_contact_from_apart(self):
        # pushed together by 1e-4 N each, damping 3x critical: one approach, no parting
        gn = 3 * 2 * math.sqrt(M / 2 * KN)
        ev, touch, counts, _ = self.run_pair(-0.000505, 0.000505, 0, 0, 1e-4, gn, 2000)
        n_on, n_steps = onsets(touch)
        log(f"\n  (a) resting contact (pushed, overdamped): {ev['pp']:.0f} event over {ev['pp_csteps']:.0f} "
            f"contact-steps (dump: {n_on} onset, {n_steps} steps with overlap)")
        self.assertEqual(n_on, 1)
        self.assertGreater(n_steps, 1500)
        self.assertEqual(ev["pp"], 1)
        self.assertEqual(ev["pp_csteps"], n_steps)
        self.assertEqual(ev["pp_now"], 1)
        self.assertEqual(ev["pp_step"], 0)
        self.assertEqual(counts[:, 1].tolist(), [1, 1])

    def test_initial_contact(self):
        # overlapping from the start: not an event by default, one with 'initial count'
        gn = 3 * 2 * math.sqrt(M / 2 * KN)
        for initial, expected in (("skip", 0), ("count", 1)):
            with self.subTest(initial=initial):
                ev, touch, counts, out = self.run_pair(-0.0004995, 0.0004995, 0, 0, 1e-4, gn, 500, initial)
                self.assertTrue(touch.all())
                self.assertEqual(ev["pp"], expected)
                self.assertEqual(ev["pp_csteps"], 500)
                self.assertEqual(ev["pp_now"], 1)
                self.assertEqual(counts[:, 1].tolist(), [expected, expected])
                self.assertIn("now 1 pp and 0 pw contacts", out)


class WallEvents(unittest.TestCase):
    def run_wall(self, var, nsteps):
        with tempfile.TemporaryDirectory() as tmp:
            out = os.path.join(tmp, "traj")
            stl = os.path.join(tmp, "floor.stl")
            with open(stl, "w") as f:   # a 20 mm square in z = 0, two triangles, normal +z
                f.write("solid floor\n")
                for tri in (((-0.01, -0.01), (0.01, -0.01), (0.01, 0.01)),
                            ((-0.01, -0.01), (0.01, 0.01), (-0.01, 0.01))):
                    f.write("facet normal 0 0 1\nouter loop\n")
                    for p in tri:
                        f.write(f"vertex {p[0]} {p[1]} 0\n")
                    f.write("endloop\nendfacet\n")
                f.write("endsolid floor\n")
            base = {"mode": 1, "x0": 0, "vx": 0, "L": 0.005, "z0": 0, "stl": stl, "kn": KN, "gn": 0, "dt": DT,
                    "nsteps": nsteps, "out": out}
            base.update(var)
            r = liggghts(WALL, base)
            steps, frames = read_dump(out)
            _, counts = read_dump(out + ".counts")
        self.assertTrue(np.array_equal(steps, np.arange(nsteps + 1)))
        return parse_line(r.stdout, "EVENTS"), np.array([f[0, 1:4] for f in frames]), counts[-1]

    def test_bounces_between_two_walls(self):
        L, v0, n = 0.005, 0.5, 20000
        ev, x, counts = self.run_wall({"mode": 1, "vx": v0, "L": L}, n)
        on_hi, st_hi = onsets(x[:, 0] + R > L)
        on_lo, st_lo = onsets(x[:, 0] - R < -L)
        # undamped: contact onsets at t1 + k (2 (L - r)/v0 + t_c), t_c = pi sqrt(m/k)
        tc = contact_time(M, KN, 0)
        t1, period = (L - R) / v0, 2 * (L - R) / v0 + tc
        analytic = int(math.floor((n * DT - t1) / period)) + 1
        log(f"\n  (a) sphere between two walls, {n} steps: {ev['pw']:.0f} pw events, {ev['pw_csteps']:.0f} "
            f"contact-steps; dump: {on_hi} + {on_lo} onsets, {st_hi + st_lo} steps in contact; analytic {analytic} "
            f"bounces, t_c/dt {tc / DT:.2f}")
        self.assertEqual(analytic, 5)
        self.assertEqual(on_hi + on_lo, analytic)
        self.assertEqual(ev["pw"], analytic)
        self.assertEqual(ev["pw_csteps"], st_hi + st_lo)
        self.assertLessEqual(abs((st_hi + st_lo) / analytic - tc / DT), 1.0)
        self.assertEqual(ev["pp"], 0)
        self.assertEqual(counts[0, 2], analytic)

    def test_bounces_to_rest_on_a_mesh_floor(self):
        # damped (e = 0.66): the sphere bounces ever lower, then rests on the floor
        n = 30000
        ev, x, counts = self.run_wall({"mode": 2, "x0": 0.002, "z0": 0.003, "gn": 0.003}, n)
        on, st = onsets(x[:, 2] < R)
        touch = x[:, 2] < R
        last_on = int(np.nonzero(touch[1:] & ~touch[:-1])[0][-1]) + 1
        log(f"\n  (a) sphere dropped on a mesh floor: {ev['pw']:.0f} pw events, {ev['pw_csteps']:.0f} contact-steps, "
            f"in contact at the end: {ev['pw_now']:.0f}; dump: {on} onsets, {st} steps in contact, the last contact "
            f"lasts {n - last_on + 1} steps")
        self.assertGreater(on, 3)
        self.assertEqual(ev["pw"], on)
        self.assertEqual(ev["pw_csteps"], st)
        self.assertEqual(ev["pw_now"], 1)
        self.assertGreater(n - last_on, 5000)     # the resting contact: one event over thousands of steps
        self.assertEqual(counts[0, 2], on)


class BedEvents(unittest.TestCase):
    """tests/liggghts/in.events_bed, one layer (1860 spheres) falling and colliding for 2000
    steps, on one and on two ranks (px 2: particles cross between them)."""

    def run_bed(self, nprocs):
        with tempfile.TemporaryDirectory() as tmp:
            out = os.path.join(tmp, "counts")
            r = liggghts(BED, {"layers": 1, "nsteps": 2000, "events": 1, "exit": 0, "out": out, "px": nprocs},
                         nprocs=nprocs)
            _, frames = read_dump(out)
        thermo = None
        for line in r.stdout.splitlines():
            v = line.split()
            if len(v) == 10 and v[0] == "2000":
                thermo = [float(a) for a in v[2:]]
        self.assertIsNotNone(thermo, r.stdout[-2000:])
        last = frames[-1]
        # the same sphere has another ID on two ranks (create_atoms numbers per rank): match by position
        rows = sorted(tuple(np.round(row[1:4], 9)) + (row[4], row[5]) for row in last)
        return thermo, np.array(rows), r.stdout

    def test_one_and_two_ranks_agree(self):
        g1, rows1, _ = self.run_bed(1)
        g2, rows2, out = self.run_bed(2)
        log(f"\n  (a) bed of {len(rows1)} spheres, 2000 steps: pp events {g1[2]:.0f}, pw events {g1[3]:.0f}, "
            f"contact-steps {g1[4]:.0f} / {g1[5]:.0f}, contacts now {g1[6]:.0f} / {g1[7]:.0f}; per sphere: sum pp "
            f"{rows1[:, 3].sum():.0f}, sum pw {rows1[:, 4].sum():.0f}; two ranks: {'the same' if g1 == g2 else g2}")
        self.assertIn("2 by 1 by 1 MPI processor grid", out)
        self.assertEqual(g1, g2)
        self.assertTrue(np.array_equal(rows1, rows2))
        self.assertGreater(g1[2], 1000)
        self.assertGreater(g1[3], 500)
        self.assertEqual(rows1[:, 3].sum(), 2 * g1[2])    # each pp event counts at both spheres
        self.assertEqual(rows1[:, 4].sum(), g1[3])
        self.assertGreater(g1[4] / g1[2], 40)               # contacts last tens of steps


class ExitZone(unittest.TestCase):
    """Ten spheres between the hub (r = 10 mm) and the casing (r = 30 mm), flying radially
    outward in the lab: 1..8 at 1 m/s from r0 at lab angles 22.5 + 45 k deg, 9 at 0.5 m/s at
    90 deg, 10 at 0.5 m/s at 270 deg (they do not reach the casing within the run)."""
    R_IN, R_OUT, ZH = 0.01, 0.03, 0.004
    R0 = 0.02 + 0.5 * DT * 1.0            # the touch falls half a step away from a step
    NSTEPS = 2500
    W_QUARTER = 0.5 * math.pi / (1900 * DT)   # frame turned by 90 deg when 1..8 touch (step 1900)

    def particles(self):
        p = [(math.radians(22.5 + 45 * k), 1.0) for k in range(8)] + [(math.pi / 2, 0.5), (1.5 * math.pi, 0.5)]
        return [(self.R0 * math.cos(a), self.R0 * math.sin(a), 0.0, u * math.cos(a), u * math.sin(a)) for a, u in p]

    def write_data(self, path, parts):
        with open(path, "w") as f:
            f.write(f"exit/zone test\n\n{len(parts)} atoms\n1 atom types\n\n-0.04 0.04 xlo xhi\n-0.04 0.04 ylo yhi\n"
                    "-0.01 0.01 zlo zhi\n\nAtoms\n\n")
            for i, q in enumerate(parts, 1):
                f.write(f"{i} 1 {D} 2500 {q[0]:.17g} {q[1]:.17g} {q[2]:.17g}\n")
            f.write("\nVelocities\n\n")
            for i, q in enumerate(parts, 1):
                f.write(f"{i} {q[3]:.17g} {q[4]:.17g} 0 0 0 0\n")

    def run_exit(self, parts=None, omega=0.0, seed=7, skin=0.0, nsteps=None, arc=(0, 180), check=True, extra=None):
        nsteps = nsteps or self.NSTEPS
        with tempfile.TemporaryDirectory() as tmp:
            data, out = os.path.join(tmp, "initial.data"), os.path.join(tmp, "traj")
            self.write_data(data, parts or self.particles())
            script = EXIT
            if extra:
                script = os.path.join(tmp, "in.exit")
                with open(EXIT) as f:
                    text = f.read()
                for old, new in extra:
                    self.assertIn(old, text)
                    text = text.replace(old, new)
                with open(script, "w") as f:
                    f.write(text)
            r = liggghts(script, {"data": data, "omega": omega, "arc1": arc[0], "arc2": arc[1], "seed": seed,
                                  "skin": skin, "kn": KN, "dt": DT, "nsteps": nsteps, "out": out}, check=check)
            if not check:
                return r
            steps, frames = read_dump(out)
        return r, steps, frames

    def reentries(self, steps, frames):
        """id -> step at which its re-entry count first becomes 1; and the count at the end."""
        first = {}
        for s, f in zip(steps, frames):
            for row in f:
                if row[8] > 0 and int(row[0]) not in first:
                    first[int(row[0])] = int(s)
        return first, frames[-1][:, 8]

    def check_placement(self, frame, ids):
        """Re-entered spheres on the hub's surface, within zrange, no overlaps at all."""
        g = 0.01 * R
        for i in ids:
            x = frame[i - 1, 1:4]
            self.assertAlmostEqual(math.hypot(x[0], x[1]), self.R_IN + R + g, delta=1e-12)
            self.assertLessEqual(abs(x[2]), self.ZH - R - g + 1e-15)
        pos = frame[:, 1:4]
        dmin = min(np.linalg.norm(pos[a] - pos[b]) for a in range(len(pos)) for b in range(a))
        self.assertGreater(dmin, D)
        return dmin

    def test_lab_arc(self):
        r, steps, frames = self.run_exit()
        first, final = self.reentries(steps, frames)
        # expected independently: in the arc [0, 180] deg and at the casing within the run
        expected = {}
        for i, q in enumerate(self.particles(), 1):
            ang = math.degrees(math.atan2(q[1], q[0])) % 360
            u = math.hypot(q[3], q[4])
            n_touch = math.floor((self.R_OUT - R - self.R0) / (u * DT)) + 1
            if ang <= 180 and n_touch <= self.NSTEPS:
                expected[i] = n_touch
        ex = parse_line(r.stdout, "EXIT")
        at = steps.tolist().index(1900)
        dmin = self.check_placement(frames[at], sorted(first))
        v_after = max(np.linalg.norm(frames[at][i - 1, 4:7]) for i in first)
        pw = frames[-1][:, 10]
        log(f"\n  (b) exit arc 0..180 deg (lab, no frame): re-entered {sorted(first)} at steps "
            f"{sorted(set(first.values()))}, expected {sorted(expected)} at {sorted(set(expected.values()))}; "
            f"cumulative {ex['cumulative']:.0f}, atoms {ex['atoms']:.0f}; "
            f"min distance after re-entry {dmin / D:.3f} d, "
            f"speed {v_after:.2g} m/s; casing events of the others {pw.tolist()}")
        self.assertEqual(first, expected)
        self.assertEqual(sorted(first), [1, 2, 3, 4])
        self.assertEqual(ex["cumulative"], 4)
        self.assertEqual(final.tolist(), [1, 1, 1, 1, 0, 0, 0, 0, 0, 0])
        self.assertEqual(ex["atoms"], 10)
        self.assertTrue(all(len(f) == 10 for f in frames))
        self.assertEqual(v_after, 0.0)
        self.assertTrue(np.all(frames[at][:4, 7] == 0))
        # the ones outside the arc bounce off the casing (one wall event each); the arc ones left first
        self.assertEqual(pw.tolist(), [0, 0, 0, 0, 1, 1, 1, 1, 0, 0])
        self.assertEqual(ex["pw_events"], 4)
        self.assertIn("fix exit/zone summary: 4 re-entries in 2500 steps (4 since the fix was defined), by 4 "
                      "particles, at most 1 by one", r.stdout)

    def test_avoid_the_walls_of_a_wall_analytic_fix(self):
        # a plane y = 9.5 mm (normal +y) of a fix wall/analytic on no particle, given to avoid:
        # of the re-entry circle r = R_IN + R + g only y >= 9.5 mm + R + g is free (72-108 deg),
        # so most points drawn are refused; the four re-entries land there, the rest as before
        g = 0.01 * R
        block = [("fix             integr all nve/sphere",
                  "region          r_nowhere block 1 2 1 2 1 2 units box\n"
                  "group           nobody region r_nowhere\n"
                  "fix             block nobody wall/analytic model hooke type 1 plane 0 0.0095 0 0 1 0\n"
                  "fix             integr all nve/sphere"),
                 ("skin ${skin}", "skin ${skin} avoid block")]
        r, steps, frames = self.run_exit(extra=block)
        first, _ = self.reentries(steps, frames)
        at = steps.tolist().index(1900)
        self.assertEqual(sorted(first), [1, 2, 3, 4])
        self.check_placement(frames[at], sorted(first))
        for i in first:
            self.assertGreaterEqual(frames[at][i - 1, 2], 0.0095 + R + g - 1e-12)
        m = re.search(r"; (\d+) re-entry points refused for touching a wall of fix block", r.stdout)
        self.assertIsNotNone(m, r.stdout[-2000:])
        log(f"\n  (b2) avoid: the 4 re-entries at y = "
            f"{', '.join(f'{frames[at][i - 1, 2] * 1e3:.3f}' for i in sorted(first))} mm; {m.group(1)} points refused")
        self.assertGreater(int(m.group(1)), 4)
        # and a fix that is not a wall/analytic is refused, naming it
        bad = self.run_exit(extra=[("skin ${skin}", "skin ${skin} avoid casing")], check=False)
        self.assertIn("fix exit/zone: avoid casing: no fix wall/analytic with this ID (it is a wall/gran)", bad.stdout)

    def test_skin(self):
        # skin 1 mm: the touch is sqrt(x^2 + y^2) > R_OUT - r - 1 mm, 200 steps earlier
        _, steps, frames = self.run_exit(skin=0.001, nsteps=1800)
        first, _ = self.reentries(steps, frames)
        self.assertEqual(first, {1: 1700, 2: 1700, 3: 1700, 4: 1700})

    def test_seed(self):
        runs = {s: self.run_exit(seed=s, nsteps=1950)[2][-1] for s in (7, 8)}
        again = self.run_exit(seed=7, nsteps=1950)[2][-1]
        self.assertTrue(np.array_equal(runs[7], again))
        moved = np.linalg.norm(runs[7][:4, 1:4] - runs[8][:4, 1:4], axis=1)
        log(f"\n  (b) seed 7 twice: identical; seed 8 moves the re-entry points by {moved.min() / D:.2f} .. "
            f"{moved.max() / D:.2f} d")
        self.assertTrue(np.all(moved > 1e-3 * D))

    def test_turning_frame(self):
        # frame turning at W: 1..8 touch at step 1900, when the frame has turned by 90 deg. Their
        # lab angles are 22.5 + 45 k (straight radial lines in the lab), their frame angles
        # 90 deg less: the lab arc 0..180 takes 1..4; an arc read in the frame would take 3..6.
        W = self.W_QUARTER
        r, steps, frames = self.run_exit(omega=W)
        first, _ = self.reentries(steps, frames)
        at = steps.tolist().index(1900)
        frame_ang = {i: math.degrees(math.atan2(frames[at - 1][i - 1, 2], frames[at - 1][i - 1, 1])) % 360
                     for i in range(1, 9)}
        lab_ang = {i: (frame_ang[i] + math.degrees(W * 1899 * DT)) % 360 for i in frame_ang}
        self.check_placement(frames[at], sorted(first))
        # at rest in the lab after re-entry: lab position R(W t) x constant, v_lab = v + W e_z x x small
        drift, vlab = 0.0, 0.0
        for i in first:
            lab = []
            for s, f in zip(steps[at:], frames[at:]):
                c, sn = math.cos(W * s * DT), math.sin(W * s * DT)
                x, y = f[i - 1, 1], f[i - 1, 2]
                lab.append((c * x - sn * y, sn * x + c * y))
            lab = np.array(lab)
            drift = max(drift, np.max(np.linalg.norm(lab - lab[0], axis=1)))
            f = frames[at][i - 1]
            vlab = max(vlab, math.hypot(f[4] - W * f[2], f[5] + W * f[1]))
            self.assertAlmostEqual(f[7], -W, delta=1e-9 * W)
        log(f"\n  (b) frame turning at {W:.2f} rad/s: re-entered {sorted(first)} (lab angles at the touch "
            f"{[round(lab_ang[i], 1) for i in sorted(first)]} deg, frame angles "
            f"{[round(frame_ang[i], 1) for i in sorted(first)]} deg); after re-entry lab speed {vlab:.2g} m/s, lab "
            f"drift over {self.NSTEPS - 1900} steps {drift / D:.2g} d")
        self.assertEqual(sorted(first), [1, 2, 3, 4])
        self.assertEqual(set(first.values()), {1900})
        self.assertTrue(all(frame_ang[i] > 180 for i in (1, 2)))    # in the lab arc, outside it in the frame
        self.assertTrue(all(frame_ang[i] < 180 for i in (5, 6)))    # the other way round
        self.assertLess(vlab, 1e-9)
        self.assertLess(drift, 1e-3 * D)
        self.assertIn("lab angle = frame angle + 165.347 rad/s * t", r.stdout)

    def test_reset_timestep_only_without_frame(self):
        extra = [("run             ${nsteps}\n", "run             ${nsteps}\nreset_timestep  0\n")]
        self.assertEqual(self.run_exit(nsteps=10, check=False, extra=extra).returncode, 0)
        r = self.run_exit(nsteps=10, omega=5.0, check=False, extra=extra)
        self.assertNotEqual(r.returncode, 0)
        self.assertIn("Cannot reset timestep with a time-dependent fix defined", r.stdout + r.stderr)

    def test_no_room_stops_the_run(self):
        # a ring of 60 spheres around the hub at z = 0 and a zrange that allows z = 0 only: no room
        ring = [(0.0106 * math.cos(a), 0.0106 * math.sin(a), 0.0, 0.0, 0.0)
                for a in np.linspace(0, 2 * math.pi, 60, endpoint=False)]
        mover = [(0.0294 * math.cos(1.0), 0.0294 * math.sin(1.0), 0.0, math.cos(1.0), math.sin(1.0))]
        r = self.run_exit(parts=ring + mover, nsteps=100, check=False,
                          extra=[("zrange -0.004 0.004", "zrange -0.0006 0.0006")])
        out = r.stdout + r.stderr
        self.assertNotEqual(r.returncode, 0)
        self.assertIn("fix exit/zone: cannot place particle 61 (radius 0.0005) on the inner cylinder at step", out)
        self.assertIn("after 1000 attempts: 60 particles lie within reach of r = 0.010505 (0 re-entries so far)", out)


class SpeedMax(unittest.TestCase):
    """fix speed/max on four spheres flying freely under gravity (tests/liggghts/in.speed_max),
    against the free-flight speeds after step k of 1 ms under g = 10 m/s2 (velocity Verlet is
    exact under a constant force): the fastest (sphere 4 thrown up at 15 m/s, at step 0) and
    the particle-steps above the limit counted from the formulas; with omega W, the speed
    relative to walls turning at W about z, |v - W z x r|, too. Continued from a restart
    file (the saved maximum comes from before it, the restart step not counted twice), on
    one and two ranks."""
    SCRIPT = os.path.join(LIG, "in.speed_max")
    START = ((0.0, 0.0, 0.0, -3.0), (0.5, 0.0, 2.5, 0.0), (-0.5, 0.0, 0.0, 0.0), (0.0, 0.5, 0.0, 15.0))  # x, y, vx, vz

    def speeds(self, k, omega, rmax=None):
        t = 1e-3 * k
        out = []
        for x0, y0, vx, vz0 in self.START:
            x, vz = x0 + vx * t, vz0 - 10 * t
            turning = rmax is None or math.hypot(x, y0) <= rmax
            relative = math.sqrt((vx + omega * y0) ** 2 + (omega * x) ** 2 + vz ** 2) if turning else 0.0
            out.append(max(math.hypot(vx, vz), relative))
        return out

    def expected(self, nsteps, limit, omega=0.0, rmax=None):
        table = [(s, k, j + 1) for k in range(nsteps + 1) for j, s in enumerate(self.speeds(k, omega, rmax))]
        vmax, step, pid = max(table)
        above = [k for s, k, _ in table if s > limit]
        return [vmax, pid, step, max(self.speeds(nsteps, omega, rmax)), len(above), min(above, default=-1)]

    def run_speed(self, tmp, nsteps, fresh, write, nprocs=1, limit=6.005, omega=0, rmax=None, check=True):
        r = liggghts(self.SCRIPT, {"nsteps": nsteps, "fresh": fresh, "write": write, "limit": limit, "omega": omega,
                                   "rmax": f"rmax {rmax}" if rmax else ""},
                     nprocs=nprocs, cwd=tmp, check=check)
        if not check:
            return None, r.stdout + r.stderr
        m = re.search(r"SPEED max (\S+) id (\S+) step (\S+) last (\S+) above (\S+) first (\S+)", r.stdout)
        self.assertIsNotNone(m, r.stdout[-2000:])
        return [float(x) for x in m.groups()], r.stdout

    def check(self, got, nsteps, limit=6.005, omega=0.0, rmax=None):
        want = self.expected(nsteps, limit, omega, rmax)
        self.assertAlmostEqual(got[0], want[0], delta=1e-9 * want[0])
        self.assertEqual(got[1:3], want[1:3])
        self.assertAlmostEqual(got[3], want[3], delta=1e-9 * want[3])
        self.assertEqual(got[4:], want[4:])

    def test_fastest_particle_and_steps_above_the_limit(self):
        # 700 + 455 + 400 + 900 particle-steps above 6.005 m/s; sphere 4 at 15 m/s at step 0
        self.assertEqual(self.expected(1000, 6.005), [15.0, 4, 0, 13.0, 2455, 0])
        with tempfile.TemporaryDirectory() as tmp:
            got, out = self.run_speed(tmp, 1000, 1, 0)
        self.check(got, 1000)
        self.assertIn("fix speed/max fast: fastest particle 4 at 15 m/s, step 0; 2455 particle-steps faster", out)

    def test_relative_to_walls_turning_at_omega(self):
        # omega 20 rad/s: sphere 2 at x = 0.5 + 2.5 t meets a wall there at 20 x m/s: at step
        # 1000, sqrt(2.5^2 + 60^2 + 10^2) = 60.88 m/s, the fastest
        want = self.expected(1000, 30.0, 20.0)
        self.assertEqual(want[1:3], [2, 1000])
        self.assertAlmostEqual(want[0], math.sqrt(2.5 ** 2 + 60 ** 2 + 10 ** 2), places=9)
        with tempfile.TemporaryDirectory() as tmp:
            got, out = self.run_speed(tmp, 1000, 1, 0, limit=30.0, omega=20.0)
        self.check(got, 1000, 30.0, 20.0)
        self.assertIn("(relative to walls at rest or turning at 20 rad/s)", out)
        # rmax 0.8999: the turning walls reach 0.8999 m from the axis; sphere 2 leaves that
        # reach after step 159 (x = 0.8975; 0.9 at 160), where it meets them at
        # sqrt(2.5^2 + 17.95^2 + 1.59^2) = 18.19 m/s, the fastest (sphere 4 at step 0: 18.03)
        want = self.expected(1000, 15.0, 20.0, 0.8999)
        self.assertEqual(want[1:3], [2, 159])
        self.assertAlmostEqual(want[0], math.sqrt(2.5 ** 2 + (20 * 0.8975) ** 2 + 1.59 ** 2), places=9)
        with tempfile.TemporaryDirectory() as tmp:
            got, out = self.run_speed(tmp, 1000, 1, 0, limit=15.0, omega=20.0, rmax=0.8999)
        self.check(got, 1000, 15.0, 20.0, 0.8999)
        self.assertIn("turning at 20 rad/s within 0.8999 m of the axis)", out)
        with tempfile.TemporaryDirectory() as tmp:
            _, out = self.run_speed(tmp, 1, 1, 0, omega=0, rmax=0.5, check=False)
        self.assertIn("fix speed/max: rmax is for the walls turning at omega: give omega W too", out)

    def test_continued_from_a_restart_file_on_one_and_two_ranks(self):
        for nprocs in (1, 2):
            with tempfile.TemporaryDirectory() as tmp:
                half, _ = self.run_speed(tmp, 500, 1, 1, nprocs=nprocs)
                self.check(half, 500)
                whole, _ = self.run_speed(tmp, 500, 0, 0, nprocs=nprocs)
                self.check(whole, 1000)          # 15 m/s at step 0 kept; step 500 counted once
                # the same fix ID with another limit: refused, the counts would mix
                _, out = self.run_speed(tmp, 10, 0, 0, nprocs=nprocs, limit=7.0, check=False)
                self.assertIn("was defined with limit 6.005, omega 0 and rmax -1 when the restart file was written",
                              out)
        with tempfile.TemporaryDirectory() as tmp:
            two, _ = self.run_speed(tmp, 1000, 1, 0, nprocs=2)
            self.check(two, 1000)

    def test_bad_limit_refused(self):
        with tempfile.TemporaryDirectory() as tmp:
            _, out = self.run_speed(tmp, 1, 1, 0, limit=-2, check=False)
        self.assertIn("fix speed/max: limit must be > 0, got -2", out)


class BadArguments(unittest.TestCase):
    EXIT_FIX = "fix             exit all exit/zone outer 0.03 arc ${arc1} ${arc2} inner 0.01 zrange -0.004 0.004 " \
               "frame_omega ${omega} seed ${seed} skin ${skin}"
    EVENTS_FIX = "fix             ev all contact/events walls casing hub"

    def run_script(self, replace, nprocs=1):
        with open(EXIT) as f:
            text = f.read()
        with tempfile.TemporaryDirectory() as tmp:
            for old, new in replace:
                self.assertIn(old, text)
                text = text.replace(old, new)
            path, data = os.path.join(tmp, "in.bad"), os.path.join(tmp, "initial.data")
            with open(path, "w") as f:
                f.write(text)
            with open(data, "w") as f:
                f.write("bad args\n\n1 atoms\n1 atom types\n\n-0.04 0.04 xlo xhi\n-0.04 0.04 ylo yhi\n"
                        "-0.01 0.01 zlo zhi"
                        "\n\nAtoms\n\n1 1 0.001 2500 0.02 0 0\n")
            return liggghts(path, {"data": data, "omega": 0, "arc1": 0, "arc2": 180, "seed": 7, "skin": 0, "kn": KN,
                                   "dt": DT, "nsteps": 1, "out": os.path.join(tmp, "x")}, nprocs=nprocs, check=False)

    def refused(self, replace, nprocs=1):
        r = self.run_script(replace, nprocs)
        self.assertNotEqual(r.returncode, 0)
        return r.stdout + r.stderr

    def test_exit_zone_messages(self):
        fix = "fix exit all exit/zone "
        good = "outer 0.03 arc 0 180 inner 0.01 zrange -0.004 0.004"
        cases = [
            (fix + "arc 0 180 inner 0.01 zrange -0.004 0.004", "fix exit/zone: missing 'outer R_OUT'. Usage: fix ID "
                                                               "group exit/zone outer R_OUT arc PHI1_DEG PHI2_DEG"),
            (fix + "outer 0.03 inner 0.01 zrange -0.004 0.004", "fix exit/zone: missing 'arc PHI1_DEG PHI2_DEG'"),
            (fix + "outer 0.03 arc 0 180 zrange -0.004 0.004", "fix exit/zone: missing 'inner R_IN'"),
            (fix + "outer 0.03 arc 0 180 inner 0.01", "fix exit/zone: missing 'zrange Z0 Z1' (3D)"),
            (fix + "outer wide arc 0 180 inner 0.01 zrange -0.004 0.004",
             "fix exit/zone: outer R_OUT expects a number, got 'wide'"),
            (fix + "outer 0.005 arc 0 180 inner 0.01 zrange -0.004 0.004",
             "fix exit/zone: outer R_OUT (0.005) must be larger than inner R_IN (0.01)"),
            (fix + "outer 0.03 arc 0 180 inner 0 zrange -0.004 0.004", "fix exit/zone: inner R_IN must be > 0, got 0"),
            (fix + "outer 0.03 arc 180 90 inner 0.01 zrange -0.004 0.004",
             "fix exit/zone: arc 180 90: needs PHI1 < PHI2 <= PHI1 + 360"),
            (fix + "outer 0.03 arc 0 400 inner 0.01 zrange -0.004 0.004",
             "fix exit/zone: arc 0 400: needs PHI1 < PHI2 <= PHI1 + 360"),
            (fix + "outer 0.03 arc 0 180 inner 0.01 zrange 0.004 -0.004",
             "fix exit/zone: zrange 0.004 -0.004: needs Z0 < Z1"),
            (fix + good + " seed -3", "fix exit/zone: seed must be a positive integer, got -3"),
            (fix + good + " seed 1.5", "fix exit/zone: seed expects an integer, got '1.5'"),
            (fix + good + " skin -0.001", "fix exit/zone: skin must be >= 0, got -0.001"),
            (fix + good + " gap -1", "fix exit/zone: gap must be >= 0, got -1"),
            (fix + good + " attempts 0", "fix exit/zone: attempts must lie in [1, 1e8], got 0"),
            (fix + good + " frame_omega", "fix exit/zone: keyword frame_omega needs W (rad/s)"),
            (fix + "outer 0.03 arc 0",
             "fix exit/zone: keyword arc needs PHI1_DEG PHI2_DEG (lab-frame angles, degrees)"),
            (fix + good + " omega 5", "fix exit/zone: unknown keyword 'omega'. Usage: fix ID group exit/zone"),
        ]
        for line, needle in cases:
            with self.subTest(line=line):
                self.assertIn(needle, self.refused([(self.EXIT_FIX, line)]))

    def test_contact_events_messages(self):
        plain = "fix plain all wall/gran model hooke/stiffness tangential history primitive type 1 zplane 0.005 " \
                "absolute_damping on tangential_damping off\n"
        cases = [
            ("fix ev all contact/events walls casing nothere", "fix contact/events: wall fix 'nothere' not found "
                                                                "(define the wall fixes before contact/events)"),
            ("fix ev all contact/events walls integr",
             "fix contact/events: fix integr is a nve/sphere, not a wall/gran or wall/analytic fix"),
            (plain + "fix ev all contact/events walls casing plain",
             "fix contact/events: wall fix plain does not store its per-atom force: add 'store_force yes' to it"),
            ("fix ev all contact/events walls",
             "fix contact/events: keyword walls needs at least one wall/gran fix ID"),
            ("fix ev all contact/events walls hub hub", "fix contact/events: wall fix hub listed twice"),
            ("fix ev all contact/events walls hub walls casing",
             "fix contact/events: keyword walls given twice; list all wall fixes after one 'walls'"),
            ("fix ev all contact/events initial maybe",
             "fix contact/events: initial 'maybe': accepted values are skip, count"),
            ("fix ev all contact/events initial", "fix contact/events: keyword initial needs skip or count"),
            ("fix ev all contact/events pairs no", "fix contact/events: unknown keyword 'pairs'. Usage: fix ID group "
                                                   "contact/events [walls WALL_ID ...] [initial skip|count]"),
        ]
        for line, needle in cases:
            with self.subTest(line=line):
                self.assertIn(needle, self.refused([(self.EVENTS_FIX, line)]))

    def test_exit_zone_one_rank_only(self):
        self.assertIn("fix exit/zone: runs on one MPI rank only (this run has 2): a re-entry point is checked "
                      "against the particles of one rank", self.refused([], nprocs=2))

    def test_frame_omega_without_a_frame_warns(self):
        r = self.run_script([(self.EXIT_FIX, self.EXIT_FIX.replace("frame_omega ${omega}", "frame_omega 5"))])
        self.assertEqual(r.returncode, 0, r.stdout[-2000:])
        self.assertIn("fix exit/zone: frame_omega 5 rad/s but no fix frame/rotating is defined", r.stdout + r.stderr)


if __name__ == "__main__":
    unittest.main()
