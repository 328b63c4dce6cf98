"""Geometry: volumes against analytic values, patch and zone names, STL export, and
invalid parameters refused before meshing."""
import json
import os
import subprocess
import tempfile
import unittest

from common import ROOT

import hybridizer


class Validation(unittest.TestCase):
    def refused(self, pairs, needle):
        with self.assertRaises(hybridizer.GeometryError) as cm:
            hybridizer.validate(hybridizer.parse_params(pairs))
        self.assertIn(needle, str(cm.exception))

    def test_bad_parameters_name_the_parameter(self):
        self.refused(["blade_tip_radius=0.1"], "blade_tip_radius")
        self.refused(["blade_tip_radius=0.12"], "casing_radius")
        self.refused(["hub_radius=-0.01"], "hub_radius")
        self.refused(["pipe_diameter=0.05"], "chamber_depth")
        self.refused(["scale=0"], "scale")
        self.refused(["mesh=superfine"], "coarse")
        self.refused(["n_blades=0"], "n_blades")
        self.refused(["nonsense=1"], "unknown")
        self.refused(["zone_radius=0.09"], "zone_radius")

    def test_defaults_valid(self):
        p = hybridizer.validate(hybridizer.parse_params([]))
        self.assertEqual(p["n_blades"], 6)

    def test_command_line_refuses_before_meshing(self):
        with tempfile.TemporaryDirectory() as d:
            r = subprocess.run(["/usr/bin/python3", os.path.join(ROOT, "meshes/hybridizer.py"), "--out", d,
                                "blade_tip_radius=0.2"], capture_output=True, text=True)
            self.assertEqual(r.returncode, 2)
            self.assertIn("blade_tip_radius", r.stderr)
            self.assertEqual(os.listdir(d), [])


class Model(unittest.TestCase):
    def build(self, pairs, with_pipe=True):
        import gmsh
        gmsh.initialize()
        gmsh.option.setNumber("General.Verbosity", 1)
        try:
            return hybridizer.build(hybridizer.validate(hybridizer.parse_params(pairs)), with_pipe=with_pipe,
                                    mesh=False)
        finally:
            gmsh.finalize()

    def test_volumes_match_analytic(self):
        for scale in (1.0, 0.2):
            p = hybridizer.validate(hybridizer.parse_params([f"scale={scale}"]))
            exact = hybridizer.analytic_volumes(p)
            info = self.build([f"scale={scale}"], with_pipe=False)
            self.assertAlmostEqual(info["volumes"]["rotor_zone_fluid"] / exact["rotor_zone_fluid"], 1, places=6)
            self.assertAlmostEqual(info["volumes"]["fluid"] / exact["chamber_fluid"], 1, places=6)

    def test_pipe_volume_close_to_centreline_estimate(self):
        p = hybridizer.validate(hybridizer.parse_params([]))
        s = hybridizer.scaled(p)
        with_pipe = self.build([])["volumes"]["fluid"]
        without = self.build([], with_pipe=False)["volumes"]["fluid"]
        rp = s["pipe_diameter"] / 2
        estimate = 3.141592653589793 * rp ** 2 * hybridizer.pipe_length_outside(s)
        self.assertLess(abs((with_pipe - without) / estimate - 1), 0.08)

    def test_groups(self):
        info = self.build([])
        self.assertEqual(sorted(info["surfaces"]), ["chamber_walls", "pipe_walls", "rotor_walls"])
        self.assertTrue(all(n > 0 for n in info["surfaces"].values()))
        self.assertTrue(info["rotor_zone"] and info["stator_zone"])


class Export(unittest.TestCase):
    def test_mesh_and_stl(self):
        import meshio
        with tempfile.TemporaryDirectory() as d:
            r = subprocess.run(["/usr/bin/python3", os.path.join(ROOT, "meshes/hybridizer.py"), "--out", d,
                                "mesh=coarse"], capture_output=True, text=True)
            self.assertEqual(r.returncode, 0, r.stderr)
            g = json.load(open(os.path.join(d, "geometry.json")))
            self.assertGreater(g["cells"], 20000)
            rotor = meshio.read(os.path.join(d, "rotor.stl"))
            pts = rotor.points
            r_xy = (pts[:, 0] ** 2 + pts[:, 1] ** 2) ** 0.5
            # the rotor STL reaches the blade tips (corners slightly beyond) and no further
            self.assertAlmostEqual(r_xy.max(), (0.095 ** 2 + 0.002 ** 2) ** 0.5, places=4)
            chamber = meshio.read(os.path.join(d, "chamber.stl"))
            self.assertGreater(chamber.points[:, 2].max(), 0.04)   # pipe in front of the cover
            msh = open(os.path.join(d, "hybridizer.msh")).read(2000)
            self.assertIn("$MeshFormat\n2.2", msh)
            for name in ("rotor_zone", "stator_zone", "chamber_walls", "rotor_walls", "pipe_walls"):
                self.assertIn(f'"{name}"', msh)


if __name__ == "__main__":
    unittest.main()
