"""dem/liggghts_run.stop_orphans: a process a killed run left working in a stage folder is
stopped before a new run writes there; processes elsewhere, or of other names, are not.
Stand-ins: copies of /bin/sleep named like the real executables (what /proc shows)."""
import os
import shutil
import subprocess
import tempfile
import time
import unittest

import common  # noqa: F401  (sets the import path)
from drycoat import liggghts_run

TIER = "unit"  # tests/list_tests.py: unit runs no Gmsh, OpenFOAM or LIGGGHTS


class StopOrphans(unittest.TestCase):
    def setUp(self):
        self.tmp = tempfile.mkdtemp()
        self.bin = os.path.join(self.tmp, "bin")
        os.makedirs(self.bin)
        self.stage = os.path.join(self.tmp, "dem")
        self.other = os.path.join(self.tmp, "other")
        os.makedirs(self.stage)
        os.makedirs(self.other)
        self.procs = []

    def tearDown(self):
        for p in self.procs:
            if p.poll() is None:
                p.kill()
            p.wait()
        shutil.rmtree(self.tmp)

    def start(self, name, cwd):
        exe = os.path.join(self.bin, name)
        if not os.path.exists(exe):
            shutil.copy("/bin/sleep", exe)
        p = subprocess.Popen([exe, "60"], cwd=cwd)
        self.procs.append(p)
        time.sleep(0.1)
        return p

    def test_stops_only_our_executables_in_the_folder(self):
        orphan = self.start("liggghts", self.stage)
        driver = self.start("drycoat-liggghts", self.stage)
        elsewhere = self.start("liggghts", self.other)          # another fcrit job's folder
        stranger = self.start("sleep", self.stage)              # not a LIGGGHTS
        stopped = liggghts_run.stop_orphans(self.stage)
        self.assertEqual(sorted(stopped), sorted([orphan.pid, driver.pid]))
        for p in (orphan, driver):
            self.assertIsNotNone(p.wait(timeout=5))
        self.assertIsNone(elsewhere.poll())
        self.assertIsNone(stranger.poll())

    def test_binary_replaced_since_it_started_is_still_found(self):
        # after a rebuild /proc shows ".../drycoat-liggghts (deleted)"
        orphan = self.start("drycoat-liggghts", self.stage)
        os.remove(os.path.join(self.bin, "drycoat-liggghts"))
        self.assertEqual(liggghts_run.stop_orphans(self.stage), [orphan.pid])

    def test_cfd_names(self):
        solver = self.start("simpleFoam", self.stage)
        self.assertEqual(liggghts_run.stop_orphans(self.stage), [])           # not a LIGGGHTS name
        self.assertEqual(liggghts_run.stop_orphans(self.stage, exes=("simpleFoam",), label="cfd"), [solver.pid])


if __name__ == "__main__":
    unittest.main()
