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


class AirSmoke(unittest.TestCase):
    @classmethod
    def setUpClass(cls):
        cls.tmp = tempfile.mkdtemp(prefix="drycoat-air-")
        mesh, case = os.path.join(cls.tmp, "mesh"), os.path.join(cls.tmp, "cfd")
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


if __name__ == "__main__":
    unittest.main()
