"""Every `./Allrun ...` command of README.md passes `--dry-run` (unit tier: nothing runs).

A README line that fails its own checks is a broken promise to the reader (issue 19: the
README showed `./Allrun chamber-air air=air-rpm8000`, which k_n 2000 N/m refuses at 8000
rpm). Each command is taken from the README's code blocks as written (a trailing `# ...`
comment dropped) and run with `--dry-run` into an empty runs folder:
  * `--setup SCENE ...` is dry-run as `SCENE ...` (setup itself is the fresh test's);
  * `--test [-L LABEL]` must name labels that exist;
  * a line that takes its air field from an earlier README line's run folder (`air=NAME`
    with an earlier `... name=NAME`) is dry-run with that line's air parameters instead
    (`air=new` and the earlier line's rpm, mesh, ...): the folder does not exist here, but
    the checks that the field's parameters feed (k_n at that rpm) do run.
"""
import contextlib
import io
import os
import re
import shlex
import subprocess
import sys
import tempfile
import unittest

from common import ROOT
from drycoat.fileio import read_text

TIER = "unit"  # tests/list_tests.py: unit runs no Gmsh, OpenFOAM or LIGGGHTS


def readme_commands(path=os.path.join(ROOT, "README.md")):
    """[(line number, [words])] of every ./Allrun command in the README's code blocks."""
    out, inside = [], False
    with open(path) as f:
        for n, line in enumerate(f, 1):
            if line.startswith("```"):
                inside = not inside
                continue
            s = line.strip()
            if inside and s.startswith("./Allrun"):
                words = shlex.split(s, comments=True)
                out.append((n, words[1:]))
    return out


def labels():
    text = read_text(os.path.join(ROOT, "tests", "CMakeLists.txt"))
    found = set(re.findall(r"LABELS\s+(\w+)", text))
    found |= {"unit", "integration"}           # the Python tiers (tests/list_tests.py)
    return found


class ReadmeCommands(unittest.TestCase):
    def test_every_readme_command_passes_its_dry_run(self):
        from drycoat import cli
        from drycoat.scenes import find
        cmds = readme_commands()
        self.assertGreater(len(cmds), 15, "the README's commands were not found")
        made = {}                       # run folder name -> the words of the line that makes it
        with tempfile.TemporaryDirectory() as runs:
            for n, words in cmds:
                where = f"README.md line {n}: ./Allrun {' '.join(words)}"
                if words[0] == "--test":
                    rest = words[1:]
                    for i, w in enumerate(rest):
                        if w == "-L":
                            self.assertIn(rest[i + 1], labels(), where)
                    continue
                if words[0] == "--setup":
                    words = words[1:]
                if not words or words[0] in ("--list", "--help"):
                    r = subprocess.run([sys.executable, os.path.join(ROOT, "Allrun"), *words], capture_output=True,
                                       text=True, timeout=60)
                    self.assertEqual(r.returncode, 0, f"{where}: {r.stderr}")
                    continue
                pairs = dict(w.split("=", 1) for w in words[1:] if "=" in w)
                if "name" in pairs:
                    made[pairs["name"]] = words
                for key in ("air_field", "air_fields"):     # the reduced chamber's air: run folders by name
                    names = pairs.get(key, "none").split(",")
                    if names != ["none"]:
                        for nm in names:
                            self.assertIn(nm, made, f"{where}: {key}={nm} is made by no earlier README line")
                        words = [w for w in words if not w.startswith(key + "=")]
                src = pairs.get("air")
                if src not in (None, "auto", "new"):
                    self.assertIn(src, made, f"{where}: air={src} is made by no earlier README line")
                    sc = find(words[0])
                    earlier = dict(w.split("=", 1) for w in made[src][1:] if "=" in w)
                    words = [w for w in words if not w.startswith("air=")] + ["air=new"] + [
                        f"{k}={v}" for k, v in earlier.items() if k in sc.owner and k not in pairs and k != "name"]
                args = words + (["--dry-run"] if "--help" not in words else []) + ["--runs", runs]
                out, err = io.StringIO(), io.StringIO()
                with contextlib.redirect_stdout(out), contextlib.redirect_stderr(err):
                    rc = cli.main(args)
                self.assertEqual(rc, 0, f"{where}: {err.getvalue().strip()}")
            self.assertEqual(os.listdir(runs), [], "a dry run wrote into the runs folder")

    def test_the_extractor_sees_a_broken_line(self):
        """The test fails on a README line that its checks refuse (the issue's own example)."""
        with tempfile.NamedTemporaryFile("w", suffix=".md", delete=False) as f:
            f.write("text\n```sh\n./Allrun full-chamber rpm=8000 kn=2000   # a comment\n```\n")
        try:
            cmds = readme_commands(f.name)
        finally:
            os.remove(f.name)
        self.assertEqual(cmds, [(3, ["full-chamber", "rpm=8000", "kn=2000"])])
        from drycoat import cli
        err = io.StringIO()
        with tempfile.TemporaryDirectory() as runs, contextlib.redirect_stderr(err):
            rc = cli.main(cmds[0][1] + ["--dry-run", "--runs", runs])
        self.assertEqual(rc, 2)
        self.assertIn("kn", err.getvalue())


if __name__ == "__main__":
    unittest.main()
