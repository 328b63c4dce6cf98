"""drycoat.outputs (a stage's outputs checked before it is recorded) and the engine's use of
it: a stage whose outputs are cut short (a full disk) is not recorded, and is redone from
its start on the next run."""
import contextlib
import io
import os
import sys
import tempfile
import unittest

from common import ROOT  # noqa: F401  (the package on the path)
from drycoat import engine, outputs
from drycoat.fileio import read_text, write_text_atomic
from drycoat.params import Param, ParamSet
from drycoat.records import record_path

TIER = "unit"  # tests/list_tests.py: unit runs no Gmsh, OpenFOAM or LIGGGHTS


def frame(step, n, rows=None):
    rows = n if rows is None else rows
    head = (f"ITEM: TIMESTEP\n{step}\nITEM: NUMBER OF ATOMS\n{n}\nITEM: BOX BOUNDS ff ff pp\n-1 1\n-1 1\n-1 1\n"
            "ITEM: ATOMS id type x y \n")
    return head + "".join(f"{i + 1} 1 0.{i} 0.5 \n" for i in range(rows))


LOG = """LIGGGHTS (Version LIGGGHTS-PUBLIC 3.8.0)
Setting up run ...
Step Time Atoms KinEng CPU
       0            0       70    1.0e-05            0
    1000       0.0021       70    2.0e-05   0.05
Loop time of 0.05 on 1 procs for 1000 steps with 70 atoms
"""


class Checks(unittest.TestCase):
    def test_dump(self):
        with tempfile.TemporaryDirectory() as d:
            p = os.path.join(d, "dump.x")
            write_text_atomic(p, frame(0, 3) + frame(10, 3))
            self.assertIsNone(outputs.dump_problem(p))
            self.assertTrue(outputs.is_dump(p))
            write_text_atomic(p, frame(0, 3) + frame(10, 3, rows=2))
            self.assertIn("frame 2 (step 10) has 2 of 3 rows", outputs.dump_problem(p))
            text = frame(0, 3) + frame(10, 3)
            write_text_atomic(p, text[:-5])             # the last row cut in the middle
            self.assertIn("has 2 of 3 rows", outputs.dump_problem(p))
            write_text_atomic(p, frame(0, 3) + "ITEM: TIMESTEP\n10\nITEM: NUMB")
            self.assertIn("frame 2 is cut short in its header", outputs.dump_problem(p))
            write_text_atomic(p, "")
            self.assertIn("no frame", outputs.dump_problem(p))

    def test_json_and_stl(self):
        with tempfile.TemporaryDirectory() as d:
            j = os.path.join(d, "a.json")
            write_text_atomic(j, "")
            self.assertIn("empty", outputs.json_problem(j))
            write_text_atomic(j, '{"a": [1, 2')
            self.assertIn("not valid JSON", outputs.json_problem(j))
            write_text_atomic(j, '{"a": 1}')
            self.assertIsNone(outputs.json_problem(j))
            s = os.path.join(d, "w.stl")
            body = "solid x\n  facet normal 0 0 1\n    outer loop\n      vertex 0 0 0\n    endloop\n  endfacet\n"
            write_text_atomic(s, body + "endsolid x\n")
            self.assertIsNone(outputs.stl_problem(s))
            write_text_atomic(s, body)
            self.assertIn("no endsolid", outputs.stl_problem(s))
            write_text_atomic(s, "")
            self.assertIn("empty", outputs.stl_problem(s))

    def test_liggghts_log_and_step_count(self):
        with tempfile.TemporaryDirectory() as d:
            log, inp = os.path.join(d, "log.liggghts.run"), os.path.join(d, "in.run")
            write_text_atomic(inp, "timestep 1e-6\nrun             1000 upto\n")
            self.assertEqual(outputs.input_last_step(inp), 1000)
            write_text_atomic(log, LOG)
            self.assertIsNone(outputs.liggghts_log_problem(log, 1000))
            self.assertIn("not at its last step 2000", outputs.liggghts_log_problem(log, 2000))
            write_text_atomic(log, LOG.split("Loop time")[0])
            self.assertIn("did not finish (last step 1000", outputs.liggghts_log_problem(log, 1000))
            write_text_atomic(log, LOG + "ERROR: Cannot open dump file (../dump.cpp:130)\n")
            self.assertIn("Cannot open dump file", outputs.liggghts_log_problem(log, 1000))
            # the folder check finds the log beside its input, and the step count from it
            write_text_atomic(log, LOG)
            write_text_atomic(inp, "run             5000 upto\n")
            self.assertIn("not at its last step 5000", outputs.check_outputs(d))

    def test_folder_check_names_the_first_bad_file(self):
        with tempfile.TemporaryDirectory() as d:
            write_text_atomic(os.path.join(d, "ok.json"), "{}")
            write_text_atomic(os.path.join(d, "dump.sector"), frame(0, 4, rows=1))
            self.assertIsNone(outputs.check_outputs(os.path.join(d, "nothing-here")))
            why = outputs.check_outputs(d)
            self.assertIn(os.path.join(d, "dump.sector"), why)
            os.remove(os.path.join(d, "dump.sector"))
            self.assertIsNone(outputs.check_outputs(d))

    def test_openfoam_field_cut_short(self):
        # a full disk or a kill while the solver writes a time folder: the field lacks its
        # closing divider; the folder check finds it (a set-aside <time>.incomplete is not looked at)
        whole = ("FoamFile\n{\n    class volVectorField;\n}\n// * * //\ninternalField uniform (0 0 0);\n"
                 "// ************************************************************************* //\n")
        with tempfile.TemporaryDirectory() as d:
            for t in ("0", "649", "600.incomplete"):
                os.makedirs(os.path.join(d, "cfd", t))
            write_text_atomic(os.path.join(d, "cfd", "0", "U"), whole)
            write_text_atomic(os.path.join(d, "cfd", "649", "U"), whole)
            write_text_atomic(os.path.join(d, "cfd", "600.incomplete", "U"), whole[:40])
            os.makedirs(os.path.join(d, "cfd", "postProcessing", "probes", "0"))     # a function object's table
            write_text_atomic(os.path.join(d, "cfd", "postProcessing", "probes", "0", "U"), "# Time  (1 2 3)\n")
            self.assertIsNone(outputs.check_outputs(d))
            write_text_atomic(os.path.join(d, "cfd", "649", "p"), whole[:-30])
            why = outputs.check_outputs(d)
            self.assertIn(os.path.join(d, "cfd", "649", "p"), why)
            self.assertIn("cut short", why)


class EngineRecordsOnlyCheckedOutputs(unittest.TestCase):
    """A scene of one stage that writes out/result.json: cut short (as on a full disk) the
    stage exits 0 but is not recorded, says which file, and the next run redoes it afresh."""

    def scene(self, flag):
        code = ("import os, sys\nos.makedirs(sys.argv[1], exist_ok=True)\n"
                f"good = os.path.exists({flag!r})\n"
                "open(os.path.join(sys.argv[1], 'result.json'), 'w').write('{\"a\": 1}' if good else '{\"a\"')\n"
                "print('fresh' if os.environ.get('DRYCOAT_FRESH') == '1' else 'continued')\n")
        st = lambda P: [sys.executable, "-c", code, P["gen"]]  # noqa: E731
        return engine.Scene("checktest", "a test scene", [ParamSet("gen", [Param("k", 1, "-", "a number", (0, 9))])],
                            lambda p: [engine.Stage("gen", "gen", st)])

    def run_scene(self, sc, runs):
        out, err = io.StringIO(), io.StringIO()
        with contextlib.redirect_stdout(out), contextlib.redirect_stderr(err):
            rc = engine.run_scene(sc, ["name=r"], False, runs)
        return rc, out.getvalue(), err.getvalue()

    def test_cut_short_output_is_not_recorded_and_is_redone(self):
        with tempfile.TemporaryDirectory() as runs:
            flag = os.path.join(runs, "disk-has-space")
            sc = self.scene(flag)
            rc, out, err = self.run_scene(sc, runs)
            run = os.path.join(runs, "r")
            self.assertEqual(rc, 3, out + err)
            self.assertIn("gen          FAILED (outputs incomplete)", out)
            self.assertEqual(len(err.strip().splitlines()), 1, err)
            self.assertIn(os.path.join(run, "gen", "result.json"), err)
            self.assertFalse(os.path.exists(record_path(run, "gen")))
            self.assertFalse(os.path.exists(record_path(run, "gen.started")))
            write_text_atomic(flag, "")
            rc, out, err = self.run_scene(sc, runs)
            self.assertEqual(rc, 0, out + err)
            self.assertIn("gen          running (first run)", out)
            self.assertIn("fresh", read_text(os.path.join(run, "log.gen")))
            self.assertTrue(os.path.exists(record_path(run, "gen")))
            rc, out, err = self.run_scene(sc, runs)
            self.assertIn("gen          up to date", out)


if __name__ == "__main__":
    unittest.main()
