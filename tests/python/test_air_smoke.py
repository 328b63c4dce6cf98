"""Coarse smoke run of the air-field case (a few minutes on 2 cores): it must converge,
the air must circulate through the pipe the right way (out of the tangential port,
back into the front-cover centre), the blade-region speed must be of the order of the
tip speed, and the pitot report must be written."""
import json
import math
import os
import subprocess
import tempfile
import unittest

from common import ROOT

PY = "/usr/bin/python3"


def read_last_frame(path):
    """Last frame of a LIGGGHTS custom dump (id x y z vx vy vz) -> {id: (x..vz)}."""
    frames, cur, mode = [], None, None
    for line in open(path):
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
        cls.conv = json.load(open(os.path.join(case, "convergence.json")))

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


    def dem(self, nprocs, nsteps, drag=1, n=200, dt=2e-7, start="front_gap"):
        from common import liggghts
        import chamber
        out = tempfile.mkdtemp(dir=self.tmp)
        dump = os.path.join(out, "dump.txt")
        chamber.write_start_positions(os.path.join(out, "atoms.in"), n, 75e-6, seed=1, region=start)
        r = liggghts(os.path.join(ROOT, "dem/in.chamber_air"),
                     {"case": self.case, "rotor_stl": os.path.join(self.mesh, "rotor.stl"),
                      "chamber_stl": os.path.join(self.mesh, "chamber.stl"), "rpm": 5000, "atoms": "atoms.in",
                      "d": 75e-6, "rho": 2500, "dt": dt, "nsteps": nsteps, "dump": dump, "drag": drag,
                      "thermo_every": nsteps, "dump_every": nsteps}, nprocs=nprocs, cwd=out)
        return read_last_frame(dump), r.stdout

    def test_particles_pick_up_the_swirl(self):
        # light particles (75 um, 2500 kg/m3, tau ~ 10 ms) released at rest in the gap in
        # front of the blades: after 2 ms with the drag they swirl with the air (in the
        # rotor's sense, +z); without it they do not
        frame, out = self.dem(1, 10000)
        still, _ = self.dem(1, 10000, drag=0)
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

    def test_sampling_a_known_field_on_the_real_case(self):
        # write U = A x + b (cell centres and boundary face centres from writeCellCentres)
        # into a copy of the case, then sample it with each interpolation scheme
        import re
        import shutil
        from common import BUILD
        import foamrun
        case = os.path.join(self.tmp, "analytic")
        shutil.copytree(self.case, case, ignore=shutil.ignore_patterns("processor*", "VTK"))
        latest = max((d for d in os.listdir(case) if re.fullmatch(r"[0-9.]+", d) and d != "0"), key=float)
        foamrun.run_app(case, ["foamDictionary", "system/controlDict", "-entry", "writeFormat", "-set", "ascii"])
        foamrun.run_app(case, ["postProcess", "-func", "writeCellCentres", "-time", latest])
        text = open(os.path.join(case, latest, "C")).read()

        def field(m):
            x, y, z = (float(v) for v in m.groups())
            return f"({1 + 100 * x - 50 * y:.12g} {20 * x + 30 * z:.12g} {5 - 10 * y:.12g})"
        num = r"([-+0-9.eE]+)"
        body = re.sub(r"\(" + num + r" " + num + r" " + num + r"\)", field, text)
        body = body.replace("object      C;", "object      U;").replace("[0 1 0 0 0 0 0]", "[0 1 -1 0 0 0 0]")
        open(os.path.join(case, latest, "U"), "w").write(body)
        r = subprocess.run([os.path.join(BUILD, "tests", "sample_case_check"), case], capture_output=True, text=True)
        self.assertEqual(r.returncode, 0, r.stderr)
        err = {l.split()[0]: (float(l.split()[1]), float(l.split()[2])) for l in r.stdout.splitlines()}
        print("\nsampling error on the real mesh (max, rms m/s):", err)
        # linear (barycentric on the reader's point values) beats cell and nearest node
        self.assertLess(err["linear"][1], 0.5 * err["cell"][1])
        self.assertLess(err["linear"][1], 0.5 * err["nearest"][1])
        # the field varies by ~10 m/s over the chamber: linear rms error well below 1 %
        self.assertLess(err["linear"][1], 0.1)

    def test_same_trajectories_on_one_and_two_ranks(self):
        f1, _ = self.dem(1, 400)
        f2, _ = self.dem(2, 400)
        self.assertEqual(sorted(f1), sorted(f2))
        worst = max(abs(a - b) for i in f1 for a, b in zip(f1[i][:3], f2[i][:3]))
        self.assertLess(worst, 1e-9, "positions differ between 1 and 2 MPI ranks")


if __name__ == "__main__":
    unittest.main()
