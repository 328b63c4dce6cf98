"""The mixture route's known obstacle, kept measured (openfoam-cases/MIXTURE.md): Debian's
OpenFOAM v1912 interFoam and driftFluxFoam diverge on non-orthogonal meshes (the shipped
damBreak tutorial sheared by 14 deg; a sheared lid-driven box) while they run on the
orthogonal originals and pimpleFoam runs on the sheared box; the single-phase
buoyantBoussinesqPimpleFoam, which also rebuilds the cell velocity from the face fluxes,
diverges there as driftFluxFoam does. This test fails on the day an
installed OpenFOAM runs the sheared cases: then the drift-flux cases can be built on
drycoat's meshes and MIXTURE.md must be rewritten."""
import os
import subprocess
import tempfile
import unittest

from common import ROOT
from drycoat.fileio import read_json

TIER = "integration"  # tests/list_tests.py: unit runs no Gmsh, OpenFOAM or LIGGGHTS


class DriftProbe(unittest.TestCase):
    def test_p_rgh_solvers_need_orthogonal_meshes_here(self):
        with tempfile.TemporaryDirectory() as tmp:
            out = os.path.join(tmp, "probe")
            r = subprocess.run(["/usr/bin/python3", os.path.join(ROOT, "openfoam-cases/drift_probe.py"), "--out", out,
                                "--steps", "20"], capture_output=True, text=True, timeout=600)
            self.assertEqual(r.returncode, 0, r.stdout + r.stderr)
            rows = {x["case"]: x for x in read_json(os.path.join(out, "probe.json"))}
        print("\n" + r.stdout)
        for case in ("damBreak", "lid-driftFluxFoam", "lid-pimpleFoam-sheared", "lid-buoyantBoussinesqPimpleFoam"):
            self.assertEqual(rows[case]["verdict"], "stable", rows[case])
            self.assertLess(max(rows[case]["max_courant_per_step"]), 1.0)
        # the single-phase p_rgh solver too: the defect is not in the multiphase parts
        for case in ("damBreak-sheared", "lid-driftFluxFoam-sheared", "lid-buoyantBoussinesqPimpleFoam-sheared"):
            self.assertTrue(rows[case]["checkMesh_ok"])
            self.assertGreater(rows[case]["non_orthogonality_max_deg"], 10)
            self.assertTrue(rows[case]["verdict"].startswith("DIVERGED"), rows[case])


if __name__ == "__main__":
    unittest.main()
