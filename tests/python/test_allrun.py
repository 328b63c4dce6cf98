"""Allrun: scenes declared from their stages (no parameter with two owners), every check
before any work, confined run names, typed parameter records, a lock, and resume that
checks the outputs on disk (a missing or changed output redoes its stage and the later
ones). The resume tests run a tiny sector scene (a few seconds)."""
import contextlib
import io
import json
import os
import subprocess
import tempfile
import time
import types
import unittest

from common import ROOT
from drycoat.fileio import read_json, read_text, write_json_atomic, write_text_atomic

TIER = "unit"  # tests/list_tests.py: unit runs no Gmsh, OpenFOAM or LIGGGHTS

ALLRUN = os.path.join(ROOT, "Allrun")
TINY_SECTOR = ("sector", "n_scale=0.01", "f=10", "cycles=1", "settle=0.005", "steps_per_contact=5",
               "dumps_per_cycle=4")


def allrun(*args, runs, timeout=600):
    return subprocess.run([ALLRUN, *args, "--runs", runs], capture_output=True, text=True, timeout=timeout)


def hold_lock(run, holder_text):
    """Another process holding the run folder's lock (as a running ./Allrun does), its line
    in the lock file; the caller kills it."""
    from drycoat import PY
    proc = subprocess.Popen([PY, "-c", f"""
import fcntl, os, time
fd = os.open({os.path.join(run, '.lock')!r}, os.O_RDWR | os.O_CREAT)
fcntl.flock(fd, fcntl.LOCK_EX)
os.write(fd, {holder_text.encode()!r})
print("locked", flush=True)
time.sleep(60)
"""], stdout=subprocess.PIPE, text=True)
    assert proc.stdout.readline().strip() == "locked"
    return proc


def load_allrun():
    """The engine's pieces the tests use, from the package (Allrun is only its entry point)."""
    import types
    from drycoat import PY, aircache, engine, records, scenes
    return types.SimpleNamespace(SCENES={sc.name: sc for sc in scenes.all_scenes().values()}, Scene=engine.Scene,
                                 Stage=engine.Stage, write_record=records.write_record,
                                 air_field_in=aircache.air_field_in, PY=PY)


class Declarations(unittest.TestCase):
    def test_no_parameter_has_two_owners_and_help_shows_units_and_ranges(self):
        from drycoat import cli
        mod = load_allrun()
        for name in mod.SCENES:
            out = io.StringIO()
            with contextlib.redirect_stdout(out):
                self.assertEqual(cli.main([name, "--help"]), 0, name)
            r = types.SimpleNamespace(stdout=out.getvalue())
            line = [ln for ln in r.stdout.splitlines() if ln.startswith("parameters:")][0]
            keys = [k.strip() for k in line[len("parameters:"):].split(",")]
            self.assertEqual(len(keys), len(set(keys)), f"{name}: a key listed twice: {keys}")
            for k in keys:                       # every key has a table row: default, unit, range, stage
                row = [ln for ln in r.stdout.splitlines() if ln.startswith(f"  {k}=")]
                self.assertEqual(len(row), 1, f"{name}: {k}")
                self.assertRegex(row[0], r"(number in|integer in|one of|a word|list of)")

    def test_a_collision_is_refused_when_the_scene_is_declared(self):
        mod = load_allrun()
        from drycoat.params import Param, ParamSet
        a = ParamSet("air", [Param("rho", 1.2, "kg/m3", "air density", (0.1, 10.0))])
        b = ParamSet("dem", [Param("rho", 2500.0, "kg/m3", "particle density", (10.0, 1e4))])
        with self.assertRaises(TypeError) as cm:
            mod.Scene("x", "a scene", [a, b], lambda p: [])
        self.assertIn("rho", str(cm.exception))

    def test_list_names_scenes(self):
        with tempfile.TemporaryDirectory() as d:
            r = allrun("--list", runs=d)
        self.assertEqual(r.returncode, 0)
        for s in ("air", "air-sweep", "air-gci", "air-scale", "air-mixture", "full-chamber", "pipe-dem", "sector",
                  "sector-fcrit", "sector-dt", "reduced-chamber", "reduced-chamber-study", "original-size"):
            self.assertRegex(r.stdout, rf"(?m)^{s}\s+\S")
        for old in ("chamber-air", "chamber-dem", "chamber-study", "chamber-dt"):     # the old names, as aliases
            self.assertRegex(r.stdout, rf"\(old name: {old}\)")


class BadInput(unittest.TestCase):
    CASES = (
        ("pipe-dem", "n=0", "n=0: accepted range is [1, 20000]"),
        ("pipe-dem", "pipe=bent", "has no parameter 'pipe'"),
        ("pipe-dem", "wall_segments=4", "wall_segments=4: accepted range is [8, 360]"),
        ("pipe-dem", "kn=20", "meeting the pipe wall head-on at the tip speed 49.7 m/s"),
        ("air", "rpm=-1", "rpm"), ("air", "blade_tip_radius=0.5", "blade_tip_radius"),
        ("air", "colour=red", "no parameter 'colour'"), ("air", "rpm=1", "[100, 30000]"),
        ("air", "nprocs=64", "nprocs=64"),
        ("air", "rpm=5000 rpm=6000", "given twice"),
        ("air-sweep", "rpm=8000", "no parameter 'rpm'"), ("air-sweep", "rpms=8000", "rpms"),
        ("chamber-air", "rho=3000", "no parameter 'rho'"), ("chamber-air", "interpolation=cubic", "interpolation"),
        ("chamber-air", "d_p=1e-6 dt=1e-7", "dt=1e-07: too long"), ("chamber-air", "n=100000 d_p=1e-3", "do not fit"),
        ("chamber-air", "air=../elsewhere", "air=../elsewhere"), ("chamber-air", "air=nosuchrun", "no finished air"),
        ("sector", "bed=ternary", "bed"), ("sector", "steps_per_contact=1", "steps_per_contact"),
        ("sector", "n_scale=10", "do not fit"), ("sector", "cycles=0", "cycles"), ("sector", "cycles=1.5x", "cycles"),
        ("sector-fcrit", "freqs=2", "freqs"), ("sector-fcrit", "jobs=0", "jobs=0"),
        ("sector-fcrit", "freqs=2,100", "freqs"), ("sector-fcrit", "f=2", "no parameter 'f'"),
        ("sector-dt", "jobs=0", "jobs=0"), ("air", "name=../escaped", "run name"),
        ("air", "name=/an/absolute/path", "run name"), ("air", "name=", "run name"), ("air", "name=a/b", "run name"),
        ("air", "name=.hidden", "run name"),
        ("air-scale", "scales=0.1,1", "scale=0.1"), ("air-scale", "scales=0.5,2", "one scale must be 1"),
        ("air-scale", "scales=1,1", "each scale once"), ("air-scale", "rpm=5000", "no parameter 'rpm'"),
        ("air-scale", "scale=2", "no parameter 'scale'"), ("air-scale", "rpm_1x=50", "rpm_1x"),
        ("air-scale", "scales=1,1.0000001", "each scale once"), ("air-scale", "baseline=maybe", "baseline"),
        ("air-mixture", "fractions=0.01,0.03", "one fraction must be 0"),
        ("air-mixture", "fractions=0,0.5", "fractions"),
        ("air-mixture", "fractions=0,0.01,0.0100000001", "each fraction once"),
        ("air-mixture", "t_avg=0.03", "t_avg=0.03"), ("air-mixture", "write_dt=0.03", "write_dt=0.03"),
        ("air-mixture", "cells_per_radius=5", "cells_per_radius"),
        ("air-mixture", "alpha=0.01", "no parameter 'alpha'"),
        ("air-mixture", "d_p=1", "d_p"), ("air-mixture", "max_co=50", "max_co"),
        # numbers as LIGGGHTS and OpenFOAM read them: ASCII only (Python's float() takes all three)
        ("air", "rpm=5_000", "rpm=5_000: expected a number"),
        ("air", "rpm=\u0665\u0660\u0660\u0660", "expected a number"),
        ("air", "rpm=\uff15\uff10\uff10\uff10", "expected a number"), ("sector-fcrit", "freqs=2,\u0663", "freqs"),
        ("sector-fcrit", "freqs=2,2", "each frequency once"),
        ("sector-fcrit", "freqs=2.000001,2.000004", "each frequency once"),
        ("air", "rpm=" + "7" * 3600, "(3600 characters)"), ("sector", "bed=" + "x" * 3600, "(3600 characters)"),
    )

    def test_refused_before_any_work_naming_the_parameter(self):
        """In one process (the CLI's own entry, cli.main): the subprocess path is test_bare_cli's."""
        from drycoat import cli
        with tempfile.TemporaryDirectory() as d:
            for scene, args, needle in self.CASES:
                t0 = time.time()
                err = io.StringIO()
                with contextlib.redirect_stderr(err), contextlib.redirect_stdout(io.StringIO()):
                    rc = cli.main([scene, *args.split(), "--runs", d])
                self.assertEqual(rc, 2, f"{scene} {args}: {err.getvalue()}")
                self.assertIn(needle, err.getvalue(), f"{scene} {args}")
                self.assertLess(time.time() - t0, 20)
            self.assertEqual(os.listdir(d), [], "a refused run wrote something")

    def test_typed_parameters_and_existing_folder_protected(self):
        with tempfile.TemporaryDirectory() as d:
            os.makedirs(os.path.join(d, "mine"))
            write_text_atomic(os.path.join(d, "mine", "precious.txt"), "user data")
            r = allrun("air", "name=mine", runs=d)
            self.assertEqual(r.returncode, 2)
            self.assertIn("exists", r.stderr)
            self.assertEqual(read_text(os.path.join(d, "mine", "precious.txt")), "user data")


class RunNames(unittest.TestCase):
    def test_long_default_names_do_not_collide(self):
        from drycoat.runfolder import NAME_RE, default_name
        a = default_name("sector", {"freqs": "1," * 80 + "2"})
        b = default_name("sector", {"freqs": "1," * 80 + "3"})
        self.assertNotEqual(a, b)
        self.assertLessEqual(max(len(a), len(b)), 120)
        self.assertTrue(NAME_RE.fullmatch(a) and NAME_RE.fullmatch(b))
        self.assertEqual(default_name("air", {"rpm": "8000"}), "air-rpm8000")      # short names unchanged

    def test_a_folder_whose_run_is_starting_is_in_use_not_unrecorded(self):
        """Two identical commands in the same second: the second finds the folder locked but
        without its params record yet; it must say the folder is in use (it said "exists with
        no drycoat parameter record ... pass --force")."""
        with tempfile.TemporaryDirectory() as d:
            run = os.path.join(d, "busy")
            os.makedirs(run)
            holder = hold_lock(run, "pid 4343 on testhost: ./Allrun air")
            try:
                from drycoat import cli
                err = io.StringIO()
                with contextlib.redirect_stderr(err), contextlib.redirect_stdout(io.StringIO()):
                    rc = cli.main(["air", "name=busy", "--runs", d])
                self.assertEqual(rc, 2)
                self.assertIn("in use by pid 4343 on testhost", err.getvalue())
            finally:
                holder.kill()
                holder.wait()
                holder.stdout.close()


class AirCache(unittest.TestCase):
    def test_a_kept_not_converged_field_is_never_reused(self):
        """air-scale keeps a field that ended short of the criteria (flagged); the air-field
        cache that chamber-air and original-size search must skip it."""
        m = load_allrun()
        with tempfile.TemporaryDirectory() as run:
            mesh_dir, cfd_dir = os.path.join(run, "mesh"), os.path.join(run, "cfd")
            os.makedirs(mesh_dir)
            os.makedirs(cfd_dir)
            write_text_atomic(os.path.join(mesh_dir, "hybridizer.msh"), "mesh")
            mrec = m.write_record(run, m.Stage("mesh", "mesh", None, kind="mesh", identity={}),
                                  mesh_dir, ["m"], {}, 1.0)
            for status, found in (("converged", 1), ("not-converged", 0)):
                write_json_atomic(os.path.join(cfd_dir, "convergence.json"), {"status": status}, indent=None)
                m.write_record(run, m.Stage("cfd", "cfd", None, deps=["mesh"], kind="cfd", identity={"rpm": 1}),
                               cfd_dir, ["c"], {"mesh": mrec["digest"]}, 1.0)
                self.assertEqual(len(m.air_field_in(run)), found, status)


class DeclaredAirInput(unittest.TestCase):
    def test_the_reduced_chambers_air_field_is_a_stage_input(self):
        """air_field=RUN is an input of the dem stage (its cfd record's digest): a recomputed
        field changes the dem stage's inputs, so a rerun redoes it (was: the command held the
        folder name only, and a new field in the same folder was not noticed)."""
        m = load_allrun()
        from drycoat.scenes import air_input_stages
        with tempfile.TemporaryDirectory() as runs:
            run = os.path.join(runs, "field")
            mesh_dir, cfd_dir = os.path.join(run, "mesh"), os.path.join(run, "cfd")
            os.makedirs(mesh_dir)
            os.makedirs(cfd_dir)
            with open(os.path.join(mesh_dir, "hybridizer.msh"), "w") as f:
                f.write("mesh")
            mrec = m.write_record(run, m.Stage("mesh", "mesh", None, kind="mesh", identity={}), mesh_dir, ["m"], {},
                                  1.0)
            digests = []
            for text in ("first field", "recomputed field"):
                with open(os.path.join(cfd_dir, "convergence.json"), "w") as f:
                    json.dump({"status": "converged", "note": text}, f)
                m.write_record(run, m.Stage("cfd", "cfd", None, deps=["mesh"], kind="cfd", identity={"rpm": 1}),
                               cfd_dir, ["c"], {"mesh": mrec["digest"]}, 1.0)
                os.environ["DRYCOAT_RUNS"] = runs
                st = air_input_stages("field", "air_field")
                self.assertEqual(len(st), 1)
                self.assertEqual(st[0].external[0], run)
                digests.append(st[0].external[1]["digest"])
                sc = m.SCENES["reduced-chamber"]
                dem = [s for s in sc.build(dict(sc.defaults(), air_field="field")) if s.name == "dem"][0]
                self.assertEqual(dem.deps, ["air-field-1"])
            self.assertNotEqual(digests[0], digests[1])
            with self.assertRaises(Exception) as cm:
                air_input_stages("nosuch", "air_field")
            self.assertIn("air_field=nosuch", str(cm.exception))


class Resume(unittest.TestCase):
    tier = "integration"    # runs a tiny sector scene (LIGGGHTS)

    def test_resume_checks_outputs_and_parameters_compare_as_typed_values(self):
        with tempfile.TemporaryDirectory() as d:
            r = allrun(*TINY_SECTOR, "name=tiny", runs=d)
            self.assertEqual(r.returncode, 0, r.stdout + r.stderr)
            run = os.path.join(d, "tiny")
            rec = read_json(os.path.join(run, "params"))
            self.assertEqual(rec["params"]["cycles"], 1.0)
            self.assertIsInstance(rec["params"]["steps_per_contact"], int)
            # same run, parameters written differently: up to date
            again = [a.replace("cycles=1", "cycles=1.0") for a in TINY_SECTOR]
            r = allrun(*again, "name=tiny", runs=d)
            self.assertEqual(r.returncode, 0, r.stderr)
            self.assertIn("dem          up to date", r.stdout)
            self.assertIn("diagnostics  up to date", r.stdout)
            # a changed parameter: refused without --force
            r = allrun(*TINY_SECTOR[:-1], "dumps_per_cycle=8", "name=tiny", runs=d)
            self.assertEqual(r.returncode, 2)
            self.assertIn("dumps_per_cycle 4 -> 8", r.stderr)
            # a deleted output of the last stage redoes only it
            os.remove(os.path.join(run, "report", "summary.json"))
            r = allrun(*TINY_SECTOR, "name=tiny", runs=d)
            self.assertIn("dem          up to date", r.stdout)
            self.assertRegex(r.stdout, r"diagnostics  running \(its output report/summary.json is missing\)")
            self.assertTrue(os.path.exists(os.path.join(run, "report", "summary.json")))
            # a truncated dump redoes the DEM stage and the diagnostics after it
            dump = os.path.join(run, "dem", "dump.sector")
            with open(dump, "r+") as f:
                f.truncate(os.path.getsize(dump) // 2)
            r = allrun(*TINY_SECTOR, "name=tiny", runs=d)
            self.assertEqual(r.returncode, 0, r.stdout + r.stderr)
            self.assertRegex(r.stdout, r"dem          running \(its output dem/dump.sector changed size")
            self.assertRegex(r.stdout, r"diagnostics  running \(its input from dem changed\)")

    def test_a_folder_in_use_is_refused_naming_the_holder(self):
        with tempfile.TemporaryDirectory() as d:
            run = os.path.join(d, "busy")
            os.makedirs(run)
            holder = hold_lock(run, "pid 4242 on testhost: ./Allrun sector")
            try:
                write_json_atomic(os.path.join(run, "params"), {"scene": "sector", "params": {}}, indent=None)
                r = allrun(*TINY_SECTOR, "name=busy", "--force", runs=d)
                self.assertEqual(r.returncode, 2)
                self.assertIn("in use by pid 4242 on testhost", r.stderr)
            finally:
                holder.kill()
                holder.wait()


if __name__ == "__main__":
    unittest.main()
