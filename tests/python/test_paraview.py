"""ParaView in the loop: a scene's view (view/view.py) renders headless with pvbatch, the
image is not blank and shows what it should (the particles in their colour map, the
walls), and the objects it loaded have the sizes of the run's outputs."""
import os
import subprocess
import tempfile
import unittest

from common import ROOT
import render_view       # postprocess/ (common puts the stage folders on the path)
from drycoat.fileio import read_json, write_text_atomic

TIER = "integration"  # tests/list_tests.py: unit runs no Gmsh, OpenFOAM or LIGGGHTS

BACKGROUND = (0.32, 0.34, 0.43)


def image_stats(png):
    """(share of pixels unlike the background, number of pixels in a colour map's colours:
    saturated, or near black -- the translucent walls are light grey, the background
    blue-grey). The colour bar and the title (top right, top left) are left out."""
    import matplotlib.image as mpimg
    import numpy as np
    im = mpimg.imread(png)[:, :, :3]
    differs = np.abs(im - np.array(BACKGROUND)).max(axis=2) > 0.1
    sat = im.max(axis=2) - im.min(axis=2)
    mapped = differs & ((sat > 0.15) | (im.max(axis=2) < 0.15))
    h, w = mapped.shape
    mapped[:, int(0.85 * w):] = False
    mapped[:int(0.05 * h), :] = False
    return differs.mean(), int(mapped.sum())


class SectorView(unittest.TestCase):
    def test_view_renders_the_particles_and_the_walls(self):
        with tempfile.TemporaryDirectory() as d:
            r = subprocess.run([os.path.join(ROOT, "Allrun"), "sector", "n_scale=0.05", "f=5", "cycles=1",
                                "settle=0.02", "steps_per_contact=5", "dumps_per_cycle=8", "name=v", "--runs", d],
                               capture_output=True, text=True, timeout=900)
            self.assertEqual(r.returncode, 0, r.stdout + r.stderr)
            run = os.path.join(d, "v")
            self.assertIn(f"ParaView: cd {run}/view && paraview --state=view.pvsm", r.stdout)
            self.assertTrue(os.path.getsize(os.path.join(run, "view", "view.png")) > 10000)
            png = os.path.join(d, "again.png")
            rc, out = render_view.render(os.path.join(run, "view", "view.py"), png)
            self.assertEqual(rc, 0, out[-2000:])
            n = read_json(os.path.join(run, "dem", "sector.json"))["n_particles"]
            lines = {ln.split(":")[1].strip(): ln for ln in out.splitlines()
                     if ln.startswith("view:") and ln.count(":") > 1}
            self.assertIn(f"particles: {n} points", out)
            self.assertRegex(out, r"view: walls walls.pvd: [1-9][0-9]* points")
            differs, warm = image_stats(png)
            print(f"\nsector view: {100 * differs:.1f} % of the pixels drawn, {warm} particle-coloured pixels; {lines}")
            self.assertGreater(differs, 0.005)      # not blank
            self.assertGreater(warm, 5 * n)          # the discs, in their colour map (several pixels each)
            # the state file the README tells users to open loads and shows the same objects, also
            # from a copy of the run folder whose original is gone (its paths are relative)
            import shutil
            moved = os.path.join(d, "moved")
            shutil.copytree(run, moved)
            shutil.rmtree(run)
            loader = os.path.join(moved, "view", "load_state.py")     # pvbatch runs in the view folder
            write_text_atomic(loader, "import os\nfrom paraview.simple import *\n"
                "LoadState('view.pvsm')\n"
                "v = GetActiveViewOrCreate('RenderView')\nv.ViewSize = [1000, 800]\n"
                "print('state sources:', len(GetSources()))\n"
                "SaveScreenshot(os.environ['DRYCOAT_SCREENSHOT'], v, ImageResolution=[1000, 800])\n")
            png2 = os.path.join(d, "from_state.png")
            rc, out2 = render_view.render(loader, png2)
            self.assertEqual(rc, 0, out2[-2000:])
            self.assertRegex(out2, r"state sources: [1-9]")
            differs2, warm2 = image_stats(png2)
            self.assertGreater(warm2, 5 * n, "the state file's view lacks the particles")


if __name__ == "__main__":
    unittest.main()
