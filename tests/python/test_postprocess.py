"""Unit tests of the postprocessing: GCI on synthetic data with a known order, the
rpm fit, reference reading, OpenFOAM output parsing, and convergence analysis."""
import math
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
        self.assertEqual(pitot.band_at(pipe, 10000), (10.0, 40.0))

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
