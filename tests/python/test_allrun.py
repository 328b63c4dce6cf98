"""Allrun: the scene list, parameter checks before any work, and an existing run folder
made with other parameters is not overwritten."""
import os
import subprocess
import tempfile
import unittest

from common import ROOT

ALLRUN = os.path.join(ROOT, "Allrun")


def allrun(*args, runs):
    return subprocess.run([ALLRUN, *args, "--runs", runs], capture_output=True, text=True, timeout=600)


class Allrun(unittest.TestCase):
    def test_list_names_scenes(self):
        with tempfile.TemporaryDirectory() as d:
            r = allrun("--list", runs=d)
        self.assertEqual(r.returncode, 0)
        for s in ("air", "air-sweep", "air-gci", "chamber-air", "sector", "sector-fcrit"):
            self.assertRegex(r.stdout, rf"(?m)^{s}\s+\S")

    def test_bad_parameters_refused_before_work(self):
        with tempfile.TemporaryDirectory() as d:
            for scene, arg, needle in (("air", "rpm=-1", "rpm"), ("air", "blade_tip_radius=0.5", "blade_tip_radius"),
                                       ("air", "colour=red", "no parameter 'colour'"),
                                       ("chamber-air", "interpolation=cubic", "interpolation"), ("sector", "bed=ternary", "bed"),
                                       ("sector", "steps_per_contact=1", "steps_per_contact"),
                                       ("sector-fcrit", "freqs=2", "freqs")):
                r = allrun(scene, arg, runs=d)
                self.assertEqual(r.returncode, 2, r.stdout + r.stderr)
                self.assertIn(needle, r.stderr)
            self.assertEqual(os.listdir(d), [])
            r = allrun("nosuchscene", runs=d)
            self.assertEqual(r.returncode, 2)

    def test_existing_run_folder_protected(self):
        with tempfile.TemporaryDirectory() as d:
            os.makedirs(os.path.join(d, "mine"))
            open(os.path.join(d, "mine", "precious.txt"), "w").write("user data")
            r = allrun("air", "name=mine", runs=d)
            self.assertEqual(r.returncode, 2)
            self.assertIn("exists", r.stderr)
            self.assertEqual(open(os.path.join(d, "mine", "precious.txt")).read(), "user data")


if __name__ == "__main__":
    unittest.main()
