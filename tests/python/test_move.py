"""Run folders moved or copied (#20 defect 6): a copy (cp -a) or a moved folder (mv), in
the same runs folder or another, is up to date stage for stage, an interrupted stage in it
continues; a run that reads another run's air field finds it by name in the runs folder it
is run with, and a copy's field is its own (a copy whose cfd/ was deleted is refused, it
ran on the original's). The stages here do no work: the engine runs for real, the stage
commands are replaced by one that writes a file into the stage's output folder."""
import contextlib
import io
import os
import shutil
import subprocess
import tempfile
import unittest
from unittest import mock

from common import ROOT
from drycoat.fileio import read_json, read_text, write_json_atomic

TIER = "unit"  # tests/list_tests.py: no Gmsh, OpenFOAM or LIGGGHTS runs (the stages are faked)

ALLRUN = os.path.join(ROOT, "Allrun")
AIR = ("air", "mesh=coarse")                   # mesh, cfd, pitot, view
CHAMBER = ("full-chamber", "mesh=coarse")      # mesh and cfd reused (air=...), dem, dem-report, view


class FakeStages:
    """The engine's run_logged, doing no work: the stage's output folder (after --out in its
    command, else after --case) gets a file (the cfd stage a converged convergence.json); `fail`
    names a stage that is killed half-way (exit 137, a file written). calls: (stage, fresh)."""

    def __init__(self, fail=()):
        self.fail, self.calls = set(fail), []

    def __call__(self, cmd, cwd, log, label, fresh=False):
        self.calls.append((label, fresh))
        out = cmd[cmd.index("--out" if "--out" in cmd else "--case") + 1]
        os.makedirs(out, exist_ok=True)
        with open(log, "w") as f:
            f.write("# fake\nok\n")
        with open(os.path.join(out, "part.txt"), "w") as f:
            f.write(f"{label} started\n")
        if label in self.fail:
            return 137, "Killed", []
        if label == "cfd":
            write_json_atomic(os.path.join(out, "convergence.json"), {"status": "converged", "iterations": 7})
        with open(os.path.join(out, "result.txt"), "w") as f:
            f.write(f"{label} done\n")
        return 0, "ok", []


def run(args, runs, stages=None):
    """./Allrun ARGS --runs RUNS in this process with the stages faked: (exit code, stdout, stderr)."""
    from drycoat import cli, engine
    stages = stages or FakeStages()
    out, err = io.StringIO(), io.StringIO()
    env = os.environ.get("DRYCOAT_RUNS")
    try:
        with mock.patch.object(engine, "run_logged", stages), mock.patch.object(engine, "versions", dict), \
                contextlib.redirect_stdout(out), contextlib.redirect_stderr(err):
            rc = cli.main(list(args) + ["--runs", runs])
    finally:
        if env is None:
            os.environ.pop("DRYCOAT_RUNS", None)
        else:
            os.environ["DRYCOAT_RUNS"] = env
    return rc, out.getvalue(), err.getvalue()


def dry_run(args, runs, process=False):
    """./Allrun ... --dry-run: (exit code, stdout, stderr); process: ./Allrun itself, else
    its main in this process (the same code, 0.3 s less a call)."""
    if not process:
        return run(tuple(args) + ("--dry-run",), runs)
    r = subprocess.run([ALLRUN, *args, "--dry-run", "--runs", runs], capture_output=True, text=True, timeout=60)
    return r.returncode, r.stdout, r.stderr


def stage_states(stdout):
    """{stage: what the dry run says of it} from its stage lines."""
    return {ln.split()[0]: " ".join(ln.split()[1:]) for ln in stdout.splitlines() if ln.startswith("  ")}


class MovedRunFolder(unittest.TestCase):
    def setUp(self):
        self.tmp = tempfile.mkdtemp(prefix="drycoat-move-")
        self.runs = os.path.join(self.tmp, "runs")

    def tearDown(self):
        shutil.rmtree(self.tmp, ignore_errors=True)

    def test_a_copied_or_moved_run_folder_is_up_to_date(self):
        rc, out, err = run(AIR + ("name=orig",), self.runs)
        self.assertEqual(rc, 0, out + err)
        rc, out, _ = dry_run(AIR + ("name=orig",), self.runs)
        self.assertEqual(set(stage_states(out).values()), {"up to date"}, out)
        other = os.path.join(self.tmp, "elsewhere")
        os.makedirs(other)
        subprocess.run(["cp", "-a", os.path.join(self.runs, "orig"), os.path.join(self.runs, "copy")], check=True)
        subprocess.run(["cp", "-a", os.path.join(self.runs, "orig"), os.path.join(other, "orig")], check=True)
        shutil.move(os.path.join(self.runs, "orig"), os.path.join(self.runs, "moved"))
        for runs, name in ((self.runs, "copy"), (other, "orig"), (self.runs, "moved")):
            rc, out, err = dry_run(AIR + (f"name={name}",), runs, process=True)
            self.assertEqual(rc, 0, err)
            states = stage_states(out)
            self.assertEqual(sorted(states), ["cfd", "mesh", "pitot", "view"], out)
            self.assertEqual(set(states.values()), {"up to date"}, f"{runs}/{name}:\n{out}")
        # run for real: nothing is redone, and the records name nothing outside the folder
        stages = FakeStages()
        rc, out, err = run(AIR + ("name=copy",), self.runs, stages)
        self.assertEqual((rc, stages.calls), (0, []), out + err)
        for fn in os.listdir(os.path.join(self.runs, "copy", "records")):
            text = read_text(os.path.join(self.runs, "copy", "records", fn))
            self.assertNotIn(self.tmp, text, fn)

    def test_an_interrupted_stage_continues_in_a_copy(self):
        rc, out, err = run(AIR + ("name=orig",), self.runs, FakeStages(fail={"cfd"}))
        self.assertEqual(rc, 137, out + err)
        other = os.path.join(self.tmp, "elsewhere")
        os.makedirs(other)
        subprocess.run(["cp", "-a", os.path.join(self.runs, "orig"), os.path.join(other, "copy")], check=True)
        rc, out, err = dry_run(AIR + ("name=copy",), other)
        states = stage_states(out)
        self.assertEqual((rc, states["mesh"], states["cfd"]), (0, "up to date", "would resume (interrupted)"), out)
        stages = FakeStages()
        rc, out, err = run(AIR + ("name=copy",), other, stages)
        self.assertEqual(rc, 0, out + err)
        self.assertEqual(stages.calls[0], ("cfd", False), "the cfd stage did not continue: " + out)
        self.assertIn("continuing an interrupted run", out)


class AirFieldOfAnotherRun(unittest.TestCase):
    def setUp(self):
        self.tmp = tempfile.mkdtemp(prefix="drycoat-move-")
        self.runs = os.path.join(self.tmp, "runs")
        rc, out, err = run(AIR + ("name=orig",), self.runs)
        self.assertEqual(rc, 0, out + err)

    def tearDown(self):
        shutil.rmtree(self.tmp, ignore_errors=True)

    def copy(self, src, dst):
        subprocess.run(["cp", "-a", src, dst], check=True)

    def test_a_copys_air_field_is_its_own(self):
        self.copy(os.path.join(self.runs, "orig"), os.path.join(self.runs, "copy"))
        rc, out, err = dry_run(CHAMBER + ("air=copy",), self.runs)
        self.assertEqual(rc, 0, err)
        self.assertIn(f"reused from {os.path.join(self.runs, 'copy', 'cfd')}", out)
        shutil.rmtree(os.path.join(self.runs, "copy", "cfd"))
        rc, out, err = dry_run(CHAMBER + ("air=copy",), self.runs, process=True)
        self.assertEqual(rc, 2, f"a copy without its cfd/ was accepted:\n{out}")
        self.assertEqual(len(err.strip().splitlines()), 1, err)
        self.assertIn("air=copy", err)
        self.assertIn(os.path.join(self.runs, "copy"), err)
        self.assertIn("cfd", err.split(os.path.join(self.runs, "copy"), 1)[1])

    def test_a_reused_field_is_found_by_name_in_the_runs_folder(self):
        rc, out, err = run(CHAMBER + ("air=orig", "name=ch"), self.runs)
        self.assertEqual(rc, 0, out + err)
        self.assertEqual(read_json(os.path.join(self.runs, "ch", "params"))["air_field"], "orig")
        # both folders copied to another runs folder: up to date there, the field read from there
        other = os.path.join(self.tmp, "elsewhere")
        os.makedirs(other)
        for name in ("orig", "ch"):
            self.copy(os.path.join(self.runs, name), os.path.join(other, name))
        rc, out, err = dry_run(CHAMBER + ("air=orig", "name=ch"), other)
        self.assertEqual(rc, 0, err)
        states = stage_states(out)
        self.assertEqual(states["cfd"], f"reused from {os.path.join(other, 'orig', 'cfd')}", out)
        self.assertEqual({states[s] for s in ("dem", "dem-report", "view")}, {"up to date"}, out)
        # the air=auto run finds the same field there
        rc, out, err = run(CHAMBER + ("name=auto",), self.runs)
        self.assertEqual(rc, 0, out + err)
        self.copy(os.path.join(self.runs, "auto"), os.path.join(other, "auto"))
        rc, out, err = dry_run(CHAMBER + ("name=auto",), other)
        self.assertEqual({stage_states(out)[s] for s in ("dem", "dem-report", "view")}, {"up to date"}, out)
        # the run copied without the field it names: refused before anything, naming it
        bare = os.path.join(self.tmp, "bare")
        os.makedirs(bare)
        self.copy(os.path.join(self.runs, "ch"), os.path.join(bare, "ch"))
        rc, out, err = dry_run(CHAMBER + ("air=orig", "name=ch"), bare)
        self.assertEqual(rc, 2, out)
        self.assertEqual(len(err.strip().splitlines()), 1, err)
        self.assertIn(f"air=orig: {os.path.join(bare, 'orig')}", err)

    def test_a_declared_air_input_whose_field_is_incomplete_is_refused(self):
        """air_field=NAME (the reduced chamber, the study): a field whose cfd record no longer
        holds (an output deleted) is refused, naming the file (was: convergence.json alone)."""
        from drycoat.params import ParamError
        from drycoat.scenes import air_input_stages
        self.copy(os.path.join(self.runs, "orig"), os.path.join(self.runs, "copy"))
        os.remove(os.path.join(self.runs, "copy", "cfd", "result.txt"))
        os.environ["DRYCOAT_RUNS"] = self.runs
        self.assertEqual(air_input_stages("orig", "air_field")[0].external[0], os.path.join(self.runs, "orig"))
        with self.assertRaises(ParamError) as cm:
            air_input_stages("copy", "air_field")
        self.assertIn("air_field=copy", str(cm.exception))
        self.assertIn("cfd/result.txt", str(cm.exception))


class OldRunFolder(unittest.TestCase):
    """A folder whose records hold absolute paths (drycoat before #20 defect 6): in place, it
    is up to date as before; moved, its stages are redone (no traceback), and its air field is
    not taken from the folder it was copied from."""

    def test_old_records_in_place_moved_and_as_an_air_field(self):
        from drycoat.records import portable
        with tempfile.TemporaryDirectory(prefix="drycoat-move-") as tmp:
            runs = os.path.join(tmp, "runs")
            rc, out, err = run(AIR + ("name=old",), runs)
            self.assertEqual(rc, 0, out + err)
            run_dir = os.path.join(runs, "old")
            rec_dir = os.path.join(run_dir, "records")
            subs = {"$RUN": run_dir, "$RUNS": runs, "$DRYCOAT": ROOT}
            for fn in os.listdir(rec_dir):            # as the old code wrote them: absolute
                rec = read_json(os.path.join(rec_dir, fn))
                rec["out"] = os.path.join(run_dir, rec["out"])
                rec["command"] = [subs[c.split("/")[0]] + c[len(c.split("/")[0]):] if c.split("/")[0] in subs
                                  else c for c in rec["command"]]
                self.assertEqual(portable(rec["command"], run_dir), read_json(os.path.join(rec_dir, fn))["command"])
                write_json_atomic(os.path.join(rec_dir, fn), rec)
            params = read_json(os.path.join(run_dir, "params"))
            write_json_atomic(os.path.join(run_dir, "params"), dict(params, air_field=None))
            rc, out, err = dry_run(AIR + ("name=old",), runs)
            self.assertEqual(set(stage_states(out).values()), {"up to date"}, out + err)
            subprocess.run(["cp", "-a", run_dir, os.path.join(runs, "copy")], check=True)
            rc, out, err = dry_run(AIR + ("name=copy",), runs)
            self.assertEqual(rc, 0, err)
            self.assertNotIn("Traceback", err)
            self.assertIn("would run (its command changed)", stage_states(out)["mesh"], out)
            rc, out, err = dry_run(CHAMBER + ("air=copy",), runs)
            self.assertEqual(rc, 2, out)
            self.assertIn("air=copy", err)
            self.assertNotIn("Traceback", err)


if __name__ == "__main__":
    unittest.main()
