"""Geometry: volumes against analytic values, patch and zone names, STL export, the DEM's
own coarse walls, and invalid parameters refused before meshing."""
import os
import subprocess
import tempfile
import unittest

from common import ROOT

from drycoat import hybridizer
from drycoat.fileio import read_json, read_text

TIER = "integration"  # tests/list_tests.py: unit runs no Gmsh, OpenFOAM or LIGGGHTS


class Validation(unittest.TestCase):
    tier = "unit"      # no tool runs (tests/list_tests.py)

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


class Regions(unittest.TestCase):
    """The named places of the geometry record follow the geometry: at scale 0.2, 1 and 5
    and with 4, 6 and 12 blades they lie where they belong (checked against the model's
    own shape, not against the formulas that place them)."""
    VARIANTS = (["scale=0.2"], [], ["scale=5"], ["n_blades=4"], ["n_blades=12"], ["n_blades=12", "scale=0.2"],
                ["blade_start_angle_deg=17"])

    def test_named_places_in_the_air_and_zones_rotor_free(self):
        import math
        for pairs in self.VARIANTS:
            p = hybridizer.check(hybridizer.parse_params(pairs))
            s = hybridizer.scaled(p)
            reg = hybridizer.regions(p)
            for name, x in list(reg["probes"].items()) + [("pref_point", reg["pref_point"])]:
                self.assertTrue(hybridizer.in_fluid(p, x), f"{pairs}: {name} at {x} is not in the air")
            # the reference point and the blade-region probes sit midway between two blades
            for name, x in [("pref_point", reg["pref_point"])] + [
                    (n, x) for n, x in reg["probes"].items() if n.startswith("blade_region")]:
                ang = math.atan2(x[1], x[0])
                gaps = [abs((ang - a + math.pi) % (2 * math.pi) - math.pi) for a in hybridizer.blade_angles(p)]
                self.assertAlmostEqual(min(gaps), math.pi / p["n_blades"], places=9, msg=f"{pairs} {name}")
            self.assertAlmostEqual(math.hypot(*reg["pref_point"][:2]), 0.5 * (s["hub_radius"] + s["blade_tip_radius"]))
            # start zones: inside the chamber, no point in the rotor (dense sampling); a zone
            # with avoid_rotor spans the rotor and leaves it out point by point (DemWalls)
            for zname, z in reg["dem_start"].items():
                if z.get("avoid_rotor"):
                    continue
                for x in hybridizer.start_zone_samples(z, n=48):
                    self.assertTrue(hybridizer.in_fluid(p, x), f"{pairs}: start zone {zname} point {x}")
            # radial zones: contiguous from the axis to the casing, boundaries inside the blade span
            rz = reg["radial_zones"]
            self.assertEqual(rz["inner"][1], rz["middle"][0])
            self.assertEqual(rz["middle"][1], rz["blade"][0])
            self.assertAlmostEqual(rz["blade"][1], s["casing_radius"])
            self.assertTrue(s["hub_radius"] < rz["inner"][1] < rz["middle"][1] < s["blade_tip_radius"])
            # pipe ends: on the casing and on the front cover's centre
            self.assertAlmostEqual(math.hypot(*reg["pipe_inlet"]["point"][:2]), s["casing_radius"])
            self.assertEqual(reg["pipe_exit"]["point"], [0.0, 0.0, s["chamber_depth"]])

    def test_a_reference_point_in_a_blade_is_refused_before_meshing(self):
        # thick blades at 12: the old fixed 30-degree reference point would lie in blade 1
        p = hybridizer.validate(hybridizer.parse_params(["n_blades=12"]))
        import math
        r = 0.5 * (0.03 + 0.095)
        old = (r * math.cos(math.pi / 6), r * math.sin(math.pi / 6), 0.02)
        self.assertFalse(hybridizer.in_fluid(p, old))
        self.assertTrue(hybridizer.in_fluid(p, hybridizer.regions(p)["pref_point"]))

    def test_model_bounding_box_inside_the_dem_box(self):
        import gmsh
        for pairs in (["scale=0.2"], ["scale=5"]):
            p = hybridizer.check(hybridizer.parse_params(pairs))
            gmsh.initialize()
            gmsh.option.setNumber("General.Verbosity", 1)
            try:
                hybridizer.build(p, mesh=False)
                bb = gmsh.model.getBoundingBox(-1, -1)
            finally:
                gmsh.finalize()
            box = hybridizer.regions(p)["dem_box"]
            for i in range(3):
                self.assertLess(box[2 * i], bb[i], f"{pairs} axis {i}")
                self.assertGreater(box[2 * i + 1], bb[i + 3], f"{pairs} axis {i}")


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
    def test_named_places_in_cells_of_the_mesh_at_12_blades_and_scale_5(self):
        # the mesher's own check: every probe and the reference point in a cell of the mesh
        with tempfile.TemporaryDirectory() as d:
            r = subprocess.run(["/usr/bin/python3", os.path.join(ROOT, "meshes/hybridizer.py"), "--out", d,
                                "mesh=coarse", "n_blades=12", "scale=5"], capture_output=True, text=True)
            self.assertEqual(r.returncode, 0, r.stderr)
            g = read_json(os.path.join(d, "geometry.json"))
            self.assertEqual(len([n for n in g["regions"]["probes"] if n.startswith("blade_region")]), 12)
            self.assertAlmostEqual(g["regions"]["casing_radius"], 0.5)

    def test_mesh_and_stl(self):
        import meshio
        import numpy as np
        with tempfile.TemporaryDirectory() as d:
            r = subprocess.run(["/usr/bin/python3", os.path.join(ROOT, "meshes/hybridizer.py"), "--out", d,
                                "mesh=coarse"], capture_output=True, text=True)
            self.assertEqual(r.returncode, 0, r.stderr)
            g = read_json(os.path.join(d, "geometry.json"))
            self.assertGreater(g["cells"], 20000)
            # cells across the pipe: the pipe walls' triangles (return leg, z > depth) have
            # edges of about diameter / pipe_cells
            ch = meshio.read(os.path.join(d, "chamber.stl"))
            tri = ch.cells_dict["triangle"]
            c = ch.points[tri].mean(axis=1)
            sel = tri[c[:, 2] > 0.045]
            edge = np.linalg.norm(ch.points[sel[:, 0]] - ch.points[sel[:, 1]], axis=1).mean()
            across = 0.030 / edge
            print(f"\ncoarse mesh: {g['cells']} tets, {across:.1f} cells across the pipe")
            self.assertGreater(across, 0.8 * hybridizer.MESH_LEVELS["coarse"]["pipe_cells"])
            rotor = meshio.read(os.path.join(d, "rotor.stl"))
            pts = rotor.points
            r_xy = (pts[:, 0] ** 2 + pts[:, 1] ** 2) ** 0.5
            # the rotor STL reaches the blade tips (corners slightly beyond) and no further
            self.assertAlmostEqual(r_xy.max(), (0.095 ** 2 + 0.002 ** 2) ** 0.5, places=4)
            chamber = meshio.read(os.path.join(d, "chamber.stl"))
            self.assertGreater(chamber.points[:, 2].max(), 0.04)   # pipe in front of the cover
            msh = read_text(os.path.join(d, "hybridizer.msh"))[:2000]
            self.assertIn("$MeshFormat\n2.2", msh)
            for name in ("rotor_zone", "stator_zone", "chamber_walls", "rotor_walls", "pipe_walls"):
                self.assertIn(f'"{name}"', msh)


class DemWalls(unittest.TestCase):
    """The DEM's own tessellation of the model (hybridizer.write_dem_walls): far fewer
    triangles than the CFD's surface mesh, on the model's surfaces, the casing polygon within
    its sagitta bound, and the start zone 'chamber' clear of the rotor."""

    def test_coarse_walls_on_the_model(self):
        import gmsh
        import math
        import meshio
        import numpy as np
        p = hybridizer.check(hybridizer.parse_params([]))
        with tempfile.TemporaryDirectory() as d:
            gmsh.initialize(["gmsh", "-v", "0"])
            try:
                n_rot, n_ch = hybridizer.write_dem_walls(p, d, 0.5, 36)
            finally:
                gmsh.finalize()
            rotor = meshio.read(os.path.join(d, "rotor_dem.stl"))
            cham = meshio.read(os.path.join(d, "chamber_dem.stl"))
        print(f"\nDEM walls: rotor {n_rot} ({n_rot / 6:.0f} per blade with the hub), chamber + pipe {n_ch} triangles")
        self.assertLess(n_rot / 6, 150)                  # tens of triangles per blade, not hundreds
        self.assertLess(n_rot + n_ch, 5000)              # the CFD's coarse surface mesh: 14 310
        rr = np.hypot(rotor.points[:, 0], rotor.points[:, 1])
        self.assertAlmostEqual(rr.max(), math.hypot(0.095, 0.002), places=6)   # blade tip corners
        # casing: its vertices on r = R_c, every edge's midpoint within the 36-gon's sagitta
        pts, tri = cham.points, cham.cells_dict["triangle"]
        r = np.hypot(pts[:, 0], pts[:, 1])
        on_casing = (np.abs(r - 0.1) < 1e-7) & (pts[:, 2] > 1e-6) & (pts[:, 2] < 0.04 - 1e-6)
        self.assertGreater(on_casing.sum(), 36)
        on_rim = (np.abs(r - 0.1) < 1e-7) & ((np.abs(pts[:, 2]) < 1e-7) | (np.abs(pts[:, 2] - 0.04) < 1e-7))
        edges = np.vstack([tri[:, [0, 1]], tri[:, [1, 2]], tri[:, [2, 0]]])

        def sagitta(sel):
            mid = 0.5 * (pts[edges[sel, 0]] + pts[edges[sel, 1]])
            return 0.1 - np.hypot(mid[:, 0], mid[:, 1]).min()
        rim = on_rim[edges[:, 0]] & on_rim[edges[:, 1]] & (np.abs(pts[edges[:, 0], 2] - pts[edges[:, 1], 2]) < 1e-7)
        casing = (on_casing | on_rim)[edges[:, 0]] & (on_casing | on_rim)[edges[:, 1]]
        print(f"casing sagitta: circles {sagitta(rim) * 1e3:.3f} mm (36-gon: "
              f"{0.1 * (1 - math.cos(math.pi / 36)) * 1e3:.3f} mm), any casing edge {sagitta(casing) * 1e3:.3f} mm")
        self.assertLessEqual(sagitta(rim), 0.1 * (1 - math.cos(math.pi / 36)) + 1e-9)
        self.assertLess(sagitta(casing), 0.6e-3)      # interior triangles a little larger

    def test_chamber_start_zone_clear_of_the_rotor(self):
        import random
        import chamber
        p = hybridizer.check(hybridizer.parse_params([]))
        zone = hybridizer.regions(p)["dem_start"]["chamber"]
        d = 1e-3
        with tempfile.TemporaryDirectory() as tmp:
            path = os.path.join(tmp, "atoms.in")
            chamber.write_start_positions(path, 1000, d, 3, zone,
                                          lambda x: hybridizer.in_rotor(p, x, margin=1.01 * d))
            pts = [tuple(map(float, ln.split()[3:6])) for ln in read_text(path).splitlines()]
        self.assertEqual(len(pts), 1000)
        rng = random.Random(1)
        for x in rng.sample(pts, 300):
            self.assertFalse(hybridizer.in_rotor(p, x, margin=d))
            self.assertLess(x[0] ** 2 + x[1] ** 2, (0.1 - d) ** 2)
            self.assertTrue(d <= x[2] <= 0.04 - d)


if __name__ == "__main__":
    unittest.main()
