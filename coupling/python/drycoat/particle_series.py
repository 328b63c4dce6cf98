"""Time series for ParaView: one VTK unstructured-grid file per frame and a .pvd
collection naming each file with its time (ParaView's native time-series format).
ParticleSeries: vertex cells, the particles' positions are the points (so they move in
ParaView); add_surface: triangles (moving walls)."""
import os
from xml.sax.saxutils import quoteattr
from drycoat.fileio import atomic_open, atomic_path


class ParticleSeries:
    def __init__(self, base):
        """base: path without extension; writes base.pvd and base/<name>_NNNNN.vtu."""
        self.base = base
        self.dir = base
        os.makedirs(self.dir, exist_ok=True)
        self.entries = []

    def add(self, t, points, point_data):
        import numpy as np
        n = len(points)
        cells = [("vertex", np.arange(n).reshape(-1, 1))] if n else [("vertex", np.zeros((0, 1), dtype=int))]
        self._write(t, points, cells, point_data)

    def add_surface(self, t, points, triangles):
        self._write(t, points, [("triangle", triangles)], {})

    def _write(self, t, points, cells, point_data):
        import meshio
        import numpy as np
        name = f"{os.path.basename(self.base)}_{len(self.entries):05d}.vtu"
        with atomic_path(os.path.join(self.dir, name)) as tmp:
            meshio.write(tmp, meshio.Mesh(np.asarray(points, float), cells, point_data=point_data))
        self.entries.append((t, os.path.join(os.path.basename(self.dir), name)))

    def close(self):
        with atomic_open(self.base + ".pvd") as f:
            f.write('<?xml version="1.0"?>\n<VTKFile type="Collection" version="0.1">\n<Collection>\n')
            for t, rel in self.entries:
                f.write(f'  <DataSet timestep="{t:.9g}" part="0" file={quoteattr(rel)}/>\n')
            f.write("</Collection>\n</VTKFile>\n")
        return self.base + ".pvd"
