#!/usr/bin/python3
"""The thesis' straight recirculation pipe of equivalent length (ch. 5; PHYSICS.md section 4,
"Recirculation pipe"), with the air of our bent pipe's CFD field carried over to it.

The bent pipe (meshes/hybridizer.py pipe_path) is a centreline C(s), 0 <= s <= L, from the
first whole cross-section of the outlet leg to the front cover, with a cross-section frame
(t, e1, e2) carried along it by parallel transport. The straight pipe is the cylinder of the
same radius along +z from 0 to L, its cross-section frame (+z, +y, -x). A point (X, Y, Z) of
it is the bent point

    x_bent = C(Z) + Y e1(Z) - X e2(Z),

and the air there is the bent field's, in the straight frame:

    U_straight = (U.t) e_z + (U.e1) e_y - (U.e2) e_x      (U = U_bent(x_bent)).

So the two pipes have the same length, radius, air speeds and cross-section profiles; the
straight one lacks only the bends (the thesis' straight pipe of equivalent length "with the
air field of 5000 rpm"). Gravity stays -y in both: the straight pipe lies horizontal, e1 up,
as the bent pipe's outlet leg does.

Steps: a Gmsh tetrahedral cylinder (pipe_cells across the diameter) from -margin to L +
margin (margin = the pipe radius: the loop's overshoot and the upstream shift of fix
pipe/loop stay in the field) -> gmshToFoam (patch `wall`) -> the cell centres
(postProcess -func writeCellCentres) -> U sampled from the bent case at the mapped centres
(VTK's probe of the bent case's interpolated point field, the same linear interpolation fix
air/drag makes) -> 0/U. A mapped centre outside the bent mesh (at the faceted walls) takes
U = 0 and is counted.

Usage: straight_pipe.py --mesh MESH_DIR --case BENT_CFD_CASE --out DIR [pipe_cells=10]
Writes DIR/case (OpenFOAM case: constant/polyMesh, constant/transportProperties, 0/U, case.foam),
DIR/pipe.json (length, radius, frames, bulk and largest speeds, unmapped cells) and log files.
"""
import argparse
import os
import re
import shutil
import sys

from drycoat.params import Param, ParamError, ParamSet
from drycoat.fileio import (atomic_open, atomic_path, read_json, read_text, run_stage, write_json_atomic,
                            write_text_atomic)

PARAMS = ParamSet("pipe-field", [
    Param("pipe_cells", 10, "-", "tetrahedra across the straight pipe's diameter", (4, 60))])


def bent_path(mesh_dir):
    """The bent pipe (hybridizer.pipe_path) of the mesh folder's geometry."""
    from drycoat import hybridizer
    geo = read_json(os.path.join(mesh_dir, "geometry.json"))
    return hybridizer.pipe_path(geo["params"]), geo


def straight_to_bent(path, pts):
    """Bent points of straight points (N, 3) (module docstring), and each one's frame rows
    (N, 3, 3): t, e1, e2."""
    import numpy as np
    from drycoat import hybridizer
    out = np.empty((len(pts), 3))
    frames = np.empty((len(pts), 3, 3))
    L = path["length"]
    for i, (X, Y, Z) in enumerate(pts):
        s = min(max(Z, 0.0), L)
        seg = hybridizer.segment_at(path, s)
        u = Z - seg["s0"]          # beyond the ends: continued along the end segment
        out[i] = [seg["a"][k] + u * seg["t"][k] + Y * seg["e1"][k] - X * seg["e2"][k] for k in range(3)]
        frames[i] = [seg["t"], seg["e1"], seg["e2"]]
    return out, frames


def bent_to_straight_velocity(U, frames):
    """U_straight = (U.t) e_z + (U.e1) e_y - (U.e2) e_x, per point."""
    import numpy as np
    ut = np.einsum("ij,ij->i", U, frames[:, 0])
    u1 = np.einsum("ij,ij->i", U, frames[:, 1])
    u2 = np.einsum("ij,ij->i", U, frames[:, 2])
    return np.column_stack([-u2, u1, ut])


def sample_case(case, pts):
    """(U (N, 3), valid (N,)) of an OpenFOAM case's latest field at points: VTK's probe of the
    internal mesh's point field (cell-to-point, linear in each cell)."""
    import numpy as np
    import vtk
    from vtk.util import numpy_support as ns
    foam = os.path.join(case, "case.foam")
    if not os.path.exists(foam):
        write_text_atomic(foam, "")
    r = vtk.vtkOpenFOAMReader()
    r.SetFileName(foam)
    r.UpdateInformation()
    r.DisableAllPatchArrays()
    r.SetPatchArrayStatus("internalMesh", 1)
    r.CreateCellToPointOn()
    r.DecomposePolyhedraOn()
    times = r.GetTimeValues()
    r.UpdateTimeStep(times.GetValue(times.GetNumberOfTuples() - 1))
    r.Update()
    it = r.GetOutput().NewIterator()
    it.InitTraversal()
    grid = None
    while not it.IsDoneWithTraversal():
        grid = vtk.vtkUnstructuredGrid.SafeDownCast(it.GetCurrentDataObject())
        if grid:
            break
        it.GoToNextItem()
    poly = vtk.vtkPolyData()
    vp = vtk.vtkPoints()
    vp.SetData(ns.numpy_to_vtk(np.ascontiguousarray(pts, dtype=float), deep=True))
    poly.SetPoints(vp)
    probe = vtk.vtkProbeFilter()
    probe.SetInputData(poly)
    probe.SetSourceData(grid)
    probe.Update()
    o = probe.GetOutput()
    U = ns.vtk_to_numpy(o.GetPointData().GetArray("U")).astype(float)
    valid = ns.vtk_to_numpy(o.GetPointData().GetArray(probe.GetValidPointMaskArrayName())).astype(bool)
    U[~valid] = 0.0
    return U, valid


def build_mesh(out, L, rp, margin, cells):
    """Gmsh tetrahedral cylinder along z from -margin to L + margin: msh 2.2, physical
    surface `wall` (side) and `ends`, volume `pipe`."""
    import gmsh
    gmsh.initialize(["gmsh", "-v", "2"])
    try:
        gmsh.model.add("straight_pipe")
        vol = gmsh.model.occ.addCylinder(0, 0, -margin, 0, 0, L + 2 * margin, rp)
        gmsh.model.occ.synchronize()
        side, ends = [], []
        for dim, tag in gmsh.model.getBoundary([(3, vol)], oriented=False):
            com = gmsh.model.occ.getCenterOfMass(dim, tag)
            (ends if abs(com[2] + margin) < 1e-9 or abs(com[2] - L - margin) < 1e-9 else side).append(tag)
        gmsh.model.addPhysicalGroup(2, side, 1)
        gmsh.model.setPhysicalName(2, 1, "wall")
        gmsh.model.addPhysicalGroup(2, ends, 2)
        gmsh.model.setPhysicalName(2, 2, "ends")
        gmsh.model.addPhysicalGroup(3, [vol], 3)
        gmsh.model.setPhysicalName(3, 3, "pipe")
        h = 2 * rp / cells
        gmsh.option.setNumber("Mesh.MeshSizeMax", h)
        gmsh.option.setNumber("Mesh.MeshSizeMin", 0.5 * h)
        gmsh.model.mesh.generate(3)
        gmsh.option.setNumber("Mesh.MshFileVersion", 2.2)
        path = os.path.join(out, "straight_pipe.msh")
        with atomic_path(path) as tmp:
            gmsh.write(tmp)
        n = sum(len(t) for t in gmsh.model.mesh.getElements(3)[1])
    finally:
        gmsh.finalize()
    return path, n


def read_cell_centres(case):
    txt = read_text(os.path.join(case, "0", "C"))
    m = re.search(r"internalField\s+nonuniform\s+List<vector>\s*(\d+)\s*\(", txt)
    if not m:
        raise RuntimeError(f"{case}/0/C: no nonuniform cell-centre list")
    n = int(m.group(1))
    vals = re.findall(r"\(([^()]+)\)", txt[m.end():])[:n]
    import numpy as np
    return np.array([[float(v) for v in t.split()] for t in vals])


def sections(C, U, L, n=12):
    """Per slice of the pipe's length: {s_mid, cells, axial (mean U_z), cross (mean |U_x, U_y|)}:
    the axial mean is the flow rate over the area (cells of one size, so by count); it is
    constant along an incompressible pipe up to the mesh's sampling error."""
    import numpy as np
    out = []
    for k in range(n):
        lo, hi = k * L / n, (k + 1) * L / n
        m = (C[:, 2] >= lo) & (C[:, 2] < hi)
        out.append({"s_mid": 0.5 * (lo + hi), "cells": int(m.sum()), "axial": float(U[m, 2].mean()),
                    "cross": float(np.hypot(U[m, 0], U[m, 1]).mean())})
    return out


def write_U(case, U):
    with atomic_open(os.path.join(case, "0", "U")) as f:
        f.write("FoamFile\n{\n    version 2.0;\n    format ascii;\n    class volVectorField;\n    object U;\n}\n"
                "// the bent pipe's air, mapped to the straight pipe (openfoam-cases/straight_pipe.py)\n"
                "dimensions [0 1 -1 0 0 0 0];\n\n")
        f.write(f"internalField nonuniform List<vector>\n{len(U)}\n(\n")
        f.writelines(f"({u[0]:.8g} {u[1]:.8g} {u[2]:.8g})\n" for u in U)
        f.write(");\n\nboundaryField\n{\n    wall { type noSlip; }\n    ends { type zeroGradient; }\n}\n")


FOAM_HEADER = "FoamFile\n{{\n    version 2.0;\n    format ascii;\n    class dictionary;\n    object {};\n}}\n"


def make(mesh_dir, bent_case, out, p):
    import numpy as np
    from drycoat import caserunner
    path, geo = bent_path(mesh_dir)
    L, rp = path["length"], path["radius"]
    case = os.path.join(out, "case")
    if os.path.exists(case):
        shutil.rmtree(case)
    os.makedirs(os.path.join(case, "system"))
    os.makedirs(os.path.join(case, "constant"))
    os.makedirs(os.path.join(case, "0"))
    with atomic_open(os.path.join(case, "system", "controlDict")) as f:
        f.write(FOAM_HEADER.format("controlDict") + "application none;\nstartFrom latestTime;\nstartTime 0;\n"
                "stopAt endTime;\nendTime 0;\ndeltaT 1;\nwriteControl timeStep;\nwriteInterval 1;\n")
    for name, body in (("fvSchemes", "ddtSchemes {} gradSchemes {} divSchemes {} laplacianSchemes {} "
                        "interpolationSchemes { default linear; } snGradSchemes {}\n"), ("fvSolution", "")):
        with atomic_open(os.path.join(case, "system", name)) as f:
            f.write(FOAM_HEADER.format(name) + body)
    shutil.copy(os.path.join(bent_case, "constant", "transportProperties"), os.path.join(case, "constant"))
    msh, n_tets = build_mesh(out, L, rp, rp, p["pipe_cells"])
    caserunner.import_gmsh(case, msh, ["wall"], [])
    caserunner.run_app(case, ["postProcess", "-func", "writeCellCentres", "-time", "0"])
    C = read_cell_centres(case)
    xb, frames = straight_to_bent(path, C)
    Ub, valid = sample_case(bent_case, xb)
    U = bent_to_straight_velocity(Ub, frames)
    write_U(case, U)
    for fn in os.listdir(os.path.join(case, "0")):
        if fn != "U":
            os.remove(os.path.join(case, "0", fn))
    write_text_atomic(os.path.join(case, "case.foam"), "")
    inside = (C[:, 2] >= 0) & (C[:, 2] <= L)
    # bulk speed: the cells' axial velocity averaged by volume (tets of one size class: by count)
    rec = {"length_m": L, "radius_m": rp, "cells": int(len(C)), "tets_gmsh": int(n_tets),
           "unmapped_cells": int((~valid).sum()), "unmapped_fraction": float((~valid).mean()),
           "bulk_axial_speed_m_per_s": float(U[inside, 2].mean()),
           "largest_speed_m_per_s": float(np.linalg.norm(U[inside], axis=1).max()),
           "sections": sections(C, U, L),
           "bent_case": os.path.abspath(bent_case), "geometry_id": geo["geometry_id"], "params": p,
           "geometry_params": geo["params"],
           "path": path}
    write_json_atomic(os.path.join(out, "pipe.json"), rec, indent=1)
    return rec


def main(argv=None):
    ap = argparse.ArgumentParser(description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter)
    ap.add_argument("--mesh", required=True, help="mesh folder of the bent field (geometry.json)")
    ap.add_argument("--case", required=True, help="the bent pipe's CFD case (full chamber with the pipe)")
    ap.add_argument("--out", required=True)
    ap.add_argument("params", nargs="*")
    a = ap.parse_args(argv)
    try:
        p = PARAMS.parse(a.params)
        if not os.path.exists(os.path.join(a.mesh, "geometry.json")):
            raise ParamError(f"--mesh {a.mesh}: no geometry.json (not a mesh folder of ./Allrun)")
        if not os.path.isdir(os.path.join(a.case, "constant", "polyMesh")):
            raise ParamError(f"--case {a.case}: not an OpenFOAM case (no constant/polyMesh)")
        geo = read_json(os.path.join(a.mesh, "geometry.json"))
        if not geo.get("with_pipe", True) or "pipe_exit" not in geo.get("regions", {}):
            raise ParamError(f"--mesh {a.mesh}: the geometry has no recirculation pipe")
    except ParamError as e:
        print(f"straight_pipe: {e}", file=sys.stderr)
        return 2
    os.makedirs(a.out, exist_ok=True)
    rec = make(a.mesh, a.case, a.out, p)
    print(f"straight_pipe: L = {rec['length_m']:.4f} m, r = {rec['radius_m']:.4g} m, {rec['cells']} cells, bulk "
          f"{rec['bulk_axial_speed_m_per_s']:.2f} m/s, largest {rec['largest_speed_m_per_s']:.2f} m/s, "
          f"{rec['unmapped_cells']} cells outside the bent mesh ({100 * rec['unmapped_fraction']:.2f} %)")
    if rec["unmapped_fraction"] > 0.05:
        print("straight_pipe: FAILED: more than 5 % of the cells map outside the bent mesh (is the case the mesh "
              "folder's?)", file=sys.stderr)
        return 3
    return 0


if __name__ == "__main__":
    sys.exit(run_stage(main))
