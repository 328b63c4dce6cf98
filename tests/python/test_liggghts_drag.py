"""fix air/drag through the LIGGGHTS driver: a particle released in a uniform stream
against the analytic solution of the same C_D law (Stokes, intermediate, Newton
regimes), the stiff case dt/tau = 1e4, and bad arguments refused."""
import math
import re
import os
import tempfile
import unittest

from common import ROOT, liggghts
from drycoat.fileio import read_text, write_text_atomic

TIER = "integration"  # tests/list_tests.py: unit runs no Gmsh, OpenFOAM or LIGGGHTS

SCRIPT = os.path.join(ROOT, "tests/liggghts/in.single_particle")
RHO_G, MU_G = 1.2, 1.8e-5
D_INTER, N_INTER = 18.5, 0.6


def analytic_slip(regime, w0, d, rho, t):
    m = rho * math.pi * d ** 3 / 6
    A = math.pi * d * d / 4
    if regime == "stokes":
        return w0 * math.exp(-t / (rho * d * d / (18 * MU_G)))
    if regime == "intermediate":
        c = 0.5 * D_INTER * RHO_G * A * (MU_G / (RHO_G * d)) ** N_INTER / m
        return (w0 ** -0.4 + 0.4 * c * t) ** -2.5
    k = 0.5 * D_INTER * 500 ** -N_INTER * RHO_G * A / m     # the default Newton C_D, continuous at Re = 500
    return w0 / (1 + k * w0 * t)


class SingleParticle(unittest.TestCase):
    def run_case(self, d, rho, u, dt, nsteps, integration="auto", every=None):
        with tempfile.TemporaryDirectory() as tmp:
            out = os.path.join(tmp, "v.txt")
            r = liggghts(SCRIPT, {"d": d, "rho": rho, "u": u, "dt": dt, "nsteps": nsteps,
                                  "integration": integration, "out": out, "every": every or max(1, nsteps // 10)})
            rows = [tuple(map(float, ln.split())) for ln in read_text(out).splitlines() if not ln.startswith("#")]
        return rows, r.stdout

    def check_regime(self, regime, d, rho, u, dt, nsteps, tol):
        rows, _ = self.run_case(d, rho, u, dt, nsteps)
        self.assertGreater(len(rows), 5)
        for t, vx in rows:
            exact = u - analytic_slip(regime, u, d, rho, t)
            self.assertAlmostEqual(vx / exact, 1.0, delta=tol, msg=f"{regime} t={t}: {vx} vs {exact}")

    def test_stokes(self):          # Re = 0.67
        self.check_regime("stokes", 20e-6, 2500, 0.5, 1e-5, 600, 0.01)
        _, out = self.run_case(20e-6, 2500, 0.5, 1e-5, 10)
        self.assertIn("0 outside the field", out)
        self.assertIn("max Re 0.6667", out)

    def test_intermediate(self):    # Re 267 -> 60
        self.check_regime("intermediate", 400e-6, 5000, 10.0, 1e-5, 20000, 0.01)

    def test_newton(self):          # Re 3300 -> 2800
        self.check_regime("newton", 1e-3, 5000, 50.0, 1e-5, 5000, 0.01)

    def test_stiff_dt_over_tau_1e4_bounded(self):
        d, rho = 2e-6, 2500
        tau = rho * d * d / (18 * MU_G)          # 3.1e-5 s
        rows, out = self.run_case(d, rho, 0.01, 1e4 * tau, 50, integration="auto", every=1)
        for _, vx in rows:
            self.assertTrue(math.isfinite(vx))
            self.assertLessEqual(vx, 0.01 * (1 + 1e-9))
            self.assertGreaterEqual(vx, 0.0)
        self.assertAlmostEqual(rows[-1][1], 0.01, places=9)
        self.assertIn("implicit drag update for 100 % of particle-steps", out)
        # the fix times itself: a share of the run between 0 and 100 %
        m = re.search(r"time in the fix ([0-9.eE+-]+) s of ([0-9.eE+-]+) s \(([0-9.eE+-]+) % of the run\)", out)
        self.assertIsNotNone(m, out[-2000:])
        fix_s, run_s, share = (float(g) for g in m.groups())
        self.assertGreaterEqual(fix_s, 0.0)
        self.assertLessEqual(fix_s, run_s * (1 + 1e-6))
        self.assertTrue(0.0 <= share <= 100.0)

    def test_explicit_at_dt_over_tau_100_diverges_and_is_reported(self):
        # explicit drag at dt = 100 tau amplifies the slip 99x per step: the particle is
        # flung out of the box and the run must stop with an error, not carry on
        d, rho = 2e-6, 2500
        tau = rho * d * d / (18 * MU_G)
        with tempfile.TemporaryDirectory() as tmp:
            r = liggghts(SCRIPT, {"d": d, "rho": rho, "u": 0.1, "dt": 100 * tau, "nsteps": 20,
                                  "integration": "explicit", "out": os.path.join(tmp, "v"), "every": 1}, check=False)
        self.assertNotEqual(r.returncode, 0)
        self.assertIn("Lost atoms", r.stdout + r.stderr)

    def test_bad_arguments_refused(self):
        with tempfile.TemporaryDirectory() as tmp:
            bad = read_text(SCRIPT).replace("integration ${integration}", "interpolation cubic")
            path = os.path.join(tmp, "in.bad")
            write_text_atomic(path, bad)
            r = liggghts(path, {"d": 1e-4, "rho": 2500, "u": 1, "dt": 1e-5, "nsteps": 1, "integration": "auto",
                                "out": os.path.join(tmp, "x"), "every": 1}, check=False)
            self.assertNotEqual(r.returncode, 0)
            self.assertIn("interpolation 'cubic': accepted values are nearest, cell, linear", r.stdout + r.stderr)
            bad2 = read_text(SCRIPT).replace("field uniform ${u} 0 0", "field /nonexistent/case")
            write_text_atomic(path, bad2)
            r = liggghts(path, {"d": 1e-4, "rho": 2500, "u": 1, "dt": 1e-5, "nsteps": 1, "integration": "auto",
                                "out": os.path.join(tmp, "x"), "every": 1}, check=False)
            self.assertNotEqual(r.returncode, 0)
            self.assertIn("not an OpenFOAM case", r.stdout + r.stderr)


class InATurningFrame(unittest.TestCase):
    """frame_fix: a particle in the frame of fix frame/rotating (500 rad/s about +z), at rest in
    the lab at the start, in a uniform lab wind U (Stokes regime): mapped to the lab it must
    follow the lab solution x = x0 + U t - U tau (1 - exp(-t/tau)) (the wind seen in the frame
    turns and the frame's Coriolis and centrifugal forces act, so only a correct mapping of
    position, velocity and force gives the straight lab path)."""

    def test_stokes_particle_in_a_wind_seen_from_the_rotor_frame(self):
        W, U, d, rho, dt, n = 500.0, 0.5, 20e-6, 2500.0, 1e-6, 10000
        tau = rho * d * d / (18 * MU_G)
        x0 = (0.01, 0.002, 0.0)
        script = "\n".join([
            "atom_style granular", "atom_modify map array sort 0 0", "boundary f f f", "newton off",
            "communicate single vel yes", "units si", "region box block -0.05 0.05 -0.05 0.05 -0.05 0.05 units box",
            "create_box 1 box", "neighbor 0.002 bin", "neigh_modify delay 0",
            "fix m1 all property/global youngsModulus peratomtype 5.e6",
            "fix m2 all property/global poissonsRatio peratomtype 0.45",
            "fix m3 all property/global coefficientRestitution peratomtypepair 1 0.9",
            "fix m4 all property/global coefficientFriction peratomtypepair 1 0.5",
            "pair_style gran model hertz tangential history", "pair_coeff * *", f"timestep {dt}",
            f"create_atoms 1 single {x0[0]} {x0[1]} {x0[2]} units box", f"set atom 1 diameter {d} density {rho}",
            "fix integr all nve/sphere",
            f"fix drag all air/drag field uniform {U} 0 0 rho_g {RHO_G} mu_g {MU_G} frame_fix frame",
            f"fix frame all frame/rotating omega constant {W} velocities lab",
            "dump traj all custom 1000 traj.txt id x y z", 'dump_modify traj format "%d %.17g %.17g %.17g"',
            f"run {n}"]) + "\n"
        with tempfile.TemporaryDirectory() as tmp:
            with open(os.path.join(tmp, "in.wind"), "w") as f:
                f.write(script)
            liggghts(os.path.join(tmp, "in.wind"), {}, cwd=tmp)
            lines = read_text(os.path.join(tmp, "traj.txt")).split("ITEM: TIMESTEP\n")[1:]
        worst, path = 0.0, 0.0
        for block in lines:
            rows = block.splitlines()
            step = int(rows[0])
            x, y, _ = map(float, rows[-1].split()[1:4])
            t = step * dt
            c, s_ = math.cos(W * t), math.sin(W * t)
            xl, yl = c * x - s_ * y, s_ * x + c * y
            ex = x0[0] + U * t - U * tau * (1 - math.exp(-t / tau))
            worst = max(worst, math.hypot(xl - ex, yl - x0[1]))
            path = ex - x0[0]
        print(f"\n  wind seen from a frame at {W:g} rad/s: lab path {path * 1e3:.3f} mm, largest deviation from the "
              f"lab solution {worst * 1e6:.3f} um")
        # measured: 2.13e-7 m at dt = 1 us (4.3e-7 at 2 us, 1.05e-7 at 0.5 us: first order, the
        # explicit drag's own error -- the same run in the lab frame deviates by 2.08e-7 m); the
        # velocity mapped at n+1 instead of n+1/2 gave 9.9e-6 m
        self.assertGreater(path, 1e-3)
        self.assertLess(worst, 1e-4 * path)

    def test_frame_fix_must_name_a_frame(self):
        with tempfile.TemporaryDirectory() as tmp:
            path = os.path.join(tmp, "in.bad")
            with open(path, "w") as f:
                f.write("atom_style granular\nregion box block -1 1 -1 1 -1 1 units box\ncreate_box 1 box\n"
                        "fix drag all air/drag field uniform 1 0 0 frame_fix nosuch\nrun 0\n")
            r = liggghts(path, {}, check=False)
        self.assertIn("frame_fix nosuch not found", r.stdout + r.stderr)


if __name__ == "__main__":
    unittest.main()
