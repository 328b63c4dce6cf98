"""The command line on a machine without numpy, gmsh, meshio, matplotlib, h5py (unit tier: no
Gmsh, OpenFOAM or LIGGGHTS runs). `./Allrun --help`, `--list`, every `SCENE --help` and
every scene's `--dry-run` must work with Python's standard library only, because they run
before `--setup` has installed anything (issue 19: Allrun imported numpy at start, and the
README's first command failed on a bare machine for four days). The `fresh` test does the
same on a real bare Debian root; this one keeps it honest on every change, in seconds.
"""
import os
import subprocess
import sys
import tempfile
import unittest

from common import ROOT

TIER = "unit"  # tests/list_tests.py: unit runs no Gmsh, OpenFOAM or LIGGGHTS

ALLRUN = os.path.join(ROOT, "Allrun")
BLOCKED = ("numpy", "gmsh", "meshio", "matplotlib", "h5py", "paraview", "vtk", "scipy")
BLOCKER = f'''import sys
BLOCKED = {BLOCKED!r}
class _Blocked:
    def find_spec(self, name, path=None, target=None):
        if name.split(".")[0] in BLOCKED:
            raise ModuleNotFoundError("No module named %r (made unimportable by test_bare_cli)" % name)
        return None
sys.meta_path.insert(0, _Blocked())
'''


class BareMachineCli(unittest.TestCase):
    @classmethod
    def setUpClass(cls):
        cls.tmp = tempfile.TemporaryDirectory()
        site = os.path.join(cls.tmp.name, "site")
        os.makedirs(site)
        with open(os.path.join(site, "sitecustomize.py"), "w") as f:
            f.write(BLOCKER)
        cls.runs = os.path.join(cls.tmp.name, "runs")
        # a clean environment: only the blocker on the path (not the package: Allrun finds it itself)
        cls.env = {k: v for k, v in os.environ.items() if k != "PYTHONPATH"}
        cls.env["PYTHONPATH"] = site
        cls.env["DRYCOAT_RUNS"] = cls.runs

    @classmethod
    def tearDownClass(cls):
        cls.tmp.cleanup()

    def allrun(self, *args):
        return subprocess.run([sys.executable, ALLRUN, *args], capture_output=True, text=True, env=self.env,
                              timeout=120)

    def test_the_blocker_blocks(self):
        """Otherwise this test would prove nothing."""
        for mod in ("numpy", "gmsh", "matplotlib"):
            r = subprocess.run([sys.executable, "-c", f"import {mod}"], capture_output=True, text=True, env=self.env)
            self.assertNotEqual(r.returncode, 0, mod)
            self.assertIn("made unimportable", r.stderr)

    def test_help_list_and_every_scene_help_and_dry_run(self):
        for args, needle in ((("--help",), "./Allrun --list"), (("--list",), "air ")):
            r = self.allrun(*args)
            self.assertEqual(r.returncode, 0, r.stderr)
            self.assertIn(needle, r.stdout)
        names = [ln.split()[0] for ln in self.allrun("--list").stdout.splitlines() if ln and not ln[0].isspace()]
        self.assertGreaterEqual(len(names), 16)
        # every scene's --help and --dry-run in one process (the blocker in it too): seconds, not a minute
        code = f"""
import sys
sys.path.insert(0, {os.path.join(ROOT, "coupling", "python")!r})
from drycoat import cli
for name in {names!r}:
    for opt in ("--help", "--dry-run"):
        print("@@", name, opt, flush=True)
        rc = cli.main([name, opt])
        print("@@ rc", rc, flush=True)
"""
        r = subprocess.run([sys.executable, "-c", code], capture_output=True, text=True, env=self.env, timeout=300)
        self.assertEqual(r.returncode, 0, r.stderr[-2000:])
        self.assertNotIn("Traceback", r.stderr)
        blocks = r.stdout.split("@@ ")[1:]
        self.assertEqual(len(blocks), 4 * len(names), r.stdout[-2000:])
        for head, out, tail in zip(blocks[0::2], blocks[0::2], blocks[1::2]):
            name, opt = head.split()[:2]
            self.assertEqual(tail.strip(), "rc 0", f"{name} {opt}: {out[-600:]} {r.stderr[-600:]}")
            self.assertIn("stages:" if opt == "--help" else "nothing is written", out, f"{name} {opt}")
        self.assertFalse(os.path.exists(self.runs), "a dry run wrote its runs folder")

    def test_bad_input_is_one_line_without_numpy(self):
        for args, needle in ((("air", "rpm=-5"), "rpm=-5: accepted range is [100, 30000] rpm"),
                             (("sector", "cycels=3"), "did you mean cycles?"),
                             (("full-chamber", "d_p=75"), "75 um is 7.5e-05 m"),
                             (("nosuchscene",), "unknown scene")):
            r = self.allrun(*args)
            self.assertEqual(r.returncode, 2, f"{args}: {r.stdout} {r.stderr}")
            self.assertIn(needle, r.stderr)
            self.assertEqual(len(r.stderr.strip().splitlines()), 1, r.stderr)


if __name__ == "__main__":
    unittest.main()
