"""postprocess/chamber_settled.py on scripted data, no LIGGGHTS: the coverage estimator
against placed spots (a Monte Carlo of spherical caps at random on a sphere, and caps placed
on one spot), the time until 95 % of the hosts are 90 % covered against its closed form for
hosts whose spot area grows linearly (measured and extrapolated), and the settled-state
judgement on a series that starts with a transient."""
import math
import unittest

import numpy as np

import common  # noqa: F401  (paths)
import chamber_settled as cs

TIER = "unit"  # tests/list_tests.py: unit runs no Gmsh, OpenFOAM or LIGGGHTS

P = {"inner_radius": 0.015, "outer_radius": 0.075, "blade_tip_gap": 0.003}


def caps_covered(n_caps, cap_area, rng, points=20000, same_spot=False):
    """The fraction of a unit sphere covered by n_caps spherical caps of area cap_area,
    centred at random (or all at one point), measured on a Fibonacci point set."""
    k = np.arange(points) + 0.5
    z = 1 - 2 * k / points
    phi = math.pi * (1 + 5 ** 0.5) * k
    pts = np.column_stack([np.sqrt(1 - z * z) * np.cos(phi), np.sqrt(1 - z * z) * np.sin(phi), z])
    # a cap of area A = 2 pi (1 - cos t): the points within angle t of its centre
    cos_t = 1 - cap_area / (2 * math.pi)
    if same_spot:
        centres = np.tile([[0.0, 0.0, 1.0]], (n_caps, 1))
    else:
        c = rng.normal(size=(n_caps, 3))
        centres = c / np.linalg.norm(c, axis=1)[:, None]
    covered = np.zeros(points, dtype=bool)
    for cen in centres:
        covered |= pts @ cen >= cos_t
    return covered.mean()


def frames_linear(rates, t_end, n_dumps, r=37.5e-6, pp_rate=100.0, start=None):
    """Scripted dump frames: host i's spot area grows as rates[i] t (its column holds half),
    pp events at pp_rate per particle per second, particles at rest at r = 50 mm."""
    dt = 1e-6
    steps = np.linspace(0, t_end / dt, n_dumps + 1).round().astype(int)
    n = len(rates)
    out = []
    for s in steps:
        t = s * dt
        area = np.asarray(rates) * t if start is None else np.asarray(rates) * max(t - start, 0.0)
        fr = {"id": np.arange(1, n + 1, dtype=float), "radius": np.full(n, r), "x": np.full(n, 0.05),
              "y": np.zeros(n), "z": np.zeros(n), "vx": np.zeros(n), "vy": np.zeros(n), "vz": np.zeros(n),
              "f_events[1]": np.full(n, pp_rate * t), "f_events[2]": np.full(n, 10 * pp_rate * t),
              "f_events[3]": area / 2, "f_exit": np.zeros(n)}
        out.append((int(s), fr))
    return out, dt


class Coverage(unittest.TestCase):
    def test_random_caps_against_the_boolean_model(self):
        rng = np.random.default_rng(3)
        a = 4 * math.pi / 200            # a cap of 1/200 of the sphere
        for n in (50, 200, 600):
            runs = [caps_covered(n, a, rng, points=5000) for _ in range(40)]
            sem = np.std(runs) / math.sqrt(len(runs))
            want = float(cs.coverage_fraction(n * a, 1.0))
            # the Boolean model's exact mean is 1 - (1 - a/S)^n; exp(-n a / S) is 0.1-0.2 % above
            # it here, the point set's resolution ~0.2 %
            self.assertAlmostEqual(np.mean(runs), want, delta=4 * sem + 0.004, msg=f"{n} caps")

    def test_caps_on_one_spot_cover_less_than_the_estimate(self):
        # the estimator assumes spots land at random: spots that pile up on one place cover one cap
        rng = np.random.default_rng(1)
        a = 4 * math.pi / 200
        self.assertAlmostEqual(caps_covered(100, a, rng, same_spot=True), 1 / 200, delta=0.002)
        self.assertAlmostEqual(float(cs.coverage_fraction(100 * a, 1.0)), 1 - math.exp(-0.5), places=12)

    def test_time_to_cover_measured_and_extrapolated(self):
        r = 37.5e-6
        S = 4 * math.pi * r * r
        need = S * math.log(10)                      # 90 % coverage
        rates = np.linspace(1.0, 2.0, 101) * need    # host i covered to 90 % at 1 / (1 + i/100) s
        # hosts' times 1/rate_i * need: the 95 % quantile over hosts is the 5 % quantile of the rates
        want = float(np.percentile(need / rates, 95))
        frames, dt = frames_linear(rates, 1.5, 300, r)
        got = cs.time_to_cover(frames, dt, 0.0)
        self.assertFalse(got["t_cover_extrapolated"])
        self.assertAlmostEqual(got["t_cover_s"], want, delta=1.5 / 300)
        frames, dt = frames_linear(rates, 0.5, 50, r)         # ends before: from the rates
        got = cs.time_to_cover(frames, dt, 0.1)
        self.assertTrue(got["t_cover_extrapolated"])
        self.assertAlmostEqual(got["t_cover_s"], want, delta=1e-6)
        self.assertAlmostEqual(got["spot_rate_mean_m2_per_s"], float(rates.mean()), delta=1e-9 * rates.mean())
        self.assertAlmostEqual(got["spot_rate_cv"], float(rates.std() / rates.mean()), places=9)
        # a host that never gets a spot cannot be covered: the 95 % time is then none if > 5 % are such
        frames, dt = frames_linear(np.r_[rates, np.zeros(20)], 0.5, 50, r)
        self.assertIsNone(cs.time_to_cover(frames, dt, 0.1)["t_cover_s"])
        # exactly 5 % of 1000 without spots: the 95 % host is the last one covered, not an
        # interpolation towards never (the review's 5e298 s)
        many = np.r_[np.full(950, need), np.zeros(50)]
        frames, dt = frames_linear(many, 0.5, 50, r)
        got = cs.time_to_cover(frames, dt, 0.1)["t_cover_s"]
        self.assertIsNotNone(got)
        self.assertAlmostEqual(got, 1.0, places=6)


class Settled(unittest.TestCase):
    def scripted(self, transient_until):
        """100 particles: the pp rate 400 until transient_until, 100 after; at rest."""
        dt, n, T = 1e-6, 100, 0.5
        out = []
        for s in np.linspace(0, T / dt, 101).round().astype(int):
            t = s * dt
            ev = 400 * min(t, transient_until) + 100 * max(t - transient_until, 0)
            fr = {"id": np.arange(1, n + 1, dtype=float), "radius": np.full(n, 3.75e-5),
                  "x": np.full(n, 0.05), "y": np.zeros(n), "z": np.zeros(n), "vx": np.ones(n), "vy": np.zeros(n),
                  "vz": np.zeros(n), "f_events[1]": np.full(n, ev), "f_events[2]": np.full(n, 5 * ev),
                  "f_events[3]": np.zeros(n), "f_exit": np.zeros(n)}
            out.append((int(s), fr))
        return out, dt

    def test_a_transient_then_steady_rates(self):
        frames, dt = self.scripted(0.12)
        rows = cs.window_rows(frames, dt, P, 10)
        self.assertAlmostEqual(rows[-1]["pp_rate"], 100.0, places=6)
        self.assertAlmostEqual(rows[0]["pp_rate"], 400.0, places=6)
        j = cs.judge(rows, 3)
        self.assertTrue(j["settled"])
        self.assertAlmostEqual(j["t_settle"], 0.15, places=9)       # the first window wholly after 0.12 s
        self.assertAlmostEqual(j["pp_rate"]["mean"], 100.0, places=6)
        self.assertAlmostEqual(j["pw_rate"]["mean"], 500.0, places=6)

    def test_no_settled_state_if_the_transient_lasts(self):
        frames, dt = self.scripted(0.45)
        j = cs.judge(cs.window_rows(frames, dt, P, 10), 3)
        self.assertFalse(j["settled"])
        self.assertIsNone(j["t_settle"])

    def test_too_few_dumps_refused(self):
        frames, dt = self.scripted(0.1)
        with self.assertRaisesRegex(ValueError, "windows=200"):
            cs.window_rows(frames, dt, P, 200)


class Trends(unittest.TestCase):
    """chamber_study's judgements on scripted rows: T3 (heavy settle in the tip gap within
    0.5 s, light stay spread) can fail now, T6 (loading) is judged, A3 says when the air is
    not what makes the Blade share."""

    def row(self, **kw):
        r = {"n": 500, "rpm": 5000.0, "air": False, "particles": "light", "t_end": 0.5, "settled": True,
             "t_settle_s": 0.2, "pp_rate_settled": 10.0, "pw_rate_settled": 100.0, "outer_share_settled": 0.2,
             "gap_share_settled": 0.05, "gap_volume_share": 0.08,
             "blade_share_settled": 0.9, "outer_zone_share_end": 0.2, "blade_region_share_end": 0.9,
             "pw_over_pp": 10.0, "events_per_particle_per_s": 110.0, "pw_events_per_particle_per_s": 100.0,
             "mean_normal_force_N": None, "mean_tangential_force_N": None}
        r.update(kw)
        return r

    def test_settling(self):
        import chamber_study as st
        # judged on the tip gap's share against twice its volume share (0.16 here)
        self.assertEqual(st.settling_trend([self.row(particles="heavy", gap_share_settled=0.3)])[4], "consistent")
        self.assertEqual(st.settling_trend([self.row(particles="heavy", gap_share_settled=0.12,
                                                     outer_share_settled=0.7)])[4], "DIFFERS")
        self.assertEqual(st.settling_trend([self.row(particles="heavy", gap_share_settled=0.3,
                                                     t_settle_s=0.6)])[4], "DIFFERS")
        self.assertEqual(st.settling_trend([self.row(gap_share_settled=0.2)])[4], "DIFFERS")      # light
        self.assertEqual(st.settling_trend([self.row(settled=False)])[4], "DIFFERS")
        self.assertIn("not judged", st.settling_trend([self.row(t_end=0.1)])[4])

    def test_loading_and_air(self):
        import chamber_study as st
        rows = [self.row(), self.row(n=1000, pp_rate_settled=20.0)]
        t6 = [t for t in st.trends(rows, [5000.0]) if t[0] == "T6"]
        self.assertEqual(t6[0][4], "consistent")
        rows = [self.row(), self.row(n=1000, pp_rate_settled=1.0, pw_rate_settled=50.0)]
        self.assertEqual([t for t in st.trends(rows, [5000.0]) if t[0] == "T6"][0][4], "DIFFERS")
        a3 = [t for t in st.air_trends([self.row(), self.row(air=True)]) if t[0] == "A3"][0]
        self.assertIn("not an effect of the air", a3[4])
        a3 = [t for t in st.air_trends([self.row(blade_share_settled=0.6), self.row(air=True)]) if t[0] == "A3"][0]
        self.assertEqual(a3[4], "consistent")


if __name__ == "__main__":
    unittest.main()
