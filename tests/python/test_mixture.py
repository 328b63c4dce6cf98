"""The mixture (drift-flux) case in CI (about a minute on 2 cores): a castellated mesh of the
coarse hybridizer, the air alone spun up for a few dozen steps, then 10 % silicon started
from it and the air alone continued from it for as long. It must run stably with the
particle fraction bounded and the particle volume int(alpha dV) conserved (the device is
closed), take the Stokes settling velocity of the particles, and -- a check independent of
the solver's code -- the homogeneous mixture must behave as a fluid of density rho_m: the
same velocities as the air alone started from the same field, with a pressure range larger
by rho_m / rho_air (dimensional analysis of the incompressible momentum equation at high
Reynolds number; the slip, gravity-driven here, is 1e-3 of the flow's speeds). The study
report must be written; a mesh too coarse for the MRF zone is refused with its cause."""
import math
import os
import re
import shutil
import subprocess
import tempfile
import unittest

from common import ROOT
from drycoat.fileio import read_json, read_text

TIER = "integration"  # tests/list_tests.py: unit runs no Gmsh, OpenFOAM or LIGGGHTS
SERIAL = True  # a CFD case on both cores

PY = "/usr/bin/python3"
MIX = os.path.join(ROOT, "openfoam-cases", "mixture.py")
CAST = os.path.join(ROOT, "openfoam-cases", "castellated.py")


def run(*args):
    return subprocess.run([PY] + list(args), capture_output=True, text=True, timeout=1200)


class MixtureSmoke(unittest.TestCase):
    @classmethod
    def setUpClass(cls):
        cls.tmp = tempfile.mkdtemp(prefix="drycoat-mixture-")
        t = lambda *p: os.path.join(cls.tmp, *p)  # noqa: E731
        cls.t = staticmethod(t)
        r = run(os.path.join(ROOT, "meshes/hybridizer.py"), "--out", t("mesh"), "mesh=coarse")
        assert r.returncode == 0, r.stderr
        cls.cast = run(CAST, "--mesh", t("mesh"), "--out", t("cmesh"), "cells_per_radius=15")
        assert cls.cast.returncode == 0, cls.cast.stdout + cls.cast.stderr
        # steady_tol 0.5: a run of a few dozen steps is judged for stability and mass, not steadiness
        common = ["--cmesh", t("cmesh"), "--mesh", t("mesh"), "--keep-unsteady", "write_dt=0.0004", "t_avg=0.0004",
                  "steady_tol=0.5",
                  "nprocs=2"]
        cls.spin = run(MIX, "--case", t("spin"), *common, "alpha=0", "t_end=0.0008")
        cls.air = run(MIX, "--case", t("air"), "--init", t("spin"), *common, "alpha=0", "t_end=0.0016")
        cls.mix = run(MIX, "--case", t("mix"), "--init", t("spin"), *common, "alpha=0.1", "t_end=0.0016")
        cls.res = {k: read_json(t(k, "mixture.json")) for k in ("spin", "air", "mix")}

    @classmethod
    def tearDownClass(cls):
        shutil.rmtree(cls.tmp, ignore_errors=True)

    def test_runs_stably_bounded_and_conserves_particle_volume(self):
        for k, r in (("spin", self.spin), ("air", self.air), ("mix", self.mix)):
            self.assertEqual(r.returncode, 0, k + r.stdout[-1500:] + r.stderr[-1500:])
            self.assertIn(self.res[k]["status"], ("steady", "not-steady"), self.res[k])
            self.assertLess(self.res[k]["courant_max"], 2.0 * 1.05)      # max_co 2 kept by the adjustable step
        m = self.res["mix"]
        self.assertTrue(m["bounded"])
        self.assertGreater(m["alpha_min"], 0.1 * (1 - 1e-3))           # 10 % stays 10 % within 0.1 %
        self.assertLess(m["alpha_max"], 0.1 * (1 + 1e-3))
        self.assertLess(m["mass_drift_rel"], 1e-6)                     # closed device: int(alpha dV) kept
        # the particle volume is alpha x the mesh's fluid volume (checkMesh's total)
        log = read_text(self.t("cmesh", "log.checkMesh"))
        vol = float(re.search(r"Total volume = ([0-9.eE+-]+?)\.?\s", log).group(1))
        self.assertAlmostEqual(m["particle_volume_m3"]["first"] / vol, 0.1, delta=1e-6)
        self.assertEqual(m["t_start"], 0.0008)

    def test_the_solver_drifts_the_particles_as_the_asm_says(self):
        # the algebraic-slip drift of the particles relative to the mixture (Manninen et al.
        # 1996): U_dm = (1 - alpha) (rho_air / rho_m) v_pq, v_pq = tau_p g, tau_p = rho_p d^2 /
        # (18 mu_air): straight down at 1.30e-4 m/s for 20 um silicon at 10 % in air; the
        # solver's own Udm field at the probes (alpha there within 0.1 % of 0.1)
        from drycoat import caserunner
        tau = 2330 * 20e-6 ** 2 / (18 * 1.2 * 1.5e-5)
        self.assertAlmostEqual(tau, 2.877e-3, delta=1e-6)
        rho_m = 0.1 * 2330 + 0.9 * 1.2
        expect = 0.9 * 1.2 / rho_m * tau * 9.81
        _, udm = caserunner.read_probes(self.t("mix"), "Udm", vectors=True)
        for u in udm[-1]:
            self.assertAlmostEqual(u[1] / -expect, 1.0, delta=2e-3)
            self.assertLess(math.hypot(u[0], u[2]), 1e-3 * expect)

    def test_a_homogeneous_mixture_is_a_fluid_of_density_rho_m(self):
        import mixture_study
        rows = {}
        for k in ("air", "mix"):
            c = mixture_study.load(self.t(k))
            rows[k] = mixture_study.summarise(c)
        for q in ("speed_blade", "speed_centre", "speed_pipe"):
            self.assertAlmostEqual(rows["mix"][q] / rows["air"][q], 1.0, delta=0.02, msg=q)
        rho_ratio = (0.1 * 2330 + 0.9 * 1.2) / 1.2
        self.assertAlmostEqual(rows["mix"]["p_range"] / rows["air"]["p_range"] / rho_ratio, 1.0, delta=0.03)

    def test_the_study_report(self):
        out = self.t("report")
        r = run(os.path.join(ROOT, "postprocess/mixture_study.py"), "--out", out, self.t("air"), self.t("mix"))
        self.assertIn(r.returncode, (0, 4), r.stdout + r.stderr)     # 4: flagged not steady (a short run)
        for f in ("mixture_table.csv", "mixture.md", "profiles.png", "probes.png"):
            self.assertGreater(os.path.getsize(os.path.join(out, f)), 100, f)
        self.assertIn("| 0.1 | 234.1 |", read_text(os.path.join(out, "mixture.md")))

    def test_particles_take_the_mixture_velocity_with_the_air_properties(self):
        # the DEM chamber scene's input on the mixture case: fix air/drag reads the castellated
        # field and the air's (continuous phase's) rho and mu, not the particles' rho that comes
        # first in the two-phase transportProperties; light particles released at rest in the
        # gap in front of the blades swirl with the mixture (+z) within 0.45 ms
        from drycoat import airflow
        import chamber
        from common import liggghts
        air = airflow.case_air(self.t("mix"))
        self.assertEqual((air["rho"], air["nu"]), (1.2, 1.5e-5))
        chamber.check_field_finished(self.t("mix"))   # steady: accepted (a not-steady one is refused)
        out = self.t("dem")
        os.makedirs(out)
        geo = read_json(self.t("mesh", "geometry.json"))
        p = chamber.parse_params(["n=100", "dt=9e-8", "drag=1", "start=front_gap"])
        path = chamber.prepare(out, p, geo, air, self.t("mesh"), self.t("mix"), 5000, 5000)
        r = liggghts(path, {}, nprocs=1, cwd=out)
        self.assertRegex(r.stdout, r"rho_g 1\.20*, mu_g 0\.0000180* \(from the case\)")
        from test_air_smoke import read_last_frame
        frame = read_last_frame(os.path.join(out, "dump.chamber"))
        self.assertEqual(len(frame), 100, "particles lost")
        vt = [(x * vy - y * vx) / math.hypot(x, y) for x, y, z, vx, vy, vz in frame.values()]
        print(f"\nmean swirl after 0.45 ms in the mixture field: {sum(vt) / len(vt):.3f} m/s")
        self.assertGreater(sum(vt) / len(vt), 0.1)

    def test_bad_input_and_a_too_coarse_mesh_are_refused_with_the_cause(self):
        r = run(MIX, "--cmesh", self.t("cmesh"), "--mesh", self.t("mesh"), "--case", self.t("bad"), "t_end=0.001",
                "t_avg=0.0005", "write_dt=0.0003")
        self.assertEqual(r.returncode, 2)
        self.assertIn("write_dt=0.0003", r.stderr)
        self.assertFalse(os.path.exists(self.t("bad")))
        r = run(CAST, "--mesh", self.t("mesh"), "--out", self.t("cm12"), "cells_per_radius=12")
        self.assertEqual(r.returncode, 0, r.stderr)
        r = run(MIX, "--cmesh", self.t("cm12"), "--mesh", self.t("mesh"), "--case", self.t("coarse"),
                "t_end=0.0004", "write_dt=0.0002", "t_avg=0.0002", "nprocs=1")
        self.assertEqual(r.returncode, 3)
        self.assertIn("cells_per_radius", r.stdout + r.stderr)


if __name__ == "__main__":
    unittest.main()
