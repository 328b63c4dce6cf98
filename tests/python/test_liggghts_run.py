"""The mpirun command line a DEM stage runs LIGGGHTS with (drycoat.liggghts_run.mpirun):
its ranks bound to cores only when DRYCOAT_CORE asks for it (#20 defect 7: every run was
bound to core 0, so two ./Allrun at once shared one core)."""
import os
import subprocess
import tempfile
import unittest
from unittest import mock

from common import ROOT
from drycoat import concurrent_runs, liggghts_run
from drycoat.fileio import read_text, write_text_atomic

TIER = "unit"  # tests/list_tests.py: unit runs no Gmsh, OpenFOAM or LIGGGHTS


def env_without_core(**extra):
    env = {k: v for k, v in os.environ.items() if k != "DRYCOAT_CORE"}
    env.update(extra)
    return env


class Binding(unittest.TestCase):
    def cmd(self, nprocs=1, **env):
        with mock.patch.dict(os.environ, env_without_core(**env), clear=True):
            return liggghts_run.mpirun(nprocs, "liggghts", "in.run", log="log.liggghts.run")

    def test_unbound_unless_asked(self):
        for nprocs in (1, 2):
            c = self.cmd(nprocs)
            self.assertEqual(c[c.index("--bind-to") + 1], "none")
            self.assertNotIn("--cpu-set", c)
            self.assertEqual(c[c.index("-np") + 1], str(nprocs))
        self.assertEqual(self.cmd(DRYCOAT_CORE="")[self.cmd().index("--bind-to") + 1], "none")

    def test_drycoat_core_binds_from_that_core(self):
        c = self.cmd(1, DRYCOAT_CORE="1")
        self.assertEqual(c[c.index("--bind-to"):c.index("--bind-to") + 4], ["--bind-to", "core", "--cpu-set", "1"])
        c = self.cmd(2, DRYCOAT_CORE="0")
        self.assertEqual(c[c.index("--cpu-set") + 1], "0,1")
        self.assertEqual(c[:4], ["stdbuf", "-o0", "mpirun", "--allow-run-as-root"])
        self.assertEqual(c[-5:], ["liggghts", "-in", "in.run", "-log", "log.liggghts.run"])

    def test_a_core_argument_overrides_the_environment(self):
        with mock.patch.dict(os.environ, env_without_core(DRYCOAT_CORE="0"), clear=True):
            c = liggghts_run.mpirun(1, "liggghts", "in.run", core=1)
        self.assertEqual(c[c.index("--cpu-set") + 1], "1")

    def test_a_bad_drycoat_core_is_refused_before_anything_runs(self):
        for bad in ("x", "-1", "1.5", "٣", str(os.cpu_count() or 1)):
            with self.assertRaisesRegex(ValueError, "DRYCOAT_CORE"):
                self.cmd(DRYCOAT_CORE=bad)
        with tempfile.TemporaryDirectory() as runs:
            r = subprocess.run([os.path.join(ROOT, "Allrun"), "sector", "--dry-run", "--runs", runs],
                               capture_output=True, text=True, timeout=60, env=env_without_core(DRYCOAT_CORE="x"))
            self.assertEqual(r.returncode, 2, r.stdout + r.stderr)
            self.assertIn("DRYCOAT_CORE='x'", r.stderr)
            self.assertNotIn("Traceback", r.stderr)


class StudyRuns(unittest.TestCase):
    """concurrent_runs gives each of several concurrent runs a core of its own; one run at a
    time gets none unless DRYCOAT_CORE was set."""

    def cores(self, jobs, **env):
        with tempfile.TemporaryDirectory() as d:
            script = os.path.join(d, "show.py")
            write_text_atomic(script, "import os, sys\nopen(sys.argv[2] + '.core', 'w').write("
                                      "os.environ.get('DRYCOAT_CORE', 'unset'))\n")
            tasks = [(os.path.join(d, f"r{k}"), []) for k in range(jobs)]
            with mock.patch.dict(os.environ, env_without_core(**env), clear=True):
                codes = concurrent_runs.run_many(jobs, tasks, script)
            self.assertEqual(set(codes.values()), {0})
            return sorted(read_text(out + ".core") for out, _ in tasks)

    def test_cores_of_study_runs(self):
        self.assertEqual(self.cores(1), ["unset"])
        self.assertEqual(self.cores(1, DRYCOAT_CORE="1"), ["1"])
        if (os.cpu_count() or 1) >= 2:
            self.assertEqual(len(set(self.cores(2))), 2)


if __name__ == "__main__":
    unittest.main()
