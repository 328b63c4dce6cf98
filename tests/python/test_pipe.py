"""The recirculation pipe (dem/pipe.py): fix pipe/loop through the LIGGGHTS driver against free
flight, the pipe's centreline frames (meshes/hybridizer.py pipe_path) against the geometry's own
inside test, and the straight pipe's mapping (openfoam-cases/straight_pipe.py) against the
definitions of its docstring.
(a) pipe/loop: free spheres in a straight loop sit at (z0 + v t) mod L, with floor((z0 + v t)/L)
    passes and whole transits of L/v; in a loop whose exit and inlet are turned by 90 deg a
    sphere continues at Q + Rot(x0 + v t - P) with velocity and spin Rot v, Rot w; two spheres
    sent to the same inlet place end at least r1 + r2 apart, one moved on into the pipe; one drifting
    back through the inlet returns through the exit, a pass undone; bad input
    refused with the keyword named.
(b) pipe_path: orthonormal frames, each elbow turning the frame by the smallest rotation (e1
    stays perpendicular to both legs' plane normal), lengths summing to the centreline's, and
    Rot t_out = t_in; points of the straight pipe map into the bent pipe (hybridizer.in_pipe).
(c) straight_pipe: the velocity map is the transpose of the position map's Jacobian (central
    differences), an isometry."""
import math
import os
import random
import re
import tempfile
import unittest

import numpy as np

from common import ROOT, liggghts

from drycoat import hybridizer
from drycoat import straight_pipe
from drycoat.fileio import read_text

TIER = "integration"  # tests/list_tests.py: unit runs no Gmsh, OpenFOAM or LIGGGHTS

LOOP = os.path.join(ROOT, "tests", "liggghts", "in.pipe_loop")
D = 0.001
R = D / 2


def write_data(path, pts, vel, box=(-0.02, 0.12, -0.02, 0.12, -0.02, 0.12)):
    with open(path, "w") as f:
        f.write(f"pipe loop test\n\n{len(pts)} atoms\n1 atom types\n\n"
                f"{box[0]} {box[1]} xlo xhi\n{box[2]} {box[3]} ylo yhi\n"
                f"{box[4]} {box[5]} zlo zhi\n\nAtoms\n\n")
        for i, p in enumerate(pts, 1):
            f.write(f"{i} 1 {D} 2500 {p[0]!r} {p[1]!r} {p[2]!r}\n")
        f.write("\nVelocities\n\n")
        for i, v in enumerate(vel, 1):
            f.write(f"{i} {v[0]!r} {v[1]!r} {v[2]!r} {v[3]!r} {v[4]!r} {v[5]!r}\n")


def read_last(path):
    rows = read_text(path).split("ITEM: ATOMS")[-1].splitlines()[1:]
    return np.array([[float(x) for x in r.split()] for r in rows if r.strip()])


def loop_words(p, n, q, m, rot, radius=0.05, extra=""):
    f = lambda v: " ".join(repr(float(x)) for x in v)  # noqa: E731
    return f"exit {f(p)} {f(n)} inlet {f(q)} {f(m)} radius {radius} rotation {f(np.ravel(rot))}{extra}"


class PipeLoop(unittest.TestCase):
    def run_loop(self, pts, vel, words, dt, nsteps, check=True):
        with tempfile.TemporaryDirectory() as tmp:
            data, out = os.path.join(tmp, "initial.data"), os.path.join(tmp, "traj")
            write_data(data, pts, vel)
            script = os.path.join(tmp, "in.loop")      # the fix's words put in (a variable is one word)
            with open(script, "w") as f:
                f.write(read_text(LOOP).replace("${loop}", words))
            r = liggghts(script, {"data": data, "dt": dt, "nsteps": nsteps, "out": out}, cwd=tmp, check=check)
            if not check:
                return r, None, None
            m = re.search(r"LOOP passes (\S+) transits (\S+) mean (\S+) shifted (\S+) backward (\S+) atoms (\d+)",
                          r.stdout)
            self.assertIsNotNone(m, r.stdout[-2000:])
            return r, [float(x) for x in m.groups()], read_last(out)

    def test_straight_loop_is_periodic(self):
        L, dt, nsteps = 0.1, 1e-5, 3000           # 0.03 s
        z0 = [0.01, 0.05, 0.09]
        v = [7.0, 10.0, 3.3]                        # m/s along +z: 2.1, 3 and 0.99 pipe lengths
        pts = [(0.002 * k, 0.0, z) for k, z in enumerate(z0)]
        vel = [(0.0, 0.0, vz, 0.0, 0.0, 0.0) for vz in v]
        words = loop_words([0, 0, L], [0, 0, 1], [0, 0, 0], [0, 0, 1], np.eye(3))
        _, (passes, transits, mean, shifted, backward, atoms), last = self.run_loop(pts, vel, words, dt, nsteps)
        T = dt * nsteps
        want_passes = [math.floor((z + vz * T) / L) for z, vz in zip(z0, v)]
        self.assertEqual(atoms, 3)
        self.assertEqual(passes, sum(want_passes))
        self.assertEqual((shifted, backward), (0, 0))
        for k in range(3):
            self.assertAlmostEqual(last[k, 3], (z0[k] + v[k] * T) % L, delta=1e-9)
            self.assertAlmostEqual(last[k, 6], v[k], delta=1e-12)
            self.assertEqual(last[k, 10], want_passes[k])
        # whole transits: every pass after a particle's first; each lasts L/v (to a step)
        want = [L / vz for n, vz in zip(want_passes, v) for _ in range(max(0, n - 1))]
        self.assertEqual(transits, len(want))
        self.assertAlmostEqual(mean, sum(want) / len(want), delta=dt)

    def test_turned_loop_maps_position_velocity_spin(self):
        # exit: the plane x = 0.1 (flow +x); inlet: the plane y = 0 (flow +y); Rot turns +x into +y
        P, N, Q, M = np.array([0.1, 0, 0]), np.array([1.0, 0, 0]), np.array([0, 0.0, 0]), np.array([0, 1.0, 0])
        rot = np.array([[0, -1, 0], [1, 0, 0], [0, 0, 1.0]])
        x0, v0, w0 = np.array([0.05, 0.003, 0.002]), np.array([10.0, 0.5, -0.2]), np.array([1.0, 2.0, 3.0])
        dt, nsteps = 1e-5, 1000                     # 0.01 s: 0.1 m along x, past the exit by 0.05 m
        _, (passes, transits, _, _, _, _), last = self.run_loop([x0], [tuple(v0) + tuple(w0)],
                                                             loop_words(P, N, Q, M, rot), dt, nsteps)
        self.assertEqual((passes, transits), (1, 0))
        want = Q + rot @ (x0 + v0 * dt * nsteps - P)
        np.testing.assert_allclose(last[0, 1:4], want, atol=1e-9)
        np.testing.assert_allclose(last[0, 4:7], rot @ v0, atol=1e-12)
        np.testing.assert_allclose(last[0, 7:10], rot @ w0, atol=1e-12)

    def test_no_overlap_at_the_inlet(self):
        # two spheres crossing the exit z = L at the same step at the same (x, y): the second to
        # be moved is pushed on into the pipe (downstream of the inlet) off the first
        L, dt = 0.1, 1e-5
        pts = [(0.0, 0.0, L - 0.00005), (0.0, 0.0, L - 0.00005 - 0.0002)]
        vel = [(0.0, 0.0, 10.0, 0, 0, 0), (0.0, 0.0, 30.0, 0, 0, 0)]   # both pass within the first step
        words = loop_words([0, 0, L], [0, 0, 1], [0, 0, 0], [0, 0, 1], np.eye(3))
        _, (passes, _, _, shifted, _, atoms), last = self.run_loop(pts, vel, words, dt, 1)
        self.assertEqual((passes, shifted, atoms), (2, 1, 2))
        gap = np.linalg.norm(last[0, 1:4] - last[1, 1:4])
        want = 2 * R + 0.01 * R                     # r1 + r2 + the default gap, 1 % of the radius
        self.assertGreaterEqual(gap, want - 1e-12)
        self.assertLess(gap, want + 1e-6)

    def test_backward_through_the_inlet(self):
        # a sphere drifting upstream (-z) through the inlet disc z = 0 comes back through the
        # exit z = L, a pass undone; one flowing forward beside it is unaffected
        L, dt, nsteps = 0.1, 1e-5, 1000               # 0.01 s
        pts, vel = [(0.0, 0.0, 0.01), (0.005, 0.0, 0.02)], [(0.0, 0.0, -5.0, 0, 0, 0), (0.0, 0.0, 1.0, 0, 0, 0)]
        words = loop_words([0, 0, L], [0, 0, 1], [0, 0, 0], [0, 0, 1], np.eye(3))
        _, (passes, transits, _, _, backward, _), last = self.run_loop(pts, vel, words, dt, nsteps)
        self.assertEqual((passes, transits, backward), (-1, 0, 1))
        self.assertAlmostEqual(last[0, 3], (0.01 - 0.05) % L, delta=1e-9)
        self.assertAlmostEqual(last[0, 6], -5.0, delta=1e-12)
        self.assertEqual(last[0, 10], -1)
        self.assertAlmostEqual(last[1, 3], 0.03, delta=1e-9)

    def test_messages(self):
        good = loop_words([0, 0, 0.1], [0, 0, 1], [0, 0, 0], [0, 0, 1], np.eye(3))
        turned = loop_words([0, 0, 0.1], [0, 0, 1], [0, 0, 0], [1, 0, 0], np.eye(3))
        skew = loop_words([0, 0, 0.1], [0, 0, 1], [0, 0, 0], [0, 0, 1], np.diag([1, 1, 1.1]))
        mirror = loop_words([0, 0, 0.1], [0, 0, 1], [0, 0, 0], [0, 0, 1], np.diag([-1, 1, 1]))
        cases = [
            (good.replace("radius 0.05 ", ""), "fix pipe/loop: missing 'radius R'"),
            (good.split(" rotation")[0], "fix pipe/loop: missing 'rotation R11 .. R33'"),
            (good.replace("radius 0.05", "radius -1"), "fix pipe/loop: radius must be > 0, got -1"),
            (good.replace("radius 0.05", "radius wide"), "fix pipe/loop: radius expects a number, got 'wide'"),
            (turned, "fix pipe/loop: rotation does not take the exit normal to the inlet normal"),
            (skew, "fix pipe/loop: rotation is not a proper rotation"),
            (mirror, "fix pipe/loop: rotation is not a proper rotation"),
            (good + " gap -1", "fix pipe/loop: gap must be >= 0, got -1"),
            (good + " attempts 0", "fix pipe/loop: attempts must be an integer in [1, 1e6], got 0"),
            (good + " spin 3", "fix pipe/loop: unknown keyword 'spin'. Usage: fix ID group pipe/loop exit"),
            ("exit 0 0 0.1 0 0", "fix pipe/loop: keyword exit needs a point and a normal (6 numbers)"),
        ]
        for words, needle in cases:
            with self.subTest(words=words):
                r, _, _ = self.run_loop([(0, 0, 0.05)], [(0, 0, 1.0, 0, 0, 0)], words, 1e-5, 1, check=False)
                self.assertNotEqual(r.returncode, 0)
                self.assertIn(needle, r.stdout + r.stderr)


class PipePath(unittest.TestCase):
    tier = "unit"      # no tool runs (tests/list_tests.py)

    def setUp(self):
        self.p = hybridizer.check(hybridizer.parse_params([]))
        self.path = hybridizer.pipe_path(self.p)

    def test_frames(self):
        segs = self.path["segments"]
        total = 0.0
        for seg in segs:
            F = np.array([seg["t"], seg["e1"], seg["e2"]])
            np.testing.assert_allclose(F @ F.T, np.eye(3), atol=1e-12)
            self.assertAlmostEqual(np.linalg.det(F), 1.0, places=12)
            self.assertAlmostEqual(np.linalg.norm(np.subtract(seg["b"], seg["a"])), seg["length"], places=12)
            self.assertAlmostEqual(seg["s0"], total, places=12)
            total += seg["length"]
        self.assertAlmostEqual(self.path["length"], total, places=12)
        for a, b in zip(segs, segs[1:]):
            # the smallest rotation from leg a to leg b turns about k = t_a x t_b: the frame's
            # component along k is unchanged
            k = np.cross(a["t"], b["t"])
            k /= np.linalg.norm(k)
            for e in ("e1", "e2"):
                self.assertAlmostEqual(np.dot(a[e], k), np.dot(b[e], k), places=12)
        rot = np.array(self.path["rotation"])
        np.testing.assert_allclose(rot @ segs[-1]["t"], segs[0]["t"], atol=1e-12)
        # the inlet: the outlet leg's first whole cross-section (the casing does not cut it)
        s = hybridizer.scaled(self.p)
        x_in = self.path["inlet"]["point"][0]
        yc, rp = self.path["inlet"]["point"][1], self.path["radius"]
        self.assertGreater(x_in ** 2 + (yc - rp) ** 2, s["casing_radius"] ** 2)
        self.assertAlmostEqual(self.path["exit"]["point"][2], s["chamber_depth"], places=12)

    def test_straight_points_land_in_the_bent_pipe(self):
        rng = random.Random(3)
        rp, L = self.path["radius"], self.path["length"]
        pts = []
        for _ in range(400):
            r, a = 0.95 * rp * math.sqrt(rng.random()), 2 * math.pi * rng.random()
            pts.append((r * math.cos(a), r * math.sin(a), L * (0.02 + 0.96 * rng.random())))
        bent, _ = straight_pipe.straight_to_bent(self.path, pts)
        outside = [b for b in bent if not hybridizer.in_pipe(self.p, b)]
        self.assertEqual(outside, [])
        # the centreline maps onto the polyline, at the right arc length
        for s in (0.0, 0.3 * L, 0.77 * L, L):
            b, _ = straight_pipe.straight_to_bent(self.path, [(0.0, 0.0, s)])
            np.testing.assert_allclose(b[0], hybridizer.pipe_point(self.path, s, 0.0, 0.0), atol=1e-12)

    def test_velocity_mapping(self):
        # the velocity map is the transpose of the position map's Jacobian: U_straight . dX_straight
        # = U_bent . dx_bent for every small displacement (the derivative by central differences)
        rng = random.Random(5)
        h = 1e-7
        for _ in range(20):
            q = np.array([0.01 * (rng.random() - 0.5), 0.01 * (rng.random() - 0.5),
                          self.path["length"] * (0.05 + 0.9 * rng.random())])
            J = np.column_stack([(straight_pipe.straight_to_bent(self.path, [q + h * e])[0][0]
                                  - straight_pipe.straight_to_bent(self.path, [q - h * e])[0][0]) / (2 * h)
                                 for e in np.eye(3)])
            U = np.array([rng.random() - 0.5 for _ in range(3)])
            _, frames = straight_pipe.straight_to_bent(self.path, [q])
            np.testing.assert_allclose(straight_pipe.bent_to_straight_velocity(U[None, :], frames)[0], J.T @ U,
                                       atol=1e-7)
            np.testing.assert_allclose(J.T @ J, np.eye(3), atol=1e-7)     # an isometry away from the elbows


if __name__ == "__main__":
    unittest.main()
