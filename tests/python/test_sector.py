"""Oscillating sector (dem/sector.py): the prescribed container angle, a disc resting on
the wall, a head-on collision's restitution, the mixing measure and the lambda fit."""
import glob
import json
import math
import os
import random
import subprocess
import tempfile
import unittest

import numpy as np

from common import ROOT

from drycoat import contacts, sector
from drycoat.fileio import read_json
import sector_diagnostics as sd

TIER = "integration"  # tests/list_tests.py: unit runs no Gmsh, OpenFOAM or LIGGGHTS

PY = "/usr/bin/python3"


def run_sector(out, *pairs):
    flags = [a for a in pairs if a.startswith("--")]
    pairs = [a for a in pairs if not a.startswith("--")]
    r = subprocess.run([PY, os.path.join(ROOT, "dem/sector.py"), "--out", out, *flags, *pairs], capture_output=True,
                       text=True, timeout=1200)
    if r.returncode != 0:
        raise AssertionError(r.stdout + r.stderr)
    with open(os.path.join(out, "sector.json")) as f:
        return json.load(f)


class Parameters(unittest.TestCase):
    tier = "unit"      # no tool runs (tests/list_tests.py)

    def test_refused_with_range(self):
        for pair, needle in (("f=0", "f=0: accepted range"), ("bed=ternary", "unary, binary"),
                             ("steps_per_contact=2", "[5, 1000]"), ("damping_scale=500", "damping_scale")):
            with self.assertRaises(sector.ParamError) as cm:
                sector.parse_params([pair])
            self.assertIn(needle, str(cm.exception))

    def test_time_step_from_contact_time(self):
        p = sector.parse_params([])
        b = sector.bed_setup(p)
        dt, tc = sector.time_step(b, 20)
        self.assertAlmostEqual(dt, tc / 20)
        m = 2500 * math.pi * 0.4e-3 ** 3 / 6
        # particle-particle (m* = m/2) and particle-wall (m* = m): the shorter one
        tc_pp = contacts.dashpot_contact_time(230.5, 0.0013, m / 2)
        tc_pw = contacts.dashpot_contact_time(461.0, 0.0027, m)
        self.assertAlmostEqual(tc, min(tc_pp, tc_pw))

    def test_consistent_contacts_reproduce_the_unary_table_and_fix_the_binary(self):
        # appendix C applied to one pair reproduces the unary table (printed to 2 digits)
        b = sector.bed_setup(sector.parse_params(["bed=unary", "contacts=consistent"]))
        self.assertAlmostEqual(b["kn_pp"][0][0], 230.5, places=6)
        self.assertAlmostEqual(b["kn_pw"][0], 461.0, places=6)
        self.assertAlmostEqual(b["eta_pp"][0][0] / 0.0013, 1.0, delta=0.035)
        self.assertAlmostEqual(b["eta_pw"][0] / 0.0027, 1.0, delta=0.035)
        # binary: small-small 778.0 N/m (= 1556 / 2: kn ~ m* / d^2) with the printed damping 0.0045
        b = sector.bed_setup(sector.parse_params(["bed=binary", "contacts=consistent"]))
        self.assertAlmostEqual(b["kn_pp"][0][0], 1556.0 / 2, places=9)
        self.assertAlmostEqual(b["eta_pp"][0][0] / 0.0045, 1.0, delta=0.01)
        self.assertEqual(b["kn_pp"][1][1], 1556.0)
        # every pair rebounds with e = 0.5 (the spring-dashpot's own restitution formula)
        m = [t["mass"] for t in b["types"]]
        for i in range(2):
            for j in range(2):
                ms = m[i] * m[j] / (m[i] + m[j])
                self.assertAlmostEqual(contacts.dashpot_restitution(b["kn_pp"][i][j], b["eta_pp"][i][j], ms), 0.5,
                                       places=9)
            self.assertAlmostEqual(contacts.dashpot_restitution(b["kn_pw"][i], b["eta_pw"][i], m[i]), 0.5, places=9)
        # the printed binary table: e from 0.055 (small-small) to 0.71 (large-large)
        b = sector.bed_setup(sector.parse_params(["bed=binary"]))
        self.assertAlmostEqual(contacts.dashpot_restitution(77.79, 0.0045, m[0] / 2), 0.055, delta=0.002)
        self.assertAlmostEqual(contacts.dashpot_restitution(1556.0, 0.0090, m[1] / 2), 0.713, delta=0.002)

    def test_mass_preserving_2d_density(self):
        b = sector.bed_setup(sector.parse_params(["bed=binary"]))
        for t in b["types"]:
            self.assertAlmostEqual(t["rho2d"] * math.pi * t["d"] ** 2 / 4, t["mass"])

    def test_size_spread_lays_a_random_bed_of_sphere_masses(self):
        # issue 22: discs d (1 + s u), u uniform in [-1, 1], each with a sphere's mass, laid
        # without overlap inside the container; the time step from the smallest disc
        p = sector.parse_params(["bed=unary", "size_spread=0.1"])
        b = sector.bed_setup(p)
        parts = sector.initial_particles(p, b, random.Random(3))
        d0 = 0.4e-3
        d = np.array([q[1] for q in parts])
        self.assertEqual(len(parts), 1399)
        self.assertGreaterEqual(d.min(), 0.9 * d0)
        self.assertLessEqual(d.max(), 1.1 * d0)
        self.assertGreater(d.max() - d.min(), 0.19 * d0)                 # the whole range is drawn
        self.assertAlmostEqual(d.mean() / d0, 1.0, delta=0.006)          # 4 standard errors of the mean
        for q in parts:
            self.assertAlmostEqual(q[2] * math.pi * q[1] ** 2 / 4, 2500 * math.pi * q[1] ** 3 / 6, delta=1e-18)
        xy = np.array([(q[3], q[4]) for q in parts])
        r = np.hypot(xy[:, 0], xy[:, 1])
        self.assertTrue(np.all(r - d / 2 >= b["R1"]) and np.all(r + d / 2 <= b["R2"]))
        gap = np.hypot(xy[:, None, 0] - xy[None, :, 0], xy[:, None, 1] - xy[None, :, 1]) - (d[:, None] + d[None, :]) / 2
        np.fill_diagonal(gap, 1.0)
        self.assertGreater(gap.min(), 0)
        m_min = 2500 * math.pi * (0.9 * d0) ** 3 / 6
        _, tc = sector.time_step(b, 20)
        self.assertAlmostEqual(tc, min(contacts.dashpot_contact_time(230.5, 0.0013, m_min / 2),
                                       contacts.dashpot_contact_time(461.0, 0.0027, m_min)))
        # no spread: the table's diameter for every disc, the same start as before
        p0 = sector.parse_params(["bed=unary"])
        self.assertEqual({q[1] for q in sector.initial_particles(p0, sector.bed_setup(p0), random.Random(3))}, {d0})

    def test_binary_initial_layers(self):
        p = sector.parse_params(["bed=binary"])
        b = sector.bed_setup(p)
        parts = sector.initial_particles(p, b, random.Random(3))
        self.assertEqual(sum(1 for q in parts if q[0] == 2), 198)
        self.assertEqual(sum(1 for q in parts if q[0] == 1), 1320)
        r_large = [math.hypot(q[3], q[4]) for q in parts if q[0] == 2]
        r_small = [math.hypot(q[3], q[4]) for q in parts if q[0] == 1]
        self.assertLess(max(r_small), b["R2"])
        self.assertGreater(min(r_large), max(r_small))         # large under (outside of) small
        # 4 layers of large: their radial extent is about 4 rows
        self.assertLess(max(r_large) - min(r_large), 4 * 1.2e-3)


class ContainerMotion(unittest.TestCase):
    def test_prescribed_angle_over_20_cycles(self):
        with tempfile.TemporaryDirectory() as d:
            rec = run_sector(d, "n_scale=0.005", "f=10", "cycles=20", "settle=0.002", "steps_per_contact=5",
                             "dumps_per_cycle=8")
            files = sorted(glob.glob(os.path.join(d, "walls_*.stl")), key=lambda f: int(f.split("_")[-1][:-4]))
            import meshio
            worst = first_cycle = last_cycle = 0.0
            for f in files:
                step = int(f.split("_")[-1][:-4])
                pts = meshio.read(f).points
                cx, cy = pts[:, 0].mean(), pts[:, 1].mean()
                ang = math.atan2(cx, -cy)
                t = step * rec["dt"]
                err = abs(ang - math.radians(30.0) * math.sin(2 * math.pi * 10 * t))
                worst = max(worst, err)
                if t * 10 <= 1:
                    first_cycle = max(first_cycle, err)
                if t * 10 >= 19:
                    last_cycle = max(last_cycle, err)
            step_angle = math.radians(30.0) * 2 * math.pi * 10 * rec["dt"]
            print(f"\nriggle over 20 cycles: max |theta - theta0 sin(2 pi f t)| = {math.degrees(worst):.3g} deg "
                  f"(one step of phase = {math.degrees(step_angle):.3g} deg); cycle 1: "
                  f"{math.degrees(first_cycle):.3g}, cycle 20: {math.degrees(last_cycle):.3g} deg")
            self.assertGreater(len(files), 100)
            # the mesh is within one step of phase of the formula (it is moved inside the
            # step) and that offset does not grow: no drift over 20 cycles
            self.assertLess(worst, 1.05 * step_angle)
            self.assertLess(abs(last_cycle - first_cycle), 0.05 * step_angle)


class Contacts(unittest.TestCase):
    def test_disc_resting_on_wall(self):
        # one disc, released at rest on the flat facet at the bottom of the outer arc
        # (at R2 cos(psi / 2 nseg) from the pivot): overlap = m g / kn_pw
        with tempfile.TemporaryDirectory() as d:
            rec = run_sector(d, "n_scale=0.0007", "stiffness_scale=0.01", "damping_scale=0.1", "settle=0.2",
                             "--settle-only", "v_init=0")
            fr = sd.read_dump(os.path.join(d, "settled.dump"))[-1][1]
            self.assertEqual(len(fr["x"]), 1)
            r = math.hypot(fr["x"][0], fr["y"][0])
            facet = rec["bed"]["R2"] * math.cos(math.radians(rec["bed"]["psi_deg"]) / (2 * sector.WALL_SEGMENTS))
            overlap = r + fr["radius"][0] - facet    # centre is radius - overlap from the facet
            self.assertLess(abs(fr["x"][0]), 1e-9)
            m = fr["mass"][0]
            self.assertAlmostEqual(m / (2500 * math.pi * 0.4e-3 ** 3 / 6), 1.0, places=6)   # disc mass = sphere mass
            expected = m * 9.81 / (0.01 * 461.0)
            self.assertAlmostEqual(overlap / expected, 1.0, delta=0.02)

    def test_head_on_collision_restitution(self):
        d, rho, kn, eta = 0.4e-3, 2500.0, 230.5, 0.0013
        m = rho * math.pi * d ** 3 / 6
        rho2d = m / (math.pi * d * d / 4)
        e_exact = contacts.dashpot_restitution(kn, eta, m / 2)
        tc = contacts.dashpot_contact_time(kn, eta, m / 2)
        from common import liggghts
        with tempfile.TemporaryDirectory() as tmp:
            out = os.path.join(tmp, "v")
            r = liggghts(os.path.join(ROOT, "tests/liggghts/in.disc_collision"),
                         {"d": d, "rho2d": rho2d, "kn": kn, "eta": eta, "v": 0.01, "dt": tc / 200,
                          "nsteps": int(0.2 * d / 0.01 / (tc / 200) + 400), "out": out}, cwd=tmp)
            with open(out) as fh:
                v1, v2 = (float(x) for x in fh.read().split()[1:3])
        self.assertIn(f"mass {m:.6g}"[:10], r.stdout)
        e = (v2 - v1) / (2 * 0.01)
        self.assertAlmostEqual(e / e_exact, 1.0, delta=0.01, msg=f"e = {e}, expected {e_exact}")


class Mixing(unittest.TestCase):
    tier = "unit"      # no tool runs (tests/list_tests.py; traced)

    R1, R2, PSI = 0.015, 0.060, math.radians(60)

    def arrangement(self, segregated, n=4000, seed=2):
        rng = np.random.default_rng(seed)
        r = np.sqrt(rng.uniform(self.R1 ** 2, self.R2 ** 2, n))
        phi = rng.uniform(-self.PSI / 2, self.PSI / 2, n)
        frac = 198 / 1518
        if segregated:
            large = r > np.quantile(r, 1 - frac)
        else:
            large = rng.uniform(size=n) < frac
        return r, phi, large

    def test_segregated_vs_mixed(self):
        d0 = ((1320 * 0.6e-3 ** 3 + 198 * 1.2e-3 ** 3) / 1518) ** (1 / 3)
        m_seg, s_seg, n_seg = sd.mixing_cells(*self.arrangement(True), self.R1, self.R2, self.PSI, d0)
        m_mix, s_mix, n_mix = sd.mixing_cells(*self.arrangement(False), self.R1, self.R2, self.PSI, d0)
        self.assertGreater(s_seg, 0.25)
        self.assertLess(s_mix, 0.15)
        self.assertAlmostEqual(m_mix, 198 / 1518, delta=0.02)
        self.assertGreater(n_seg, 50)

    def test_lambda_fit(self):
        c = np.linspace(0, 20, 81)
        s = 0.4 * np.exp(-0.09 * c)
        s0, lam = sd.fit_decay(c, s)
        self.assertAlmostEqual(lam, 0.09, places=9)
        self.assertAlmostEqual(s0, 0.4, places=9)
        noisy = s * (1 + 0.02 * np.sin(7 * c))
        self.assertAlmostEqual(sd.fit_decay(c, noisy)[1], 0.09, delta=0.005)
        # the excess over the well-mixed fraction: mean = c_inf + a exp(-lambda cycles)
        c_inf = 198 / 1518
        mean = c_inf + 0.1 * np.exp(-0.2 * c)
        self.assertAlmostEqual(sd.fit_decay(c, mean - c_inf)[1], 0.2, places=9)
        self.assertEqual(sd.fit_decay(c, -np.ones_like(c)), (None, None))


class HeapMeasures(unittest.TestCase):
    """Asymmetry and swing on synthetic dumps: a bed that rocks rigidly with the container
    (stagnant, f_crit-like), and beds whose heap shifts by +-S about the container's
    symmetry line in phase / in antiphase with the motion (below / above f_crit)."""

    def make_run(self, tmp, shift_deg, tunnelled=False):
        rec = run_sector(tmp, "--dry-run", "--force", "bed=unary", "f=2", "cycles=3", "n_scale=0.02")
        dt, f = rec["dt"], 2.0
        th0 = math.radians(rec["bed"]["theta0_deg"])
        rng = np.random.default_rng(1)
        n = 40
        r = rng.uniform(0.02, 0.029, n)
        if tunnelled:
            r[0] = rec["bed"]["R2"] + 1e-3    # one disc beyond the outer wall
        phi = rng.uniform(-0.3, 0.3, n)
        phi -= phi.mean()   # mass centre on the symmetry line at rest
        every = rec["dump_every"]
        with open(os.path.join(tmp, "dump.sector"), "w") as fh:
            for k in range(0, rec["n_osc"] + 1, every):
                t = k * dt
                a = th0 * math.sin(2 * math.pi * f * t) + math.radians(shift_deg) * math.cos(2 * math.pi * f * t)
                fh.write(f"ITEM: TIMESTEP\n{k}\nITEM: NUMBER OF ATOMS\n{n}\nITEM: BOX BOUNDS ff ff pp\n"
                         "-1 1\n-1 1\n-1 1\nITEM: ATOMS id type radius mass x y vx vy omegaz\n")
                for i in range(n):
                    x, y = r[i] * math.sin(phi[i] + a), -r[i] * math.cos(phi[i] + a)
                    fh.write(f"{i + 1} 1 2e-4 8e-8 {x:.17g} {y:.17g} 0 0 0\n")
        return sd.analyse(tmp, skip_cycles=1, plots=False)

    def test_stagnant_bed_has_no_asymmetry_or_swing(self):
        with tempfile.TemporaryDirectory() as tmp:
            s = self.make_run(tmp, 0.0)
        self.assertLess(abs(s["asymmetry_deg"]), 1e-9)
        self.assertLess(s["swing_deg"], 1e-9)

    def test_mirror_heaps_change_sign_swing_does_not(self):
        for shift in (4.0, -4.0):
            with tempfile.TemporaryDirectory() as tmp:
                s = self.make_run(tmp, shift)
            self.assertAlmostEqual(s["asymmetry_deg"], shift, delta=1e-3)   # dump phase rounding
            self.assertAlmostEqual(s["swing_deg"], abs(shift), delta=0.05)   # dump sampling of the extremes

    def test_rigid_bed_estimate_against_the_torque_of_a_rigid_bed(self):
        # the stagnant synthetic bed moves rigidly with the container. The torque the
        # walls must give it about the pivot, summed disc by disc,
        #   tau(t) = sum m r (r theta'' + g sin(theta + phi)),
        # is projected numerically on sin(w t) and the frequency where that changes sign is
        # found by bisection -- independent of the Bessel formula and pendulum length the
        # diagnostics use
        with tempfile.TemporaryDirectory() as tmp:
            s = self.make_run(tmp, 0.0)
            rec = read_json(os.path.join(tmp, "sector.json"))
            fr = sd.read_dump(os.path.join(tmp, "dump.sector"))[0][1]
        r = np.hypot(fr["x"], fr["y"])
        phi = np.arctan2(fr["x"], -fr["y"])               # at t = 0 container = lab
        m = fr["mass"]
        th0 = math.radians(rec["bed"]["theta0_deg"])

        def fundamental(f):
            w, n = 2 * math.pi * f, 2000
            tt = np.arange(n) / n / f
            th, thdd = th0 * np.sin(w * tt), -th0 * w * w * np.sin(w * tt)
            tau = np.sum(m * r * r) * thdd + 9.81 * np.sin(th[:, None] + phi[None, :]) @ (m * r)
            return float(np.mean(tau * np.sin(w * tt)))
        lo, hi = 0.5, 10.0
        for _ in range(60):
            mid = 0.5 * (lo + hi)
            lo, hi = (mid, hi) if fundamental(mid) > 0 else (lo, mid)
        self.assertAlmostEqual(s["f_rigid_bed_hz"], 0.5 * (lo + hi), delta=1e-6)
        # the point-mass version (the mass centre's radius instead of the pendulum length)
        # would be off: L > r_cm for any spread-out bed
        self.assertGreater(s["pendulum_length_m"], s["r_mass_centre_m"])
        # any bed inside the unary container (R1 = 10, R2 = 30 mm, psi = 60 deg): at least the
        # bound; checked on random beds (positions and masses), a thin outer arc, and the two
        # outer corners that reach it
        rng = np.random.default_rng(7)
        bound = sd.rigid_bed_lower_bound(30.0, 0.030, 60.0)
        for _ in range(200):
            n = int(rng.integers(1, 50))
            rr = np.sqrt(rng.uniform(0.010 ** 2, 0.030 ** 2, n))
            pp = rng.uniform(-math.pi / 6, math.pi / 6, n)
            self.assertGreaterEqual(sd.rigid_bed_frequency(30.0, sd.pendulum_length(rr, pp, rng.uniform(0.1, 1, n))),
                                    bound - 1e-12)
        arc = np.linspace(-math.pi / 6, math.pi / 6, 2001)
        self.assertGreater(sd.rigid_bed_frequency(30.0, sd.pendulum_length(np.full_like(arc, 0.030), arc,
                                                                           np.ones_like(arc))), bound + 0.1)
        corners = sd.pendulum_length(np.array([0.030, 0.030]), np.array([-math.pi / 6, math.pi / 6]), np.ones(2))
        self.assertAlmostEqual(sd.rigid_bed_frequency(30.0, corners), bound, delta=1e-12)

    def test_fluctuation_of_a_rigidly_rocking_bed_is_its_rotation(self):
        # four equal discs at the corners of a square of side a about (0, -25 mm) turning
        # rigidly with the container at Omega: eq. 7.9's energy is Omega^2 R_g^2 / 2 with
        # R_g^2 = a^2 / 2, the part relative to the container is zero
        a, om = 4e-3, 7.0
        x = np.array([-a, a, a, -a]) / 2
        y = -0.025 + np.array([-a, -a, a, a]) / 2
        fr = {"mass": np.ones(4), "radius": np.full(4, 2e-4), "omegaz": np.full(4, om), "x": x, "y": y,
              "vx": -om * y, "vy": om * x}
        trans, _ = sd.fluctuation_energy(fr)
        rel, rg = sd.relative_fluctuation(fr, om)
        self.assertAlmostEqual(trans, om ** 2 * a ** 2 / 4, delta=1e-15)
        self.assertAlmostEqual(rg, a / math.sqrt(2), delta=1e-15)
        self.assertLess(rel, 1e-20)
        # relative velocities u in the container, mapped to the lab by container_frame_to_lab:
        # the relative energy is that of u about its mean, whatever theta and Omega are
        rng = np.random.default_rng(3)
        u = rng.normal(0, 0.01, (2, 4))
        box = dict(fr, vx=u[0], vy=u[1], omegaz=np.zeros(4))
        t = 0.07
        lab = sd.container_frame_to_lab(box, t, 30.0, 2.6)
        du = u - u.mean(axis=1, keepdims=True)
        rel, rg2 = sd.relative_fluctuation(lab, sd.container_rate(t, 30.0, 2.6))
        self.assertAlmostEqual(rel, 0.5 * float(np.mean(np.sum(du ** 2, axis=0))), delta=1e-15)
        self.assertAlmostEqual(rg2, a / math.sqrt(2), delta=1e-15)

    def test_particle_through_a_wall_is_an_error(self):
        with tempfile.TemporaryDirectory() as tmp:
            with self.assertRaisesRegex(sd.SectorRunError, "outside the container"):
                self.make_run(tmp, 0.0, tunnelled=True)


class CriticalFrequencySearch(unittest.TestCase):
    tier = "unit"      # no tool runs (tests/list_tests.py; traced)

    def test_bracket_and_zero(self):
        import fcrit
        pts = {f: {"asymmetry_deg": 2.0 - f} for f in (1.0, 1.5, 2.5, 3.0)}
        self.assertEqual(fcrit.bracket(pts), (1.5, 2.5))
        self.assertAlmostEqual(fcrit.zero_crossing(1.5, 0.5, 2.5, -0.5), 2.0)
        self.assertIsNone(fcrit.bracket({1.0: {"asymmetry_deg": 1.0}, 2.0: {"asymmetry_deg": 0.5}}))


if __name__ == "__main__":
    unittest.main()
