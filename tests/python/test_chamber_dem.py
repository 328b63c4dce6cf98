"""The reduced hybridizer DEM (dem/reduced_chamber.py, postprocess/chamber_zones.py):
equal-volume zones and the spherical-cap split against a direct volume count, the
scene's checks, one particle struck by a blade in the rotor frame against the same
particle in the lab frame with the rotor mesh turning, and the study runner
(postprocess/chamber_study.py)."""
import csv
import math
import re
import os
import tempfile
import unittest

import numpy as np

from common import ROOT, liggghts, one_particle_lab_path

import chamber_zones as cz
from drycoat import contacts
from drycoat import reduced_chamber as rc
from drycoat.params import ParamError
from drycoat.fileio import read_json, read_text

TIER = "integration"  # tests/list_tests.py: unit runs no Gmsh, OpenFOAM or LIGGGHTS


class Zones(unittest.TestCase):
    tier = "unit"      # no tool runs (tests/list_tests.py)

    def test_equal_volumes(self):
        r = cz.zone_radii(0.015, 0.075, 7)
        areas = [math.pi * (b * b - a * a) for a, b in zip(r, r[1:])]
        for a in areas:
            self.assertAlmostEqual(a / areas[0], 1.0, places=12)
        self.assertAlmostEqual(sum(areas), math.pi * (0.075 ** 2 - 0.015 ** 2), places=12)

    def test_cap_split_against_a_volume_count(self):
        # a sphere straddling the circle r_k (a cylinder of radius r_k about z): the share
        # inside, counted with random points in the sphere, against the cap formula (which
        # takes the circle as a plane: exact as r / r_k -> 0)
        rng = np.random.default_rng(5)
        rs, rk = 0.2e-3, 0.03
        pts = rng.uniform(-1, 1, (400000, 3))
        pts = pts[(pts ** 2).sum(axis=1) <= 1] * rs
        for a in (-0.15e-3, -0.05e-3, 0.0, 0.07e-3, 0.18e-3):
            r_c = rk + a
            inside = np.mean(np.hypot(pts[:, 0] + r_c, pts[:, 1]) < rk)
            self.assertAlmostEqual(float(cz.cap_fraction(np.array([a]), rs)[0]), inside, delta=0.004, msg=f"a={a}")
        self.assertAlmostEqual(float(cz.cap_fraction(np.array([-rs]), rs)[0]), 1.0, places=12)
        self.assertAlmostEqual(float(cz.cap_fraction(np.array([rs]), rs)[0]), 0.0, places=12)

    def test_a_straddling_particle_sums_to_one(self):
        radii = cz.zone_radii(0.015, 0.075, 7)
        rs = 0.2e-3
        r_c = np.array([radii[3] - 0.1e-3, radii[3], radii[3] + 0.19e-3, 0.5 * (radii[1] + radii[2]), 0.015 + rs])
        w = cz.zone_weights(r_c, np.full(len(r_c), rs), radii)
        for row in w:
            self.assertAlmostEqual(row.sum(), 1.0, places=12)
        self.assertAlmostEqual(w[1][2] + w[1][3], 1.0, places=12)      # on the boundary: half and half
        self.assertAlmostEqual(w[1][2], 0.5, places=12)
        self.assertAlmostEqual(w[3][1], 1.0, places=12)                # inside one zone


class KineticPressure(unittest.TestCase):
    tier = "unit"      # no tool runs (tests/list_tests.py)

    def test_the_same_in_the_lab_and_the_rotor_frame_and_blind_to_the_swirl(self):
        # particles swirling with a radial profile plus random agitation of known variance
        rng = np.random.default_rng(3)
        n, s = 20000, 0.7
        r_c = np.sqrt(rng.uniform(0.030 ** 2, 0.036 ** 2, n))
        a = rng.uniform(0, 2 * np.pi, n)
        x, y = r_c * np.cos(a), r_c * np.sin(a)
        vr, vt, vz = rng.normal(0, s, n), 15 + 300 * r_c + rng.normal(0, s, n), rng.normal(0, s, n)
        v = np.column_stack([vr * np.cos(a) - vt * np.sin(a), vr * np.sin(a) + vt * np.cos(a), vz])
        m = np.full(n, 1e-9)
        p_lab = cz.kinetic_pressure(x, y, v, m, 1e-6)
        W = 523.6
        v_rot = v - np.column_stack([-W * y, W * x, np.zeros(n)])
        self.assertAlmostEqual(cz.kinetic_pressure(x, y, v_rot, m, 1e-6) / p_lab, 1.0, places=9)
        # = n m (3 s^2) / (3 V): the agitation only, not the swirl
        self.assertAlmostEqual(p_lab / (n * 1e-9 * s * s / 1e-6), 1.0, delta=0.03)


class Checks(unittest.TestCase):
    def params(self, *pairs):
        p = rc.PARAMS.parse([x for x in pairs if x.split("=")[0] in rc.PARAMS])
        c = contacts.PARAMS.parse([x for x in pairs if x.split("=")[0] not in rc.PARAMS])
        return dict(p, **c)

    def test_heavy_particles_at_the_thesis_stiffness_are_refused(self):
        with self.assertRaises(ParamError) as cm:
            rc.check(self.params("particles=heavy"))
        self.assertIn("pass through", str(cm.exception))
        self.assertIn("kn >= ", str(cm.exception))
        rc.check(self.params("particles=heavy", "kn=20000"))     # exact walls (the default)
        rc.check(self.params("particles=heavy", "kn=20400", "walls=mesh"))     # the rebound needs 20375

    def test_rebound_impact_against_the_formula(self):
        # Walton-Braun loading: delta_max = v sqrt(m / k1) at v = (1 + e) W r_tip
        p = self.params("rpm=8000")
        c = contacts.PARAMS.parse([])
        v, ratio, kn_min = rc.rebound_impact(p, c)
        d, rho = rc.PARTICLE_SETS["light"]
        m = rho * math.pi * d ** 3 / 6
        v_tip = 8000 * 2 * math.pi / 60 * (0.075 - 0.003)
        self.assertAlmostEqual(v, 1.85 * v_tip, places=9)
        self.assertAlmostEqual(ratio, v * math.sqrt(m / 2000.0) / d, places=9)
        self.assertAlmostEqual(kn_min, m * (v / (0.5 * d)) ** 2, delta=1e-6 * kn_min)
        self.assertGreater(ratio, 0.5)

    def test_a_rebound_through_a_mesh_casing_is_refused_and_exact_walls_hold_it(self):
        # measured: 500 light particles at 8000 rpm with the thesis' kn = 2000 N/m lose one
        # through the mesh casing at ~1.1 ms (its radial speed 72 m/s, above the casing's
        # 62.8). The check refuses that with mesh walls, naming the kn (the rebound off a
        # blade tip at (1 + e) x its speed) and walls=analytic; LIGGGHTS run on the refused
        # input does lose the particle, and says so in the words of the stage; the same scene
        # with exact walls (walls=analytic, accepted) loses none
        import random
        import subprocess
        args = ["n=500", "rpm=8000", "t_end=0.0013", "dumps=4"]
        with self.assertRaises(ParamError) as cm:
            rc.check(self.params(*args, "walls=mesh"))
        self.assertIn("kn >= 4890 N/m", str(cm.exception))
        self.assertIn("walls=analytic", str(cm.exception))
        rc.check(self.params(*args, "walls=analytic"))
        p = rc.PARAMS.parse(args + ["walls=mesh"])
        c = contacts.PARAMS.parse([])
        with tempfile.TemporaryDirectory() as tmp:
            dt = rc.time_step(p, c)
            nsteps = int(round(p["t_end"] / dt))
            rc.write_walls(tmp, p)
            pts, v = rc.start_state(p, random.Random(p["seed"]))
            rc.write_data(os.path.join(tmp, "initial.data"), p, pts, v)
            with open(os.path.join(tmp, "in.chamber"), "w") as f:
                f.write(rc.input_script(p, c, dt, nsteps, nsteps // 4))
            r = liggghts(os.path.join(tmp, "in.chamber"), {}, cwd=tmp, check=False)
        self.assertNotEqual(r.returncode, 0)
        self.assertIn("Lost atoms", r.stdout)
        msg = contacts.lost_particle_message(r.stdout, rc.rebound_impact(p, c)[2], c["kn"])
        self.assertIn("passed through a wall", msg)
        self.assertIn("kn >= 4890 N/m", msg)
        with tempfile.TemporaryDirectory() as tmp:
            r = subprocess.run(["/usr/bin/python3", os.path.join(ROOT, "dem/reduced_chamber.py"), "--out", tmp]
                               + args + ["walls=analytic"], capture_output=True, text=True, timeout=600)
            self.assertEqual(r.returncode, 0, r.stdout + r.stderr)
            self.assertIn("warning: a particle thrown off a blade tip", r.stdout)
            self.assertEqual(read_json(os.path.join(tmp, "chamber.json"))["exit_code"], 0)

    def test_lost_particle_message_does_not_suggest_the_kn_in_use(self):
        log = "ERROR: Lost atoms: original 999 current 999"
        self.assertIn("kn >= 4890 N/m", contacts.lost_particle_message(log, 4890.0, 2000.0))
        m = contacts.lost_particle_message(log, 177356.0, 2e5)
        self.assertIn("although kn=200000", m)
        self.assertNotIn("kn >= ", m)
        self.assertEqual(contacts.lost_particle_message("all fine", 1.0, 2.0), "")

    def test_kn_rule_tunnel_against_the_formula(self):
        # original-size: 1 mm, 2500 kg/m3 against a wall (m* = m), speed_bound 3; Walton-Braun loading spring:
        # a head-on impact at v overlaps v sqrt(m / kn), d/2 at kn = m (v / (d/2))^2
        import chamber
        m = 2500 * math.pi / 6 * 1e-9
        for tip, kn_given in ((99.48, 2e5), (49.74, 2e5), (99.48, 1e5), (49.74, 1e5)):
            p = chamber.parse_params(["d_p=1e-3", f"kn={kn_given}", "kn_rule=tunnel"])
            need = m * (3.0 * tip / 5e-4) ** 2          # 4.66e5 at 10000 rpm, 1.17e5 at 5000
            was = chamber.apply_kn_rule(p, tip)
            if need > kn_given:
                self.assertEqual(was, kn_given)
                self.assertGreaterEqual(p["kn"], need)
                self.assertLess(p["kn"], need * 1.1)                     # rounded up to 2 digits
                self.assertEqual(p["kn"], float(f"{p['kn']:.2g}"))
            else:
                self.assertIsNone(was)
                self.assertEqual(p["kn"], kn_given)
        p = chamber.parse_params(["d_p=1e-3", "kn=2e5"])                  # kn_rule=given: kept
        self.assertIsNone(chamber.apply_kn_rule(p, 99.48))
        p = chamber.parse_params(["d_p=1e-3", "kn=2e5", "kn_rule=tunnel"])
        chamber.apply_kn_rule(p, 99.48)
        self.assertEqual(p["kn"], 4.7e5)                                   # 4.66e5 rounded up

    def test_fastest_particle_from_the_fix_summary(self):
        # the line fix speed/max prints (tests/python/test_events_fixes.SpeedMax), read back with
        # the head-on overlap at that speed: v sqrt(m / kn) for Walton-Braun
        log = ("fix speed/max fast: fastest particle 794 at 198.2 m/s, step 143712; 37 particle-steps faster than "
               "195.4 m/s (the first at step 143690)\n")
        c = contacts.PARAMS.parse(["kn=2e5"])
        d, rho = 1e-3, 2500.0
        wall = contacts.contact_pairs(c, [(d, rho)])[1]
        f = contacts.fastest_particle(log, c, wall, d, 99.48)
        m = rho * math.pi / 6 * d ** 3
        self.assertEqual((f["id"], f["step"], f["above_tunnelling"], f["first_above_step"]), (794, 143712, 37, 143690))
        self.assertAlmostEqual(f["head_on_overlap_d"], 198.2 * math.sqrt(m / 2e5) / d, places=12)
        self.assertAlmostEqual(f["kn_for_d_half"], m * (198.2 / 5e-4) ** 2, delta=1e-6 * f["kn_for_d_half"])
        self.assertAlmostEqual(f["over_tip_speed"], 198.2 / 99.48, places=12)
        self.assertIn("for 37 particle-steps", contacts.fastest_warning(f))
        self.assertIsNone(contacts.fastest_particle("ERROR: Lost atoms"))
        self.assertEqual(contacts.fastest_warning(dict(f, above_tunnelling=0)), "")

    def test_rotor_mesh_covers_the_rotor_outline(self):
        # rotor.stl leaves out the facets hidden inside the other cylinders: every point of
        # the rotor's outline (a point of a cylinder's circle outside all the other circles)
        # must still lie on a facet of that cylinder, i.e. that facet's chord is in the file
        import meshio
        p = self.params()
        with tempfile.TemporaryDirectory() as tmp:
            rc.write_walls(tmp, p)
            m = meshio.read(os.path.join(tmp, "rotor.stl"))
        edges = {tuple(sorted((tuple(np.round(m.points[a][:2], 9)), tuple(np.round(m.points[b][:2], 9)))))
                 for tri in m.cells[0].data for a, b in ((tri[0], tri[1]), (tri[1], tri[2]), (tri[0], tri[2]))}
        circles = [(0.0, 0.0, p["inner_radius"], 64)] + [(x, y, rc.cylinder_radius(p), 48) for x, y in
                                                         rc.blade_cylinders(p)]
        exposed = 0
        for k, (cx, cy, r, n) in enumerate(circles):
            for j in range(20 * n):
                a = 2 * math.pi * (j + 0.5) / (20 * n)
                x, y = cx + r * math.cos(a), cy + r * math.sin(a)
                if any(math.hypot(x - ox, y - oy) <= orr for i, (ox, oy, orr, _) in enumerate(circles) if i != k):
                    continue
                exposed += 1
                s = int(a / (2 * math.pi / n))
                ends = [tuple(np.round((cx + r * math.cos(2 * math.pi * q / n), cy + r * math.sin(2 * math.pi * q / n)),
                                       9)) for q in (s, s + 1)]
                self.assertTrue(tuple(sorted(ends)) in edges, f"cylinder {k}: no facet at {math.degrees(a):.2f} deg")
        self.assertGreater(exposed, 0)
        self.assertLess(len(m.cells[0].data), 2 * (64 + 18 * 48))      # some facets were left out

    def test_blade_cylinders_overlap_by_a_third(self):
        p = self.params()
        cyl = rc.blade_cylinders(p)
        r = rc.cylinder_radius(p)
        d01 = math.dist(cyl[0], cyl[1])
        self.assertAlmostEqual(d01, 4 * r / 3, places=12)
        self.assertAlmostEqual(math.hypot(*cyl[0]) - r, p["inner_radius"], places=12)
        self.assertAlmostEqual(math.hypot(*cyl[2]) + r, p["outer_radius"] - p["blade_tip_gap"], places=12)


class FrameAgainstLab(unittest.TestCase):
    def struck(self, frame, tmp):
        """One light particle at rest in the lab at 20 deg in front of blade 0 (which turns
        towards it); 0.5 ms: the blade strikes it. Returns lab positions at the dumps."""
        pairs = ["particles=light", "n=1", "t_end=0.0005", f"frame={frame}", "dumps=50", "rpm=5000"]
        p = rc.PARAMS.parse(pairs)
        c = contacts.PARAMS.parse([])
        a = math.radians(20)
        start = (0.05 * math.cos(a), 0.05 * math.sin(a), 0.002)
        return one_particle_lab_path(p, c, os.path.join(tmp, frame), start)[0]

    def test_one_particle_struck_by_a_blade(self):
        with tempfile.TemporaryDirectory() as tmp:
            lab = self.struck("lab", tmp)
            rot = self.struck("rotor", tmp)
        moved = math.dist(lab[0][1:], lab[-1][1:])
        worst = max(math.dist(a[1:], b[1:]) for a, b in zip(lab, rot))
        print(f"\nparticle struck by a blade: moved {moved * 1e3:.2f} mm in the lab; rotor frame mapped to the lab "
              f"differs by at most {worst * 1e6:.1f} um")
        self.assertGreater(moved, 2e-3)                  # the blade did strike it (it was at rest)
        self.assertLess(worst, 0.02 * moved)


class FrameAgainstLabExactWalls(unittest.TestCase):
    """The same particle with walls=analytic in both frames (fix wall/analytic: in the lab the
    rotor's exact cylinders turn rigidly, in the rotor frame they stand and the casing's
    surface turns at -W): one geometry, so the two paths differ only by the frames'
    integration. Measured: 0.52 um after 0.5 ms (one blade strike, a 9.9 mm path); 51 um
    after 3 ms (10 wall contacts, the casing among them, a 92 mm path)."""

    def paths(self, t_end, tmp, dumps=300):
        out = {}
        for frame in ("lab", "rotor"):
            p = rc.PARAMS.parse(["particles=light", "n=1", f"t_end={t_end}", f"frame={frame}", f"dumps={dumps}",
                                 "rpm=5000", "walls=analytic"])
            a = math.radians(20)
            start = (0.05 * math.cos(a), 0.05 * math.sin(a), 0.002)
            path, log = one_particle_lab_path(p, contacts.PARAMS.parse([]), os.path.join(tmp, frame), start)
            events = int(re.search(r"particle-wall: (\d+) events", log).group(1))
            out[frame] = (path, events)
        return out

    def test_struck_by_a_blade(self):
        with tempfile.TemporaryDirectory() as tmp:
            r = self.paths(0.0005, tmp)
        (lab, e_lab), (rot, e_rot) = r["lab"], r["rotor"]
        moved = math.dist(lab[0][1:], lab[-1][1:])
        worst = max(math.dist(a[1:], b[1:]) for a, b in zip(lab, rot))
        print(f"\nexact walls, struck by a blade: moved {moved * 1e3:.2f} mm; frames differ by {worst * 1e6:.3f} um")
        self.assertGreater(moved, 2e-3)
        self.assertEqual((e_lab, e_rot), (1, 1))
        self.assertLess(worst, 1e-6)

    def test_to_the_casing_and_back(self):
        with tempfile.TemporaryDirectory() as tmp:
            r = self.paths(0.003, tmp, dumps=6000)      # every 20 steps: the casing contact is seen
        (lab, e_lab), (rot, e_rot) = r["lab"], r["rotor"]
        moved = sum(math.dist(a[1:], b[1:]) for a, b in zip(lab, lab[1:]))
        worst = max(math.dist(a[1:], b[1:]) for a, b in zip(lab, rot))
        reach = max(math.hypot(x, y) for _, x, y in lab)
        print(f"\nexact walls, 3 ms: {e_lab} / {e_rot} wall events (lab / rotor frame), path {moved * 1e3:.1f} mm, "
              f"out to r = {reach * 1e3:.3f} mm; frames differ by {worst * 1e6:.1f} um")
        self.assertGreater(reach, 0.075 - 75e-6 / 2)     # it did touch the casing (centre within r of it)
        self.assertGreaterEqual(e_lab, 5)
        self.assertEqual(e_lab, e_rot)
        self.assertLess(worst, 0.002 * moved)


class ContactSampling(unittest.TestCase):
    """The chamber's contact sampling (reduced_chamber.contact_sampling, the same compute and
    dump lines) and its statistics (chamber_zones.contact_statistics) on a static answer:
    two 1 mm spheres stacked on a mesh floor under gravity, damped to rest. The pair
    carries m g, the floor 2 m g, no tangential force; the pair's virial is m g (d - delta), its
    stored-energy term kn delta^2 = (m g)^2 / kn."""

    def test_stacked_spheres_on_a_floor(self):
        d, rho, kn = 1e-3, 2500.0, 2000.0
        m = rho * math.pi * d ** 3 / 6
        nsteps, dt = 40000, 2e-6
        p = dict(rc.DEFAULTS, contact_samples=20, frame="lab", walls="mesh")   # wall/gran/local on a mesh floor
        lines = rc.contact_sampling(p, nsteps)
        self.assertEqual(len(lines), 4)                   # pairs and walls, a compute and a dump each
        with tempfile.TemporaryDirectory() as tmp:
            with open(os.path.join(tmp, "floor.stl"), "w") as f:   # 20 mm square in z = 0, normal +z
                f.write("solid floor\n")
                for tri in (((-0.01, -0.01), (0.01, -0.01), (0.01, 0.01)), ((-0.01, -0.01), (0.01, 0.01),
                                                                             (-0.01, 0.01))):
                    f.write("facet normal 0 0 1\nouter loop\n" + "".join(f"vertex {x} {y} 0\n" for x, y in tri)
                            + "endloop\nendfacet\n")
                f.write("endsolid floor\n")
            script = "\n".join([
                "atom_style granular", "atom_modify map array sort 0 0", "boundary f f f", "newton off",
                "communicate single vel yes", "units si",
                "region box block -0.01 0.01 -0.01 0.01 -0.005 0.01 units box", "create_box 1 box",
                "neighbor 0.0002 bin", "neigh_modify delay 0",
                f"fix m_kn all property/global kn peratomtypepair 1 {kn}",
                f"fix m_kt all property/global kt peratomtypepair 1 {kn}",
                "fix m_gn all property/global gamman_abs peratomtypepair 1 0.02",
                "fix m_gt all property/global gammat_abs peratomtypepair 1 0",
                "fix m_mu all property/global coefficientFriction peratomtypepair 1 0.5",
                "pair_style gran model hooke/stiffness tangential history absolute_damping on tangential_damping off",
                "pair_coeff * *", f"timestep {dt}",
                f"create_atoms 1 single 0 0 {0.5 * d} units box", f"create_atoms 1 single 0 0 {1.5 * d} units box",
                f"set atom * diameter {d} density {rho}",
                "fix floor all mesh/surface file floor.stl type 1",
                "fix w_mesh all wall/gran model hooke/stiffness tangential history mesh n_meshes 1 meshes floor "
                "store_force yes absolute_damping on tangential_damping off",
                "fix grav all gravity 9.81 vector 0 0 -1", "fix integr all nve/sphere"] + lines
                + [f"run {nsteps}"]) + "\n"
            with open(os.path.join(tmp, "in.stack"), "w") as f:
                f.write(script)
            liggghts(os.path.join(tmp, "in.stack"), {}, cwd=tmp)
            radii = cz.zone_radii(0.0, 0.01, 1)
            stats, zones = cz.contact_statistics(tmp, d, radii, [1.0],
                                                 contact_law={"contact_model": "spring-dashpot", "kn": kn})
            # the last samples only: the stack has come to rest by then
            last = {}
            for kind in ("pp", "pw"):
                fr = cz.read_dump(os.path.join(tmp, f"dump.contacts_{kind}"))[-1][1]
                last[kind] = (np.linalg.norm([fr[f"c_c{kind}[{k}]"] for k in (10, 11, 12)], axis=0),
                              np.linalg.norm([fr[f"c_c{kind}[{k}]"] for k in (13, 14, 15)], axis=0),
                              fr[f"c_c{kind}[16]"])
        g = 9.81
        fn_pp, ft_pp, delta_pp = last["pp"]
        fn_pw, ft_pw, _ = last["pw"]
        self.assertEqual(len(fn_pp), 1)
        self.assertEqual(len(fn_pw), 1)
        self.assertAlmostEqual(fn_pp[0], m * g, delta=1e-3 * m * g)
        self.assertAlmostEqual(fn_pw[0], 2 * m * g, delta=1e-3 * m * g)
        self.assertLess(ft_pp[0] + ft_pw[0], 1e-6 * m * g)
        self.assertAlmostEqual(delta_pp[0], m * g / kn, delta=1e-3 * m * g / kn)     # static spring: m g / kn
        # over all samples (the first while the stack settles): the pw mean near 2 m g
        self.assertEqual(stats["pp_sampling_steps"], 21)
        self.assertAlmostEqual(stats["mean_normal_force_pw_N"], 2 * m * g, delta=0.1 * m * g)
        # contact pressure of the one zone (volume 1 m^3): <F_n (d - delta)> / 3 over the samples
        self.assertAlmostEqual(zones[0]["contact_pressure"] * 3 * stats["pp_sampling_steps"]
                               / stats["pp_contact_samples"],
                               stats["mean_normal_force_pp_N"] * d, delta=1e-3 * m * g * d)
        # stored contact energy density of the zone: the pair's F (delta - delta_0) = kn delta^2 at
        # rest is (m g)^2 / kn per sample with the contact (the settling samples within 5 %)
        per_contact = zones[0]["stored_energy_density"] * stats["pp_sampling_steps"] / stats["pp_contact_samples"]
        self.assertAlmostEqual(per_contact, (m * g) ** 2 / kn, delta=0.05 * (m * g) ** 2 / kn)
        # per time window (10 over the 21 samples): the stack at rest in the last ones, exactly
        # (m g)^2 / kn and the virial m g (d - delta) per sample (volume 1 m^3, one contact)
        last = [w for w in stats["contact_windows"] if w["window"] == 10]
        self.assertEqual(len(last), 1)
        self.assertAlmostEqual(last[0]["stored_energy_density"], (m * g) ** 2 / kn, delta=1e-3 * (m * g) ** 2 / kn)
        self.assertAlmostEqual(last[0]["contact_pressure"] * 3, m * g * (d - m * g / kn), delta=1e-3 * m * g * d)
        self.assertEqual(sum(w["samples"] for w in stats["contact_windows"]), stats["pp_sampling_steps"])


class CoatingTime(unittest.TestCase):
    tier = "unit"      # no tool runs (tests/list_tests.py)

    def test_crossing_and_extrapolation(self):
        # area growing as A(t) = c t: the target N 4 pi r^2 is reached at N 4 pi r^2 / c,
        # interpolated between dumps, or extrapolated at the mean rate when the run ends first
        n, r, c = 500, 37.5e-6, 4e-5
        target = n * 4 * math.pi * r * r
        rows = [{"t": t, "contact_area": c * t} for t in np.linspace(0, 0.5, 11)]
        out = cz.coating_time(rows, n, r, 0.5)
        self.assertAlmostEqual(out["coating_time_s"], target / c, places=12)
        self.assertFalse(out["coating_time_extrapolated"])
        short = [x for x in rows if x["t"] <= 0.1]
        out = cz.coating_time(short, n, r, 0.1)
        self.assertTrue(out["coating_time_extrapolated"])
        self.assertAlmostEqual(out["coating_time_s"], target / c, places=12)
        self.assertEqual(cz.coating_time([{"t": 0.0, "contact_area": None}], n, r, 0.1), {})


class TimeStepStudy(unittest.TestCase):
    def test_steps_stiffness_and_the_refused_extreme(self):
        # thesis eq. 3.1: dt = pi e sqrt(m / 2 kn) / n -- 8x between 10 and 80 steps per
        # collision, 1/sqrt(10) for 10x the stiffness; 15000 rpm at the thesis' kn is refused
        # before it runs, naming the kn that would do, and runs at 10x the stiffness
        import chamber_dt_study as cdt
        with tempfile.TemporaryDirectory() as tmp:
            self.assertEqual(cdt.main(["--out", tmp, "n=20", "t_end=0.0001", "jobs=1", "contact_samples=10"]), 0)
            rows = {r["case"]: r for r in csv.DictReader(read_text(os.path.join(tmp, "dt_study.csv")).splitlines())}
        dt = {k: float(r["dt_s"]) for k, r in rows.items() if r["status"] == "ok"}
        self.assertAlmostEqual(dt["spc10"] / dt["spc80"], 8.0, places=9)
        self.assertAlmostEqual(dt["spc40"] / dt["stiff10x"], math.sqrt(10), places=9)
        self.assertAlmostEqual(dt["spc40"] / dt["stiff100x"], 10.0, places=9)
        self.assertTrue(rows["rpm15000"]["status"].startswith("refused: kn=2000"), rows["rpm15000"]["status"])
        self.assertIn("kn >= 5451 N/m", rows["rpm15000"]["status"])
        self.assertEqual(rows["rpm15000-stiff10x"]["status"], "ok")


class ChamberStudy(unittest.TestCase):
    """postprocess/chamber_study.py: the doubling factor against a power law, bad lists
    refused before any run, and a small study that runs, whose table matches each run's
    own per-particle counts, and that is reused when run again."""

    def test_doubling_factor_of_a_power_law(self):
        import chamber_study as cs
        for a in (0.0, 0.25, 1.0):
            for lo, hi in ((5000.0, 8000.0), (5000.0, 10000.0), (6000.0, 8000.0)):
                self.assertAlmostEqual(cs.doubling_factor(3.0 * lo ** a, 3.0 * hi ** a, lo, hi), 2 ** a, places=12)

    def test_bad_lists_are_refused_naming_the_parameter(self):
        import chamber_study as cs
        for bad, word in ((["n=100"], "give loadings"), (["loadings=500.5"], "whole number"),
                          (["loadings=0"], "loadings="), (["rpms=5000,30000"], "rpms="),
                          (["rpms=5000,10000"], "kn >= 2423"),
                          (["rpms=5000,10000", "kn=5000", "walls=mesh"], "kn >= 7641")):
            with self.assertRaisesRegex(ParamError, word):
                cs.parse(bad)

    def test_small_study(self):
        import chamber_study as cs
        from drycoat import liggghts_dump
        with tempfile.TemporaryDirectory() as tmp:
            args = ["--out", tmp, "loadings=20,40", "rpms=5000,8000", "t_end=0.0004", "jobs=1", "dumps=5"]
            self.assertEqual(cs.main(args), 0)
            study = read_json(os.path.join(tmp, "study.json"))
            self.assertEqual(sorted((r["n"], r["rpm"]) for r in study["rows"]),
                             [(20, 5000.0), (20, 8000.0), (40, 5000.0), (40, 8000.0)])
            for r in study["rows"]:
                run = os.path.join(tmp, cs.run_name(r["n"], r["rpm"]))
                last = liggghts_dump.read_dump(os.path.join(run, "dump.chamber"))[-1][1]
                # the table's rate (from the fix's run summary) against the per-particle
                # counts of the last dump (the fix's per-atom array)
                self.assertAlmostEqual(r["pw_events_per_particle_per_s"] * r["n"] * r["t_end"],
                                       float(last["f_events[2]"].sum()), places=6)
                self.assertGreater(last["f_events[2]"].sum(), 0)
            self.assertTrue(os.path.exists(os.path.join(tmp, "study.png")))
            self.assertIn("| T2: total event rate per rpm doubling, 20 particles",
                          read_text(os.path.join(tmp, "study.md")))
            dump = os.path.join(tmp, cs.run_name(20, 5000.0), "dump.chamber")
            before = os.stat(dump).st_mtime_ns
            self.assertEqual(cs.main(args), 0)                   # reused: nothing run again
            self.assertEqual(os.stat(dump).st_mtime_ns, before)


if __name__ == "__main__":
    unittest.main()
