"""fix air/drag through the LIGGGHTS driver: a particle released in a uniform stream
against the analytic solution of the same C_D law (Stokes, intermediate, Newton
regimes), the stiff case dt/tau = 1e4, and bad arguments refused."""
import math
import re
import os
import tempfile
import unittest

from common import ROOT, liggghts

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
            rows = [tuple(map(float, l.split())) for l in open(out) if not l.startswith("#")]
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
            bad = open(SCRIPT).read().replace("integration ${integration}", "interpolation cubic")
            path = os.path.join(tmp, "in.bad")
            open(path, "w").write(bad)
            r = liggghts(path, {"d": 1e-4, "rho": 2500, "u": 1, "dt": 1e-5, "nsteps": 1, "integration": "auto",
                                "out": os.path.join(tmp, "x"), "every": 1}, check=False)
            self.assertNotEqual(r.returncode, 0)
            self.assertIn("interpolation 'cubic': accepted values are nearest, cell, linear", r.stdout + r.stderr)
            bad2 = open(SCRIPT).read().replace("field uniform ${u} 0 0", "field /nonexistent/case")
            open(path, "w").write(bad2)
            r = liggghts(path, {"d": 1e-4, "rho": 2500, "u": 1, "dt": 1e-5, "nsteps": 1, "integration": "auto",
                                "out": os.path.join(tmp, "x"), "every": 1}, check=False)
            self.assertNotEqual(r.returncode, 0)
            self.assertIn("not an OpenFOAM case", r.stdout + r.stderr)


if __name__ == "__main__":
    unittest.main()
