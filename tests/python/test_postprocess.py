"""Unit tests of the postprocessing: GCI on synthetic data with a known order, the
rpm fit, reference reading, OpenFOAM output parsing, and convergence analysis."""
import math
import os
import unittest

import common  # noqa: F401  (sets the import path)
import airflow
import grid_convergence
import pitot


class GridConvergence(unittest.TestCase):
    def test_recovers_known_order_and_limit(self):
        # phi(h) = 10 + 3 h^2: p = 2, phi_ext = 10
        h = [1.0, 1.5, 2.25]
        phi = [10 + 3 * x ** 2 for x in h]
        g = grid_convergence.apparent_order(h, phi)
        self.assertAlmostEqual(g["p"], 2.0, places=6)
        self.assertAlmostEqual(g["phi_ext"], 10.0, places=6)
        self.assertFalse(g["oscillatory"])
        # GCI_fine = 1.25 |(phi1-phi2)/phi1| / (r^p - 1)
        self.assertAlmostEqual(g["gci_fine"], 1.25 * abs((phi[0] - phi[1]) / phi[0]) / (1.5 ** 2 - 1), places=9)

    def test_unequal_ratios(self):
        h = [1.0, 1.3, 2.0]
        phi = [5 - 0.7 * x ** 1.4 for x in h]
        g = grid_convergence.apparent_order(h, phi)
        self.assertAlmostEqual(g["p"], 1.4, places=5)
        self.assertAlmostEqual(g["phi_ext"], 5.0, places=5)

    def test_oscillatory_flagged(self):
        g = grid_convergence.apparent_order([1, 2, 4], [1.0, 1.2, 1.1])
        self.assertTrue(g["oscillatory"])


class Pitot(unittest.TestCase):
    def test_reference_copied_with_bands(self):
        ref = pitot.read_reference()
        self.assertEqual(len(ref), 4)
        pipe = [r for r in ref if "pipe (pitot)" in r["location"]][0]
        self.assertEqual((pipe["low"], pipe["high"]), (5.0, 20.0))
        # bands scale with the tip speed: twice the reference tip speed doubles them,
        # whether by rpm (10000 rpm, full size) or by size (5000 rpm, twice the radius)
        tip_ref = 2 * math.pi * 5000 / 60 * 0.095
        lo, hi = pitot.band_at(pipe, 2 * tip_ref)
        self.assertAlmostEqual(lo, 10.0)
        self.assertAlmostEqual(hi, 40.0)
        lo, hi = pitot.band_at(pipe, 0.2 * tip_ref)
        self.assertAlmostEqual(hi, 4.0)

    def test_volume_weighted_speed_percentiles(self):
        # three tetrahedra of volumes 1, 2 and 7 (x 1/6) at speeds 10, 20 and 30 m/s:
        # half the volume is slower than 30, so p50 = 30, and 10 % of it is at 10
        import tempfile
        import meshio
        import numpy as np
        pts, tets, speeds = [], [], []
        for k, (vol, v) in enumerate(((1, 10.0), (2, 20.0), (7, 30.0))):
            o = 10.0 * k
            pts += [(o, 0, 0), (o + vol, 0, 0), (o, 1, 0), (o, 0, 1)]
            tets.append([4 * k, 4 * k + 1, 4 * k + 2, 4 * k + 3])
            speeds.append((0.0, v, 0.0))
        with tempfile.TemporaryDirectory() as case:
            os.makedirs(os.path.join(case, "VTK", "case_7"))
            meshio.write(os.path.join(case, "VTK", "case_7", "internal.vtu"),
                         meshio.Mesh(np.array(pts, float), [("tetra", np.array(tets))],
                                     cell_data={"U": [np.array(speeds)]}))
            pc = pitot.speed_percentiles(case, qs=(5, 10.5, 25, 50, 99))
        self.assertEqual((pc["p5"], pc["p10.5"], pc["p25"], pc["p50"], pc["p99"]), (10.0, 20.0, 20.0, 30.0, 30.0))
        self.assertEqual(pc["max"], 30.0)

    def test_pipe_section_mean_of_a_laminar_profile(self):
        # Poiseuille profile u = 2 U_b (1 - r^2/R^2) along d in a pipe, cells of equal volume
        # at random places: the section mean is U_b, while the centre-line value is 2 U_b
        import numpy as np
        rng = np.random.default_rng(3)
        R, Ub = 0.015, 12.0
        d = np.array([1.0, 1.0, 0.0]) / np.sqrt(2)
        e1 = np.array([0.0, 0.0, 1.0])
        e2 = np.cross(d, e1)
        n = 40000
        ax = rng.uniform(-0.05, 0.05, n)
        r = R * np.sqrt(rng.uniform(0, 1, n))
        th = rng.uniform(0, 2 * np.pi, n)
        centre = np.array([0.1, -0.2, 0.3])
        c = centre + np.outer(ax, d) + np.outer(r * np.cos(th), e1) + np.outer(r * np.sin(th), e2)
        U = np.outer(2 * Ub * (1 - (r / R) ** 2), d) + np.outer(rng.normal(0, 0.5, n), e1)   # + crossflow noise
        bulk, cells = pitot.pipe_bulk_velocity((c, np.ones(n), U), centre, d, R)
        self.assertAlmostEqual(bulk / Ub, 1.0, delta=0.02)
        self.assertGreater(cells, 1000)

    def test_fit_through_origin(self):
        a, r2 = pitot.fit_through_origin([5000, 10000, 15000], [50, 100, 150])
        self.assertAlmostEqual(a, 0.01)
        self.assertAlmostEqual(r2, 1.0)
        a, r2 = pitot.fit_through_origin([5000, 10000, 15000], [50, 60, 70])
        self.assertLess(r2, 0.9)

    def test_minmax_line(self):
        line = ("560\tmag(U)\t0.00000000e+00\t(-1.37e-02 -8.8e-03 4.0e-02)\t0\t7.53685210e+01\t"
                "(-8.60615443e-02 3.69418880e-03 3.66233797e-02)\t0\n")
        v, where = pitot.parse_minmax_line(line)
        self.assertAlmostEqual(v, 75.3685210)
        self.assertAlmostEqual(where[2], 0.0366233797)


class Convergence(unittest.TestCase):
    LOG = """Time = 1

smoothSolver:  Solving for Ux, Initial residual = 1, Final residual = 0.01, No Iterations 2
GAMG:  Solving for p, Initial residual = 1, Final residual = 0.02, No Iterations 2
GAMG:  Solving for p, Initial residual = 0.5, Final residual = 0.02, No Iterations 2
ExecutionTime = 0.5 s  ClockTime = 1 s

Time = 2

smoothSolver:  Solving for Ux, Initial residual = 0.1, Final residual = 0.001, No Iterations 2
GAMG:  Solving for p, Initial residual = nan, Final residual = nan, No Iterations 2
ExecutionTime = 0.9 s  ClockTime = 1 s
"""

    def test_parse_residuals_first_solve_per_iteration(self):
        res, times = airflow.parse_residuals(self.LOG)
        self.assertEqual(res["Ux"], [1.0, 0.1])
        self.assertEqual(res["p"][0], 1.0)
        self.assertTrue(math.isnan(res["p"][1]))
        self.assertEqual(times, [0.5, 0.9])

    def test_parameters_refused_with_range(self):
        with self.assertRaises(airflow.ParamError) as cm:
            airflow.parse_params(["rpm=-5"])
        self.assertIn("rpm", str(cm.exception))
        self.assertIn("100", str(cm.exception))
        with self.assertRaises(airflow.ParamError):
            airflow.parse_params(["nprocs=two"])


if __name__ == "__main__":
    unittest.main()
