"""drycoat.fileio: atomic writes, the one-line message of a failed write (a full disk)."""
import errno
import os
import subprocess
import sys
import tempfile
import unittest
from unittest import mock

from common import ROOT
from drycoat import fileio

TIER = "unit"  # tests/list_tests.py: unit runs no Gmsh, OpenFOAM or LIGGGHTS

ENOSPC = OSError(errno.ENOSPC, os.strerror(errno.ENOSPC))


class AtomicWrite(unittest.TestCase):
    def test_writes_and_leaves_no_temporary_file(self):
        with tempfile.TemporaryDirectory() as d:
            path = os.path.join(d, "a.json")
            fileio.write_json_atomic(path, {"x": 1})
            with fileio.atomic_open(os.path.join(d, "b.csv"), newline="") as f:
                f.write("a,b\r\n")
            self.assertEqual(fileio.read_json(path), {"x": 1})
            self.assertEqual(fileio.read_text(os.path.join(d, "b.csv")), "a,b\n")
            self.assertEqual(sorted(os.listdir(d)), ["a.json", "b.csv"])

    def test_full_disk_keeps_the_old_file_and_names_it_with_the_free_space(self):
        with tempfile.TemporaryDirectory() as d:
            path = os.path.join(d, "rec.json")
            fileio.write_json_atomic(path, {"old": True})
            with mock.patch("os.fsync", side_effect=ENOSPC), self.assertRaises(fileio.WriteError) as cm:
                fileio.write_json_atomic(path, {"new": True})
            msg = str(cm.exception)
            self.assertIn(path, msg)
            self.assertIn("MB free", msg)
            self.assertIn("No space left on device", msg)
            self.assertNotIn("\n", msg)
            self.assertEqual(cm.exception.errno, errno.ENOSPC)
            self.assertEqual(fileio.read_json(path), {"old": True})
            self.assertEqual(os.listdir(d), ["rec.json"])

    def test_exception_in_the_block_leaves_nothing(self):
        with tempfile.TemporaryDirectory() as d:
            with self.assertRaises(KeyError):
                with fileio.atomic_open(os.path.join(d, "x.txt")) as f:
                    f.write("half")
                    raise KeyError("boom")
            self.assertEqual(os.listdir(d), [])

    def test_atomic_path_for_another_writer(self):
        with tempfile.TemporaryDirectory() as d:
            path = os.path.join(d, "w.stl")
            with fileio.atomic_path(path) as tmp:
                with open(tmp, "w") as f:
                    f.write("solid\nendsolid\n")
                self.assertFalse(os.path.exists(path))
            self.assertEqual(fileio.read_text(path), "solid\nendsolid\n")
            self.assertEqual(os.listdir(d), ["w.stl"])


class RunStage(unittest.TestCase):
    def run_stage(self, body, stdout=subprocess.PIPE):
        code = ("import sys\nfrom drycoat import fileio\n"
                f"def main():\n{body}\n"
                "sys.exit(fileio.run_stage(main))\n")
        env = dict(os.environ, PYTHONPATH=os.path.join(ROOT, "coupling", "python"))
        return subprocess.run([sys.executable, "-c", code], stdout=stdout, stderr=subprocess.PIPE, text=True,
                              env=env, timeout=60)

    def test_write_error_is_one_line_and_exit_1(self):
        r = self.run_stage("    raise fileio.write_error('/x/out/sector.json', OSError(28, 'No space left on device'))")
        self.assertEqual(r.returncode, 1)
        self.assertEqual(len(r.stderr.strip().splitlines()), 1, r.stderr)
        self.assertIn("/x/out/sector.json", r.stderr)
        self.assertIn("MB free", r.stderr)

    def test_full_stdout_is_one_line_not_a_traceback(self):
        with open("/dev/full", "w") as full:
            r = self.run_stage("    print('progress: ' * 10000)\n    return 0", stdout=full)
        self.assertEqual(r.returncode, 1)
        self.assertNotIn("Traceback", r.stderr)
        self.assertEqual(len(r.stderr.strip().splitlines()), 1, r.stderr)
        self.assertIn("MB free", r.stderr)

    def test_incomplete_output_is_one_line(self):
        r = self.run_stage("    raise fileio.OutputError('/x/dump.sector: frame 3 (step 20) is cut short')")
        self.assertEqual((r.returncode, r.stderr.strip().count("\n")), (1, 0), r.stderr)
        self.assertIn("dump.sector", r.stderr)

    def test_other_errors_are_not_hidden(self):
        r = self.run_stage("    raise FileNotFoundError(2, 'No such file or directory', '/nope')")
        self.assertNotEqual(r.returncode, 0)
        self.assertIn("Traceback", r.stderr)


if __name__ == "__main__":
    unittest.main()
