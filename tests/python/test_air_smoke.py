"""Coarse smoke run of the air-field case (a few minutes on 2 cores): it must converge,
the air must circulate through the pipe the right way (out of the tangential port,
back into the front-cover centre) and swirl with the rotor, the blade-region speed must be
of the order of the tip speed, the walls' nodes must carry the walls' velocities, the
DEM rotor must turn the way the MRF zone does, the drag fix must take the air's density
and viscosity from the case, and the pitot report must be written."""
import math
import os
import subprocess
import tempfile
import unittest

from common import ROOT
from drycoat.fileio import read_json, read_text, write_text_atomic

TIER = "integration"  # tests/list_tests.py: unit runs no Gmsh, OpenFOAM or LIGGGHTS
SERIAL = True  # a CFD case on both cores

PY = "/usr/bin/python3"


def read_last_frame(path):
    """Last frame of a LIGGGHTS custom dump (id x y z vx vy vz) -> {id: (x..vz)}."""
    frames, cur, mode = [], None, None
    for line in read_text(path).splitlines():
        if line.startswith("ITEM: ATOMS"):
            cur = {}
            frames.append(cur)
            mode = "atoms"
        elif line.startswith("ITEM:"):
            mode = None
        elif mode == "atoms" and line.strip():
            v = line.split()
            cur[int(v[0])] = tuple(map(float, v[1:7]))
    return frames[-1]


class AirSmoke(unittest.TestCase):
    @classmethod
    def setUpClass(cls):
        cls.tmp = tempfile.mkdtemp(prefix="drycoat-air-")
        mesh, case = os.path.join(cls.tmp, "mesh"), os.path.join(cls.tmp, "cfd")
        cls.mesh = mesh
        subprocess.run([PY, os.path.join(ROOT, "meshes/hybridizer.py"), "--out", mesh, "mesh=coarse"], check=True,
                       capture_output=True)
        cls.rc = subprocess.run([PY, os.path.join(ROOT, "openfoam-cases/airflow.py"), "--mesh", mesh, "--case", case,
                                 "rpm=5000", "nprocs=2"], capture_output=True, text=True)
        cls.case = case
        cls.conv = read_json(os.path.join(case, "convergence.json"))

    def test_converged(self):
        self.assertEqual(self.rc.returncode, 0, self.rc.stdout[-2000:] + self.rc.stderr[-2000:])
        self.assertEqual(self.conv["status"], "converged")

    def test_circulates_forward_and_blade_speed_near_tip_speed(self):
        import pitot
        res = pitot.evaluate(self.case)
        self.assertTrue(res["circulates_forward"], res["pipe_axial_velocity"])
        self.assertGreater(res["pipe_axial_velocity"], 1.0)
        tip = 2 * math.pi * 5000 / 60 * 0.095
        blade = [r for r in res["rows"] if "blade region" in r["location"]][0]["computed"]
        self.assertGreater(blade, 0.4 * tip)
        self.assertLess(blade, 1.2 * tip)

    def test_air_swirls_with_the_rotor(self):
        # omega > 0 in MRFProperties is a rotation about +z: the air between the blades
        # must swirl that way (tangential velocity > 0 at every blade-region probe)
        from drycoat import airflow
        import pitot
        air = airflow.case_air(self.case)
        self.assertAlmostEqual(air["rpm"], 5000.0, places=6)
        names = self.conv["probe_names"]
        U = dict(zip(names, pitot.read_probe_vectors(self.case)))
        probes = read_json(os.path.join(self.mesh, "geometry.json"))["regions"]["probes"]
        for n in names:
            if n.startswith("blade_region"):
                x, y, _ = probes[n]
                ut = (x * U[n][1] - y * U[n][0]) / math.hypot(x, y)
                self.assertGreater(ut, 0.3 * air["omega"] * math.hypot(x, y), n)

    def test_dem_rotor_turns_the_way_the_mrf_zone_does(self):
        # the DEM rotor takes its speed and sense from the case's MRFProperties: after
        # 2000 steps of 2e-7 s the rotor STL (dumped by LIGGGHTS) has turned by omega t,
        # with omega's sign; a copy of the case with omega reversed turns it back
        import shutil
        import meshio
        import numpy as np
        from drycoat import airflow
        reverse = os.path.join(self.tmp, "reversed")
        os.makedirs(os.path.join(reverse, "constant"))
        for fn in ("transportProperties", "MRFProperties"):
            shutil.copy(os.path.join(self.case, "constant", fn), os.path.join(reverse, "constant", fn))
        mrf = os.path.join(reverse, "constant", "MRFProperties")
        txt = read_text(mrf)
        w = airflow.read_foam_entry(mrf, "omega")
        write_text_atomic(mrf, txt.replace(f"omega       {w}", f"omega       -{w}"))
        turned = {}
        for label, case in (("as solved", self.case), ("reversed", reverse)):
            saved, self.case = self.case, case
            try:
                _, _, out = self.dem(1, 2000, drag=0, n=5, dt=2e-7,
                                     extra="dump rot all mesh/stl 2000 rotor_*.stl rotor\n")
            finally:
                self.case = saved
            # the rotor's angle from its n-fold pattern (independent of the vertex order):
            # phase of sum over the blade-tip vertices of exp(i n phi), divided by n
            n = read_json(os.path.join(self.mesh, "geometry.json"))["params"]["n_blades"]

            def phase(path):
                q = meshio.read(path).points
                r = np.hypot(q[:, 0], q[:, 1])
                tip = q[r > 0.8 * r.max()]
                return np.angle(np.exp(1j * n * np.arctan2(tip[:, 1], tip[:, 0])).sum()) / n
            sector = 2 * math.pi / n
            d = phase(os.path.join(out, "rotor_2000.stl")) - phase(os.path.join(self.mesh, "rotor.stl"))
            turned[label] = (d + sector / 2) % sector - sector / 2
            expect = airflow.case_air(case)["omega"] * 2000 * 2e-7
            self.assertAlmostEqual(turned[label] / expect, 1.0, delta=0.01, msg=label)
        self.assertGreater(turned["as solved"], 0)
        self.assertLess(turned["reversed"], 0)

    def test_wall_nodes_carry_the_wall_velocity(self):
        # rotor nodes: omega x r (absolute frame; the MRF zone's moving wall), stationary
        # walls: 0 -- what a particle touching a wall samples
        from common import BUILD
        r = subprocess.run([os.path.join(BUILD, "tests", "wall_values_check"), self.case, self.mesh],
                           capture_output=True, text=True)
        self.assertEqual(r.returncode, 0, r.stderr)
        vals = {ln.split()[0]: [float(v) for v in ln.split()[1:]] for ln in r.stdout.splitlines()}
        print("\nwall nodes (matched, mean |U - U_wall|, mean |U_wall|):", vals)
        n, dev, ref = vals["rotor"]
        self.assertGreater(n, 1000)
        self.assertLess(dev, 0.02 * ref)          # node values are face-value averages: O(h omega)
        self.assertEqual(vals["chamber"][1], 0.0)

    def test_outputs_for_paraview_and_report(self):
        self.assertTrue(os.path.exists(os.path.join(self.case, "case.foam")))
        self.assertTrue(os.path.isdir(os.path.join(self.case, "VTK")))
        out = os.path.join(self.tmp, "report")
        r = subprocess.run([PY, os.path.join(ROOT, "postprocess/pitot.py"), "--out", out, self.case],
                           capture_output=True, text=True)
        self.assertEqual(r.returncode, 0, r.stdout + r.stderr)
        self.assertIn("reference bands met", r.stdout)
        for f in ("pitot.csv", "pitot.png"):
            self.assertTrue(os.path.getsize(os.path.join(out, f)) > 0)
        lines = os.listdir(os.path.join(self.case, "postProcessing", "radialLines"))
        self.assertTrue(lines)

    def dem(self, nprocs, nsteps, drag=1, n=200, dt=9e-8, start="front_gap", extra=""):
        """The chamber scene's own input (dem/chamber.py) on this case; returns the last
        frame of the dump and LIGGGHTS' output."""
        from common import liggghts
        from drycoat import airflow
        import chamber
        out = tempfile.mkdtemp(dir=self.tmp)
        geo = read_json(os.path.join(self.mesh, "geometry.json"))
        p = chamber.parse_params([f"n={n}", f"dt={dt}", f"drag={drag}", f"start={start}"])
        path = chamber.prepare(out, p, geo, airflow.case_air(self.case), self.mesh, self.case, nsteps, nsteps)
        script = read_text(path)
        write_text_atomic(path, script.replace("run             ", extra + "run             "))
        r = liggghts(path, {}, nprocs=nprocs, cwd=out)
        return read_last_frame(os.path.join(out, "dump.chamber")), r.stdout, out

    def test_particles_pick_up_the_swirl(self):
        # light particles (75 um, 2500 kg/m3, tau ~ 10 ms) released at rest in the gap in
        # front of the blades: after 2 ms with the drag they swirl with the air (in the
        # rotor's sense, +z); without it they do not
        frame, out, _ = self.dem(1, 22222)          # 2 ms at 9e-8 s (the contacts' guard: <= 9.9e-8)
        still, _, _ = self.dem(1, 22222, drag=0)
        self.assertEqual(len(frame), 200, "particles lost")

        def swirl(fr):
            vt = [(x * vy - y * vx) / math.hypot(x, y) for x, y, z, vx, vy, vz in fr.values()]
            return sum(vt) / len(vt), sum(v > 0 for v in vt) / len(vt)
        mean_vt, share = swirl(frame)
        print(f"\nmean swirl after 2 ms: {mean_vt:.3f} m/s with drag ({100 * share:.0f} % positive), "
              f"{swirl(still)[0]:.2e} m/s without")
        self.assertGreater(mean_vt, 0.5)
        self.assertGreater(share, 0.8)
        self.assertLess(abs(swirl(still)[0]), 0.05 * mean_vt)
        self.assertIn("fix air/drag: OpenFOAM field", out)
        self.assertIn("0 outside the field", out)
        # the air stage owns rho and mu: the fix read them from the case's transportProperties
        self.assertRegex(out, r"rho_g 1\.20*, mu_g 0\.0000180* \(from the case\)")

    def test_reduced_chamber_with_air_rotor_frame_against_lab(self):
        # chamber-dem with air_field (fix air/drag frame_fix + z_plane) at this case's casing
        # radius: one light particle at rest in the lab midway between two blades, 0.3 ms in
        # the air; the rotor-frame run (static blades, frozen MRF zone) mapped to the lab must
        # follow the lab-frame run (turning blade mesh, MRF zone turning in the lab)
        from drycoat import contacts
        from drycoat import reduced_chamber as rc
        from common import one_particle_lab_path
        lab = {}
        for frame in ("lab", "rotor"):
            p = rc.PARAMS.parse(["n=1", "t_end=0.0003", f"frame={frame}", "dumps=30", "outer_radius=0.1",
                                 "inner_radius=0.03", f"air_field={self.tmp}"])
            c = contacts.PARAMS.parse([])
            rc.check(dict(p, **c))
            a = math.radians(30)
            path, stdout = one_particle_lab_path(p, c, os.path.join(self.tmp, f"reduced-{frame}"),
                                                 (0.06 * math.cos(a), 0.06 * math.sin(a), 0.002))
            self.assertIn("0 outside the field", stdout)
            lab[frame] = [(x, y) for _, x, y in path]
        moved = math.dist(lab["lab"][0], lab["lab"][-1])
        worst = max(math.dist(u, v) for u, v in zip(lab["lab"], lab["rotor"]))
        print(f"\nreduced chamber in the air, 0.3 ms: the particle moved {moved * 1e6:.1f} um in the lab; "
              f"rotor frame mapped to the lab differs by at most {worst * 1e6:.3f} um")
        self.assertGreater(moved, 1e-5)                 # the air moved it (it started at rest)
        self.assertLess(worst, 0.01 * moved)

    def test_sampling_a_known_field_on_the_real_case(self):
        # write U = A x + b (cell centres and boundary face centres from writeCellCentres)
        # into a copy of the case, then sample it with each interpolation scheme
        import re
        import shutil
        from common import BUILD
        from drycoat import caserunner
        case = os.path.join(self.tmp, "analytic")
        shutil.copytree(self.case, case, ignore=shutil.ignore_patterns("processor*", "VTK"))
        latest = max((d for d in os.listdir(case) if re.fullmatch(r"[0-9.]+", d) and d != "0"), key=float)
        caserunner.run_app(case, ["foamDictionary", "system/controlDict", "-entry", "writeFormat", "-set", "ascii"])
        caserunner.run_app(case, ["postProcess", "-func", "writeCellCentres", "-time", latest])
        text = read_text(os.path.join(case, latest, "C"))

        def field(m):
            x, y, z = (float(v) for v in m.groups())
            return f"({1 + 100 * x - 50 * y:.12g} {20 * x + 30 * z:.12g} {5 - 10 * y:.12g})"
        num = r"([-+0-9.eE]+)"
        body = re.sub(r"\(" + num + r" " + num + r" " + num + r"\)", field, text)
        body = body.replace("object      C;", "object      U;").replace("[0 1 0 0 0 0 0]", "[0 1 -1 0 0 0 0]")
        write_text_atomic(os.path.join(case, latest, "U"), body)
        r = subprocess.run([os.path.join(BUILD, "tests", "sample_case_check"), case], capture_output=True, text=True)
        self.assertEqual(r.returncode, 0, r.stderr)
        err = {ln.split()[0]: (float(ln.split()[1]), float(ln.split()[2])) for ln in r.stdout.splitlines()}
        print("\nsampling error on the real mesh (max, rms m/s):", err)
        # linear (barycentric on the reader's point values) beats cell and nearest node
        self.assertLess(err["linear"][1], 0.5 * err["cell"][1])
        self.assertLess(err["linear"][1], 0.5 * err["nearest"][1])
        # the field varies by ~10 m/s over the chamber: linear rms error well below 1 %
        self.assertLess(err["linear"][1], 0.1)

    def test_same_trajectories_on_one_and_two_ranks(self):
        f1, _, _ = self.dem(1, 400)
        f2, _, _ = self.dem(2, 400)
        self.assertEqual(sorted(f1), sorted(f2))
        worst = max(abs(a - b) for i in f1 for a, b in zip(f1[i][:3], f2[i][:3]))
        self.assertLess(worst, 1e-9, "positions differ between 1 and 2 MPI ranks")


if __name__ == "__main__":
    unittest.main()
