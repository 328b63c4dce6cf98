"""fix frame/rotating through the LIGGGHTS driver, against solutions that do not use it:
(a) a free sphere in a frame turning at 500 rad/s, mapped to the lab, is a straight line
with a constant spin; (b) a free disc under gravity in an oscillating 2D frame, mapped to
the lab, is the parabola (either order of frame/rotating and enforce2d); (c) a disc on the
floor of an oscillating container: a lab-frame run with the wall moved by move/mesh riggle
against a static wall plus frame/rotating, in container coordinates; (d) bad arguments
refused with a message naming the keyword and the accepted values."""
import math
import os
import sys
import tempfile
import unittest

import numpy as np

from common import ROOT, liggghts

import frame_scene as fs

TIER = "integration"  # tests/list_tests.py: unit runs no Gmsh, OpenFOAM or LIGGGHTS


LIG = os.path.join(ROOT, "tests", "liggghts")
FREE3D = os.path.join(LIG, "in.frame_free3d")
FREE2D = os.path.join(LIG, "in.frame_free2d")
CONTAINER = os.path.join(LIG, "in.frame_container")


def read_dump(path):
    """LIGGGHTS custom dump of one atom -> (steps, rows): rows[k] = the values of its line."""
    steps, rows = [], []
    with open(path) as f:
        lines = f.read().splitlines()
    i = 0
    while i < len(lines):
        if lines[i].startswith("ITEM: TIMESTEP"):
            steps.append(int(lines[i + 1]))
            i += 2
        elif lines[i].startswith("ITEM: ATOMS"):
            rows.append([float(v) for v in lines[i + 1].split()])
            i += 2
        else:
            i += 1
    return np.array(steps), np.array(rows)


def rot_z(a, vec):
    """R(a) about +z applied to rows of 3-vectors."""
    c, s = np.cos(a)[:, None], np.sin(a)[:, None]
    x, y, z = vec[:, 0:1], vec[:, 1:2], vec[:, 2:3]
    return np.hstack([c * x - s * y, s * x + c * y, z])


def to_lab(theta, Omega, x, v, w):
    """x_lab = R(theta) x, v_lab = R(theta)(v + Omega e_z x x), w_lab = R(theta)(w + Omega e_z) (origin 0)."""
    Ox = np.zeros_like(x)
    Ox[:, 0], Ox[:, 1] = -Omega * x[:, 1], Omega * x[:, 0]
    Wz = w.copy()
    Wz[:, 2] += Omega
    return rot_z(theta, x), rot_z(theta, v + Ox), rot_z(theta, Wz)


def read_text(path):
    with open(path) as f:
        return f.read()


def log(msg):
    print(msg, file=sys.stderr)


class FreeSphere3D(unittest.TestCase):
    W = 500.0
    X0, V0, W0 = np.array([0.005, 0.001, 0.002]), np.array([0.1, 0.3, -0.05]), np.array([50.0, -20.0, 30.0])

    def run_free(self, dt, nsteps, coriolis):
        with tempfile.TemporaryDirectory() as tmp:
            out = os.path.join(tmp, "traj")
            x0, v0, w0 = self.X0, self.V0, self.W0
            r = liggghts(FREE3D, {"w": self.W, "x0": x0[0], "y0": x0[1], "z0": x0[2], "vx": v0[0], "vy": v0[1],
                                  "vz": v0[2], "wx": w0[0], "wy": w0[1], "wz": w0[2], "dt": dt, "nsteps": nsteps,
                                  "every": nsteps // 100, "coriolis": coriolis, "out": out})
            steps, rows = read_dump(out)
        t = steps * dt
        xl, vl, wl = to_lab(self.W * t, np.full_like(t, self.W), rows[:, 1:4], rows[:, 4:7], rows[:, 7:10])
        L = np.linalg.norm(x0) + np.linalg.norm(v0) * t[-1]
        ex = np.max(np.linalg.norm(xl - (x0 + t[:, None] * v0), axis=1)) / L
        ev = np.max(np.linalg.norm(vl - v0, axis=1)) / np.linalg.norm(v0)
        ew = np.max(np.linalg.norm(wl - w0, axis=1)) / np.linalg.norm(w0)
        return ex, ev, ew, r.stdout

    def test_straight_line_at_500_rad_s(self):
        # 20000 steps of 1 us: 10 rad, 1.6 turns of the frame
        ex, ev, ew, out = self.run_free(1e-6, 20000, "implicit")
        log(f"\n  (a) 3D, 500 rad/s, 20000 steps: lab straight line within {ex:.3g} (position, relative to the "
            f"path length), {ev:.3g} (velocity), spin {ew:.3g}")
        self.assertLess(ex, 1e-5)
        self.assertLess(ev, 1e-5)
        self.assertLess(ew, 1e-5)
        self.assertIn("fix frame/rotating: constant rotation, theta = 500 rad/s * t about axis (0, 0, 1)", out)
        self.assertIn("velocities and spins of 1 particles converted from the lab frame", out)

    def test_order_of_the_velocity_terms(self):
        # implicit end-of-step velocity: second order; nve/sphere's half-step velocity: first order
        e = {(c, n): self.run_free(0.02 / n, n, c)[0] for c in ("implicit", "explicit") for n in (10000, 20000)}
        p_imp = math.log2(e["implicit", 10000] / e["implicit", 20000])
        p_exp = math.log2(e["explicit", 10000] / e["explicit", 20000])
        log(f"\n  (a) position error, 10000 -> 20000 steps: implicit {e['implicit', 10000]:.3g} -> "
            f"{e['implicit', 20000]:.3g} (order {p_imp:.2f}); explicit (half-step velocity) "
            f"{e['explicit', 10000]:.3g} -> {e['explicit', 20000]:.3g} (order {p_exp:.2f})")
        self.assertAlmostEqual(p_imp, 2.0, delta=0.2)
        self.assertAlmostEqual(p_exp, 1.0, delta=0.2)
        self.assertGreater(e["explicit", 20000], 100 * e["implicit", 20000])


class FreeDisc2D(unittest.TestCase):
    TH0, F = 30.0, 3.0
    X0, V0, WZ = np.array([0.02, -0.01, 0.0]), np.array([0.5, 1.5, 0.0]), 7.0
    G = np.array([0.0, -9.81, 0.0])

    def run_free(self, order, dt=1e-5, nsteps=33333):
        with tempfile.TemporaryDirectory() as tmp:
            out = os.path.join(tmp, "traj")
            r = liggghts(FREE2D, {"th0": self.TH0, "f": self.F, "x0": self.X0[0], "y0": self.X0[1], "vx": self.V0[0],
                                  "vy": self.V0[1], "wz": self.WZ, "dt": dt, "nsteps": nsteps, "every": 333,
                                  "order": order, "out": out})
            steps, rows = read_dump(out)
        return steps * dt, rows, r.stdout

    def test_parabola_in_the_lab(self):
        t, rows, out = self.run_free(1)
        w = 2 * math.pi * self.F
        th0 = math.radians(self.TH0)
        xl, vl, wl = to_lab(th0 * np.sin(w * t), th0 * w * np.cos(w * t), rows[:, 1:4], rows[:, 4:7], rows[:, 7:10])
        x0, v0, g = self.X0, self.V0, self.G
        L = np.linalg.norm(x0) + np.linalg.norm(v0) * t[-1] + 0.5 * 9.81 * t[-1] ** 2
        ex = np.max(np.linalg.norm(xl - (x0 + t[:, None] * v0 + 0.5 * t[:, None] ** 2 * g), axis=1)) / L
        ev = np.max(np.linalg.norm(vl - (v0 + t[:, None] * g), axis=1)) / (np.linalg.norm(v0) + 9.81 * t[-1])
        ew = np.max(np.abs(wl[:, 2] - self.WZ)) / abs(self.WZ)
        log(f"\n  (b) 2D, 30 deg 3 Hz, gravity, {len(t) - 1} dumps over {t[-1]:.3f} s: lab parabola within {ex:.3g} "
            f"(position, relative to the path length), {ev:.3g} (velocity); spin constant within {ew:.3g} "
            f"(relative); max |z|, |v_z| = {np.abs(rows[:, 3]).max():.1g}, {np.abs(rows[:, 6]).max():.1g}")
        self.assertGreater(t[-1], 0.33)
        self.assertLess(ex, 1e-5)
        self.assertLess(ev, 1e-5)
        self.assertLess(ew, 1e-6)
        self.assertEqual(np.abs(rows[:, 3]).max(), 0.0)
        self.assertIn("oscillation, theta = 30 deg * sin(2 pi 3 Hz t) (period 0.333333 s)", out)
        self.assertIn("lab gravity 9.81 m/s2 along (0, -1, 0)", out)
        self.assertIn("I = 0.5 m r^2 (2D)", out)

    def test_order_with_enforce2d_does_not_matter(self):
        _, before, _ = self.run_free(1, nsteps=3333)
        _, after, _ = self.run_free(2, nsteps=3333)
        self.assertTrue(np.array_equal(before, after), "frame/rotating before and after enforce2d differ")


class ContainerLabVersusFrame(unittest.TestCase):
    """One disc at rest on the bottom facet of the sector container, which then oscillates
    (30 deg, 2 Hz) for one cycle: friction drags the disc up the floor, it rolls back and
    forth and hits a radial wall near t = 0.36 s. Lab run: moving mesh (riggle) + fix
    gravity; frame run: static mesh + frame/rotating. Compared in container coordinates."""
    TH0, F = 30.0, 2.0

    def test_disc_in_container_coordinates(self):
        b = dict(fs.UNARY)
        n = int(math.ceil(1.0 / self.F / fs.time_step(b, 20)))       # one cycle, t_c/20
        dt, every = 1.0 / self.F / n, n // 200
        res = {}
        with tempfile.TemporaryDirectory() as tmp:
            x, y = fs.resting_disc(b)
            var = fs.prepare(tmp, b, [(x, y, 0.0, 0.0)])
            var.update({"th0": self.TH0, "f": self.F, "dt": dt, "nsteps": n, "every": every})
            for frame in (0, 1):
                out = os.path.join(tmp, f"traj{frame}")
                liggghts(CONTAINER, dict(var, frame=frame, out=out))
                res[frame] = read_dump(out)
        (s0, lab), (s1, frm) = res[0], res[1]
        self.assertTrue(np.array_equal(s0, s1))
        t = s0 * dt
        th = fs.riggle_angle(self.TH0, self.F, dt, s0)     # the angle the mesh was actually turned by
        c, s = np.cos(th), np.sin(th)
        xc = np.column_stack([c * lab[:, 1] + s * lab[:, 2], -s * lab[:, 1] + c * lab[:, 2]])   # R(-theta) x_lab
        xf = frm[:, 1:3]
        d = b["d"]
        err = np.linalg.norm(xc - xf, axis=1) / d
        w = 2 * math.pi * self.F
        Om = math.radians(self.TH0) * w * np.cos(w * t)
        spin_lab_in_frame = lab[:, 5] - Om
        phi = np.degrees(np.arctan2(xf[:, 0], -xf[:, 1]))
        pre = t < 0.33                                       # before the disc reaches the radial wall
        spin_err = np.max(np.abs(spin_lab_in_frame[pre] - frm[pre, 5])) / np.max(np.abs(frm[pre, 5]))
        log(f"\n  (c) disc on the container floor, 30 deg 2 Hz, one cycle ({n} steps, dt {dt:.4g} s): "
            f"disc travels phi {phi.min():.1f} .. {phi.max():.1f} deg; lab (riggle) vs frame/rotating in "
            f"container coordinates: max |dx| {err[pre].max():.3g} d before the side-wall impact (t < 0.33 s), "
            f"{err.max():.3g} d over the cycle; spin before the impact {spin_err:.3g} (relative)")
        self.assertGreater(phi.max() - phi.min(), 40.0)         # the disc really moves
        self.assertLess(err[pre].max(), 0.01)
        self.assertLess(spin_err, 0.01)
        # the impact on the radial wall amplifies small differences (a 1e-4 d shift of the lab
        # run's start alone gives 0.06 d after it): a looser bound over the whole cycle
        self.assertLess(err.max(), 0.25)


class BadArguments(unittest.TestCase):
    FIX = "fix             frame all frame/rotating omega constant ${w} origin 0 0 0 axis 0 0 1 velocities lab " \
          "coriolis ${coriolis}"

    def refused(self, fix_line, script=FREE3D, extra=None):
        text = read_text(script)
        old = self.FIX if script == FREE3D else None
        self.assertIn(old, text)
        with tempfile.TemporaryDirectory() as tmp:
            path = os.path.join(tmp, "in.bad")
            with open(path, "w") as f:
                f.write(text.replace(old, fix_line + ("\n" + extra if extra else "")))
            r = liggghts(path, {"w": 500, "x0": 0, "y0": 0, "z0": 0, "vx": 0, "vy": 0, "vz": 0, "wx": 0, "wy": 0,
                                "wz": 0, "dt": 1e-6, "nsteps": 1, "every": 1, "coriolis": "implicit",
                                "out": os.path.join(tmp, "x")}, check=False)
        self.assertNotEqual(r.returncode, 0)
        return r.stdout + r.stderr

    def test_messages_name_the_keyword_and_accepted_values(self):
        cases = [
            ("fix frame all frame/rotating omega spinning 5",
             "fix frame/rotating: omega 'spinning': accepted values are constant, oscillating"),
            ("fix frame all frame/rotating omega constant",
             "fix frame/rotating: omega constant needs W (rad/s)"),
            ("fix frame all frame/rotating omega constant fast",
             "fix frame/rotating: omega constant W expects a number, got 'fast'"),
            ("fix frame all frame/rotating omega oscillating 30 0",
             "fix frame/rotating: omega oscillating F_HZ must be > 0 (Hz), got 0"),
            ("fix frame all frame/rotating omega constant 5 axis 1 0 0",
             "fix frame/rotating: axis (1, 0, 0): accepted values are 0 0 1 or 0 0 -1"),
            ("fix frame all frame/rotating omega constant 5 gravity down 0 -1 0",
             "fix frame/rotating: gravity g expects a number, got 'down'"),
            ("fix frame all frame/rotating omega constant 5 gravity 9.81 0 0 0",
             "fix frame/rotating: gravity direction (0, 0, 0) must be a non-zero vector"),
            ("fix frame all frame/rotating omega constant 5 velocities rotor",
             "fix frame/rotating: velocities 'rotor': accepted values are frame, lab"),
            ("fix frame all frame/rotating omega constant 5 coriolis midpoint",
             "fix frame/rotating: coriolis 'midpoint': accepted values are implicit, explicit"),
            ("fix frame all frame/rotating omega constant 5 phase 10",
             "fix frame/rotating: unknown keyword 'phase'. Usage: fix ID group frame/rotating omega constant W"),
            ("fix frame all frame/rotating omega constant 5 origin 0 0",
             "fix frame/rotating: keyword origin needs x y z"),
            ("fix frame all frame/rotating rpm 5000",
             "fix frame/rotating: expects 'omega constant W' or 'omega oscillating THETA0_DEG F_HZ'"),
        ]
        for line, needle in cases:
            with self.subTest(line=line):
                self.assertIn(needle, self.refused(line))
        out = self.refused("fix frame all frame/rotating omega constant 5",
                           extra="fix frame2 all frame/rotating omega constant 6")
        self.assertIn("fix frame/rotating: only one frame may be defined (fixes frame and frame2)", out)

    def test_2d_gravity_out_of_plane_refused(self):
        text = read_text(FREE2D)
        with tempfile.TemporaryDirectory() as tmp:
            path = os.path.join(tmp, "in.bad")
            with open(path, "w") as f:
                f.write(text.replace("gravity 9.81 0 -1 0", "gravity 9.81 0 0 -1"))
            r = liggghts(path, {"th0": 30, "f": 3, "x0": 0, "y0": 0, "vx": 0, "vy": 0, "wz": 0, "dt": 1e-5,
                                "nsteps": 1, "every": 1, "order": 1, "out": os.path.join(tmp, "x")}, check=False)
        self.assertNotEqual(r.returncode, 0)
        self.assertIn("fix frame/rotating: gravity direction (0, 0, -1): in 2D (dimension 2) it must lie in the xy "
                      "plane (gz = 0)", r.stdout + r.stderr)


if __name__ == "__main__":
    unittest.main()
