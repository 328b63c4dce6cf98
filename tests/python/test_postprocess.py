"""Unit tests of the postprocessing: GCI on synthetic data with a known order, the
rpm fit, reference reading, OpenFOAM output parsing, and convergence analysis."""
import math
import os
import tempfile
import unittest

import common  # noqa: F401  (sets the import path)
from drycoat import airflow
import grid_convergence
from drycoat import hybridizer
from drycoat.fileio import write_json_atomic
import pitot
import scale_study

TIER = "unit"  # tests/list_tests.py: unit runs no Gmsh, OpenFOAM or LIGGGHTS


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


class ResumedReport(unittest.TestCase):
    def test_the_report_reads_the_end_of_a_resumed_run(self):
        """A solver resumed from iteration 300 writes postProcessing/<name>/300/; the report must
        read its end, not the killed run's end in 0/ (issue 20: the report was iteration 309's,
        3.2 % off the uninterrupted run)."""
        import pitot
        with tempfile.TemporaryDirectory() as case:
            for start, it, u in (("0", 309, 13.61), ("300", 611, 14.07)):
                for name, fn, line in (("probes", "U", f"{it} ({u} 0 0) (1 2 3)\n"),
                                       ("speedRange", "fieldMinMax.dat",
                                        f"{it} mag(U) 0 (0 0 0) {4 * u} (0.1 0.2 0.3)\n")):
                    d = os.path.join(case, "postProcessing", name, start)
                    os.makedirs(d, exist_ok=True)
                    with open(os.path.join(d, fn), "w") as f:
                        f.write("# Time  ...\n" + line)
            self.assertEqual(pitot.read_probe_vectors(case), [[14.07, 0.0, 0.0], [1.0, 2.0, 3.0]])
            self.assertAlmostEqual(pitot.read_max_speed(case)[0], 4 * 14.07)
            os.makedirs(os.path.join(case, "postProcessing", "probes", "600"))     # a restart that wrote nothing
            with open(os.path.join(case, "postProcessing", "probes", "600", "U"), "w") as f:
                f.write("# Time\n")
            self.assertEqual(pitot.read_probe_vectors(case)[0], [14.07, 0.0, 0.0])


class RestartTime(unittest.TestCase):
    FOOTER = "\n\n// ************************************************************************* //\n"

    def field(self, path, complete=True):
        os.makedirs(os.path.dirname(path), exist_ok=True)
        text = "FoamFile\n{\n    class volScalarField;\n}\ninternalField uniform 1;\n" + "x" * 500
        with open(path, "w") as f:
            f.write(text + (self.FOOTER if complete else ""))

    def test_a_cut_short_field_falls_back_to_the_last_complete_time(self):
        """A kill or a full disk while OpenFOAM writes time 100 leaves epsilon cut short: the
        rerun must continue from 50 (it restarted from 100 and failed for ever, issue 20 #4),
        and the time 100 is set aside, not deleted."""
        from drycoat import caserunner
        with tempfile.TemporaryDirectory() as case:
            for proc in ("processor0", "processor1"):
                for t in ("50", "100"):
                    for f in ("U", "p", "epsilon"):
                        self.field(os.path.join(case, proc, t, f), complete=not (t == "100" and f == "epsilon"
                                                                                  and proc == "processor1"))
            self.assertFalse(caserunner.complete_time(case, "100", ("U", "p", "epsilon")))
            self.assertTrue(caserunner.complete_time(case, "50", ("U", "p", "epsilon")))
            self.assertEqual(caserunner.latest_restart_time(case, ("U", "p", "epsilon")), "50")
            self.assertEqual(caserunner.set_aside_after(case, "50"), ["100"])
            for proc in ("processor0", "processor1"):
                self.assertEqual(sorted(os.listdir(os.path.join(case, proc))), ["100.incomplete", "50"])
            self.assertEqual(caserunner.written_times(case), ["50"])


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

    def test_probe_stop_rule_on_a_decaying_history(self):
        # probe speeds 10 + 5 exp(-i/50): over the window [n-w, n] (w = max(150, 0.3 n)) the
        # range is 5 (exp(-(n-w)/50) - exp(-n/50)); with tol 0.005 of the fastest (~10) the rule
        # first holds at the smallest n with that range < 0.05 x 10: 5 (1 - e^-3) e^(-(n-151)/50) < 0.05,
        # n = 379 (w = 150 up to n = 500).
        def speeds(n):
            return [[10 + 5 * math.exp(-i / 50), 3.0] for i in range(n)]
        res = {"Ux": [1.0] * 5 + [1e-3] * 995}
        first = next(n for n in range(151, 1000) if airflow.probes_settled(speeds(n), res, 0.005))
        expect = next(n for n in range(151, 1000) if 5 * (math.exp(-(n - 1 - 150) / 50) - math.exp(-(n - 1) / 50))
                      < 0.005 * (10 + 5 * math.exp(-(n - 1) / 50)))
        self.assertEqual(first, expect)
        self.assertEqual(first, 379)
        # residuals only 2 decades down: not settled; probe_stop 0: never
        self.assertFalse(airflow.probes_settled(speeds(600), {"Ux": [1.0] * 5 + [1e-2] * 595}, 0.005))
        self.assertFalse(airflow.probes_settled(speeds(600), res, 0.0))
        # a slow drift of 1 % per 100 iterations never settles at 0.5 %
        drift = [[10 * (1 + 1e-4 * i)] for i in range(2000)]
        self.assertFalse(airflow.probes_settled(drift, res, 0.005))

    def test_probe_stop_verdict_where_the_rule_held(self):
        # The window slides: a spread just under the threshold when the runner asks the solver
        # to stop can be just over it when the solver has stopped (CI, 2026-12-17). History:
        # 12 m/s (out of the window), then 10.049 / 10.000 alternating to iteration 400
        # (range 0.049 of 10.0: 0.0049 < 0.005), then three iterations at 9.995 (range 0.054 of
        # 9.995: 0.0054). The rule fails at 403 but held at 400, where the stop was asked, and
        # the last three moved by 0.005 / 10 = 5e-4 < 0.005: the verdict's iteration is 400.
        res = {"Ux": [1.0] * 5 + [1e-3] * 995}
        hist = [[12.0] if i < 200 else [10.049 if i % 2 == 0 else 10.0] for i in range(400)]
        stopped = hist + [[9.995]] * 3
        self.assertTrue(airflow.probes_settled(hist, res, 0.005))
        self.assertFalse(airflow.probes_settled(stopped, res, 0.005))
        self.assertEqual(airflow.settled_at(stopped, res, 0.005, stopped_at=400), 400)
        self.assertEqual(airflow.settled_at(hist, res, 0.005), 400)              # holds at the end
        # not where the runner asked to stop (no request, or one at 300, where the window still
        # holds the 12 m/s samples), or the stop took more than STOP_TAIL_MAX
        self.assertIsNone(airflow.settled_at(stopped, res, 0.005))
        self.assertFalse(airflow.probes_settled(hist[:300], res, 0.005))
        self.assertIsNone(airflow.settled_at(hist[:300] + [[10.0]] * 3, res, 0.005, stopped_at=300))
        late = hist + [[9.995]] * (airflow.STOP_TAIL_MAX + 1)
        self.assertIsNone(airflow.settled_at(late, res, 0.005, stopped_at=400))
        # the solver went on and the probes fell by 1 % (> 0.005): refused
        drifted = hist + [[10.0 - 0.1 * (j + 1) / 20] for j in range(20)]
        self.assertIsNone(airflow.settled_at(drifted, res, 0.005, stopped_at=400))
        # the residuals rose above 10^-2.5 of the first after the stop: refused
        res_up = {"Ux": [1.0] * 5 + [1e-3] * 395 + [5e-3] * 3}
        self.assertIsNone(airflow.settled_at(stopped, res_up, 0.005, stopped_at=400))
        # a steady drift never settles; probe_stop 0: never
        self.assertIsNone(airflow.settled_at([[10 * (1 + 1e-4 * i)] for i in range(2000)], res, 0.005))
        self.assertIsNone(airflow.settled_at(stopped, res, 0.0, stopped_at=400))

    def test_the_stop_iteration_is_a_function_of_the_history(self):
        # #20 defect 10: the stop must not depend on when the runner looked. first_settled
        # scans every iteration: the same first iteration whether the history is judged at
        # once, in chunks of any size (the monitor's polls), or resumed from 0 (a rerun);
        # and it is the first m at which probes_settled holds on the data up to m.
        res = {"Ux": [1.0] * 5 + [1e-3] * 995}
        hist = [[20.0 - 0.04 * i] if i < 200 else [10.049 if i % 2 == 0 else 10.0] for i in range(600)]
        once = airflow.first_settled(hist, res, 0.005)
        self.assertEqual(once, next(m for m in range(1, 601)
                                    if airflow.probes_settled(hist[:m], {"Ux": res["Ux"][:m]}, 0.005)))
        self.assertGreater(once, 350)
        for chunk in (1, 7, 50, 333):
            checked, found = 0, None
            for n in range(chunk, 600 + chunk, chunk):
                n = min(n, 600)
                found = airflow.first_settled(hist[:n], {"Ux": res["Ux"][:n]}, 0.005, checked)
                if found:
                    break
                checked = n - 1
            self.assertEqual(found, once, f"chunks of {chunk}")
        # residual rows ahead of the probe rows (the solver writes them first): judged on both
        self.assertEqual(airflow.first_settled(hist[:once - 1], res, 0.005), None)
        self.assertIsNone(airflow.first_settled(hist, res, 0.0))

    def test_kept_times_after_a_probe_stop(self):
        # the last two written times stay, and the times between the rule's first hold m and
        # the stop T go (whether the solver reached one depends on timing) -- but never the
        # last one: a run whose residual targets ended it between m and T (CI, 2026-12-21: the
        # final time 624 removed, the pitot report read nothing)
        from drycoat import caserunner
        with tempfile.TemporaryDirectory() as case:
            def times(ts):
                for t in ts:
                    os.makedirs(os.path.join(case, t))
            times(["0", "400", "500", "600", "624"])
            gone = caserunner.keep_last_times(case, drop_between=(599, 649))
            self.assertEqual(gone, ["400", "600"])
            self.assertEqual(sorted(os.listdir(case), key=float), ["0", "500", "624"])
            times(["600", "649", "700.incomplete"])
            caserunner.keep_last_times(case, drop_between=(599, 649))
            self.assertEqual(sorted(os.listdir(case)), ["0", "500", "649", "700.incomplete"])   # 600, 624 < T go

    def test_the_air_of_a_two_phase_transport_dictionary(self):
        # drift-flux layout: the continuous phase's (second) sub-dictionary, nested ones inside it
        # skipped, the particles' rho (first in the file) not taken
        import tempfile
        text = """phases (particles air);
particles { transportModel plastic; "(plastic|BinghamPlastic)Coeffs" { coeff 0; } rho 2330; }
air
{
    transportModel  Newtonian;
    "(plastic|BinghamPlastic)Coeffs" { coeff 0; muMax 1; }
    nu              1.5e-05;   // m2/s
    rho             1.2;
}
"""
        with tempfile.NamedTemporaryFile("w", suffix="transportProperties", delete=False) as f:
            f.write(text)
        block = airflow.air_block(f.name)
        os.remove(f.name)
        self.assertEqual(float(airflow.foam_entry(block, "rho", "tp").split()[-1]), 1.2)
        self.assertIn("nu              1.5e-05", block)
        self.assertNotIn("2330", block)

    def test_parameters_refused_with_range(self):
        with self.assertRaises(airflow.ParamError) as cm:
            airflow.parse_params(["rpm=-5"])
        self.assertIn("rpm", str(cm.exception))
        self.assertIn("100", str(cm.exception))
        with self.assertRaises(airflow.ParamError):
            airflow.parse_params(["nprocs=two"])


class ScaleStudy(unittest.TestCase):
    def test_rpm_for_scale_keeps_the_tip_speed(self):
        """Omega R_tip of the scaled device (R_tip from the geometry's own scaling) equals the
        1x device's at rpm_1x; analytic: U_tip = 2 pi rpm / 60 * R_tip."""
        p1 = hybridizer.parse_params([])
        u1 = 2 * math.pi * 5000 / 60 * hybridizer.scaled(p1)["blade_tip_radius"]
        for sc in (0.2, 0.75, 1.0, 5.0):
            rpm = airflow.rpm_for_scale(5000.0, sc)
            r_tip = hybridizer.scaled(dict(p1, scale=sc))["blade_tip_radius"]
            self.assertAlmostEqual(2 * math.pi * rpm / 60 * r_tip / u1, 1.0, places=12)
        self.assertAlmostEqual(airflow.rpm_for_scale(5000.0, 0.2), 25000.0)

    def test_nonsensical_scales_refused_with_the_range(self):
        for sc in (0.0, -1.0, float("nan"), float("inf"), 0.1, 60.0, 1e6):
            with self.assertRaises(airflow.ParamError) as cm:
                airflow.rpm_for_scale(5000.0, sc)
            self.assertIn("scale=", str(cm.exception))
            self.assertIn("0.1667..50", str(cm.exception))   # rpm 100..30000 at 5000 rpm for 1x

    def test_y_plus_lines_of_the_function_object(self):
        """The lines OpenFOAM v1912's yPlus function object prints (copied from a run's log)."""
        from drycoat import caserunner
        text = ("    patch chamber_walls y+ : min = 13.728301, max = 391.1084, average = 67.190547\n"
                "    patch rotor_walls y+ : min = 9.9853386, max = 377.53426, average = 89.147363\n")
        got = {m.group(1): [float(m.group(i)) for i in (2, 3, 4)] for m in caserunner.YPLUS_RE.finditer(text)}
        self.assertEqual(got, {"chamber_walls": [13.728301, 391.1084, 67.190547],
                               "rotor_walls": [9.9853386, 377.53426, 89.147363]})

    def test_departure_of_known_profiles(self):
        """Profiles differing by a known function: largest and rms difference."""
        s = [i / 100 for i in range(101)]
        ref = {"s": s, "q": [x * x for x in s]}
        other = {"s": [i / 40 for i in range(41)], "q": [x * x + 0.1 * x for x in (i / 40 for i in range(41))]}
        mx, rms = scale_study.departure(ref, other)
        self.assertAlmostEqual(mx, 0.1, delta=1e-3)                 # at s = 1
        self.assertAlmostEqual(rms, 0.1 * math.sqrt(sum(x * x for x in s) / len(s)), delta=1e-3)

    def test_no_interpolation_across_a_gap(self):
        """Samples missing inside the profile (a blade on the cut): no value there, values
        elsewhere; the departure is taken only where both profiles have samples."""
        xs = [i / 10 for i in range(11) if i not in (4, 5, 6)]
        ys = [1.0] * len(xs)
        self.assertIsNone(scale_study.interp(xs, ys, 0.5))
        self.assertEqual(scale_study.interp(xs, ys, 0.25), 1.0)
        ref = {"s": [i / 10 for i in range(11)], "q": [0.0 if i in (4, 5, 6) else 1.0 for i in range(11)]}
        self.assertEqual(scale_study.departure(ref, {"s": xs, "q": ys}), (0.0, 0.0))

    def test_cases_without_1x_or_at_other_tip_speeds_refused(self):
        c = lambda scale, tip: {"scale": scale, "tip_speed": tip}  # noqa: E731
        self.assertEqual(scale_study.check_cases([c(0.2, 49.7), c(1.0, 49.7)])["scale"], 1.0)
        with self.assertRaisesRegex(SystemExit, "scale 1"):
            scale_study.check_cases([c(0.2, 49.7), c(5.0, 49.7)])
        with self.assertRaisesRegex(SystemExit, "tip speeds differ"):
            scale_study.check_cases([c(0.2, 49.7), c(1.0, 49.8)])

    def test_normalised_profiles_of_a_synthetic_case(self):
        """Samples written as OpenFOAM's sets function object writes them: |U| = 2 U_tip,
        k = 1.5 (0.1 U_tip)^2 (intensity 0.1), p = 0.3 U_tip^2 -> 2, 0.1, 0.3 at s/L = d/L."""
        import tempfile
        u_tip, L = 12.5, 0.04
        with tempfile.TemporaryDirectory() as case:
            d = os.path.join(case, "postProcessing", "radialLines", "700")
            os.makedirs(d)
            cuts = {c: [[0.0, 0.0, 0.01], [L, 0.0, 0.01]] for c in scale_study.CUTS}
            write_json_atomic(os.path.join(case, "drycoat-case.json"), {"regions": {"radial_cuts": cuts}}, indent=None)
            for c in scale_study.CUTS:
                with open(os.path.join(d, f"{c}_U.csv"), "w") as f:
                    f.write("distance,U_0,U_1,U_2\n0.004,0,20,15\n0.02,-15,20,0\n")
                with open(os.path.join(d, f"{c}_k_p.csv"), "w") as f:
                    f.write(f"distance,k,p\n0.004,{1.5 * (0.1 * u_tip) ** 2},{0.3 * u_tip ** 2}\n"
                            f"0.02,{1.5 * (0.1 * u_tip) ** 2},{0.3 * u_tip ** 2}\n")
            pr = scale_study.normalised_profiles(case, u_tip)["radial_front"]
            self.assertEqual([round(x, 12) for x in pr["s"]], [0.1, 0.5])
            for q, v in (("speed", 2.0), ("intensity", 0.1), ("pressure", 0.3)):
                for x in pr[q]:
                    self.assertAlmostEqual(x, v, places=12)


class AirRegions(unittest.TestCase):
    """air_regions.edges_from_profile against profiles whose crossings are known in closed form."""

    def test_linear_profile_gives_thirds_of_the_span(self):
        import numpy as np
        from drycoat import air_regions
        r = np.linspace(0.015, 0.072, 58)
        edges, lo, hi = air_regions.edges_from_profile(r, 5 + 400 * r)
        span = 0.072 - 0.015
        self.assertAlmostEqual(edges[0], 0.015 + span / 3, delta=1e-12)
        self.assertAlmostEqual(edges[1], 0.015 + 2 * span / 3, delta=1e-12)
        self.assertAlmostEqual(lo, 5 + 400 * 0.015, delta=1e-12)

    def test_quadratic_profile_and_gaps(self):
        # u = r^2: f = (r^2 - r0^2) / (r1^2 - r0^2) reaches q at sqrt(r0^2 + q (r1^2 - r0^2));
        # NaN radii (inside the rotor) are skipped; linear interpolation between 400 samples
        import numpy as np
        from drycoat import air_regions
        r0, r1 = 0.02, 0.07
        r = np.linspace(r0, r1, 400)
        u = r ** 2
        u[5:9] = np.nan
        k13 = int(np.argmin(abs(r - math.sqrt(r0 ** 2 + (r1 ** 2 - r0 ** 2) / 3))))
        u[k13 - 1:k13 + 2] = np.nan                  # a gap across the first crossing: bridged linearly
        edges, _, _ = air_regions.edges_from_profile(r, u)
        for e, q in zip(edges, (1 / 3, 2 / 3)):
            self.assertAlmostEqual(e, math.sqrt(r0 ** 2 + q * (r1 ** 2 - r0 ** 2)), delta=5e-6)
        with self.assertRaises(ValueError):
            air_regions.edges_from_profile(r, np.full_like(r, 3.0))
        with self.assertRaises(ValueError):
            air_regions.edges_from_profile(r, np.full_like(r, np.nan))
        with self.assertRaisesRegex(ValueError, "Inner"):        # fast at the inner end: no slow third
            air_regions.edges_from_profile(r, np.where(r < 0.03, 10.0, 1.0) + r)


if __name__ == "__main__":
    unittest.main()
