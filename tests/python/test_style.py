"""Style is kept by tools (unit tier: seconds): flake8 with the repository's .flake8 on every
Python file, clang-format with the repository's .clang-format on every C++ file. Both are
Debian packages that .ci/setup installs; a missing tool fails the test (it is not skipped)."""
import glob
import os
import shutil
import subprocess
import unittest

from common import ROOT

TIER = "unit"  # tests/list_tests.py: unit runs no Gmsh, OpenFOAM or LIGGGHTS


def cpp_files():
    pats = ["coupling/**/*.cpp", "coupling/**/*.h", "coupling/**/*.hpp", "tests/cpp/*.cpp", "tests/bench/*.cpp"]
    return sorted({f for p in pats for f in glob.glob(os.path.join(ROOT, p), recursive=True)})


class Style(unittest.TestCase):
    def test_flake8(self):
        self.assertTrue(shutil.which("flake8"), "flake8 is not installed (.ci/setup installs it)")
        r = subprocess.run(["flake8", "."], cwd=ROOT, capture_output=True, text=True, timeout=300)
        self.assertEqual(r.returncode, 0, f"flake8 (config .flake8):\n{r.stdout[-4000:]}{r.stderr[-1000:]}")

    def test_clang_format(self):
        self.assertTrue(shutil.which("clang-format"), "clang-format is not installed (.ci/setup installs it)")
        self.assertTrue(os.path.exists(os.path.join(ROOT, ".clang-format")), "no .clang-format at the root")
        files = cpp_files()
        self.assertGreater(len(files), 20)
        r = subprocess.run(["clang-format", "--dry-run", "-Werror", *files], cwd=ROOT, capture_output=True,
                           text=True, timeout=300)
        self.assertEqual(r.returncode, 0, f"clang-format (config .clang-format):\n{r.stderr[-4000:]}")


if __name__ == "__main__":
    unittest.main()
