#!/usr/bin/python3
"""A castellated (Cartesian, staircase) hex mesh of the hybridizer, for the solvers that need
nearly orthogonal cells (driftFluxFoam: openfoam-cases/MIXTURE.md).

The walls are the Gmsh model's own STL surfaces (meshes/hybridizer.py writes chamber.stl,
the chamber and the pipe, and rotor.stl): one geometry source for every mesh. The mesh is
snappyHexMesh's castellated stage only (no snapping, no layers): a background block of
cubes of side h = casing_radius / cells_per_radius (4 mm at scale 1 with the default 25),
refined once at the walls (h/2) and cut to the fluid side of the walls (locationInMesh: the
chamber centre probe). The MRF rotor zone is the geometry's zone cylinder (zone_radius,
from the back wall to zone_front_gap short of the front), selected by cell centre. The
cells are orthogonal but at the refinement interfaces; the price is staircase walls.

The mesh scales with the geometry: h is a fraction of the casing radius, so a scaled
device gets the same cells per length relative to its size.

Usage: castellated.py --mesh MESH_DIR --out DIR [cells_per_radius=25]
Writes DIR/constant/polyMesh (patches chamber, rotor; cell zone rotor_zone),
DIR/castellated.json (cells, hexes, non-orthogonality, checkMesh verdict, wall time) and
log.blockMesh, log.snappyHexMesh, log.checkMesh.
"""
import argparse
import os
import re
import shutil
import sys
import time

from drycoat import caserunner

from drycoat.params import Param, ParamError, ParamSet
from drycoat.fileio import atomic_open, read_bytes, read_json, read_text, run_stage, write_json_atomic

PARAMS = ParamSet("castellated-mesh", [
    Param("cells_per_radius", 25, "-", "background cubes across the casing radius (cell side casing_radius / "
          "cells_per_radius; 25 = 4 mm at scale 1), halved once at the walls", (6, 200)),
])
HEADER = "FoamFile {{ version 2.0; format ascii; class {cls}; object {obj}; }}\n"
PATCHES = ("chamber", "rotor")    # the STL surfaces' names: chamber + pipe walls, rotor walls
RECORD = "castellated.json"


def write(case, rel, cls, body):
    path = os.path.join(case, rel)
    os.makedirs(os.path.dirname(path), exist_ok=True)
    with atomic_open(path) as f:
        f.write(HEADER.format(cls=cls, obj=os.path.basename(rel)) + body + "\n")


def write_dicts(case, geo, cells_per_radius):
    """blockMeshDict, snappyHexMeshDict and a minimal controlDict/fvSchemes/fvSolution (the
    meshing tools read them) in `case`, the STL walls in constant/triSurface."""
    reg, sc = geo["regions"], geo["scaled"]
    x0, x1, y0, y1, z0, z1 = reg["dem_box"]
    h = sc["casing_radius"] / cells_per_radius
    n = [max(1, int(round((b - a) / h))) for a, b in ((x0, x1), (y0, y1), (z0, z1))]
    write(case, "system/blockMeshDict", "dictionary", f"""convertToMeters 1;
vertices ( ({x0} {y0} {z0}) ({x1} {y0} {z0}) ({x1} {y1} {z0}) ({x0} {y1} {z0})
           ({x0} {y0} {z1}) ({x1} {y0} {z1}) ({x1} {y1} {z1}) ({x0} {y1} {z1}) );
blocks ( hex (0 1 2 3 4 5 6 7) ({n[0]} {n[1]} {n[2]}) simpleGrading (1 1 1) );
boundary ( outside {{ type patch; faces ( (0 3 2 1) (4 5 6 7) (0 4 7 3) (1 2 6 5) (0 1 5 4) (3 7 6 2) ); }} );""")
    zt = sc["chamber_depth"] - sc["zone_front_gap"]
    inside = reg["probes"]["chamber_centre"]
    write(case, "system/snappyHexMeshDict", "dictionary", f"""castellatedMesh true; snap false; addLayers false;
geometry {{ chamber.stl {{ type triSurfaceMesh; name chamber; }} rotor.stl {{ type triSurfaceMesh; name rotor; }}
    zone {{ type searchableCylinder; point1 (0 0 {-0.001 * sc["casing_radius"]}); point2 (0 0 {zt}); radius {sc["zone_radius"]}; }} }}
castellatedMeshControls {{ maxLocalCells 20000000; maxGlobalCells 40000000; minRefinementCells 0; maxLoadUnbalance 0.1;
    nCellsBetweenLevels 2; features (); resolveFeatureAngle 30; refinementRegions {{}}; allowFreeStandingZoneFaces true;
    refinementSurfaces {{ chamber {{ level (1 1); patchInfo {{ type wall; }} }} rotor {{ level (1 1); patchInfo {{ type wall; }} }}
        zone {{ level (0 0); faceZone rotor_zone; cellZone rotor_zone; cellZoneInside inside; }} }}
    locationInMesh ({inside[0]} {inside[1]} {inside[2]}); }}
snapControls {{ nSmoothPatch 3; tolerance 2.0; nSolveIter 30; nRelaxIter 5; }}
addLayersControls {{ relativeSizes true; layers {{}} expansionRatio 1.0; finalLayerThickness 0.3; minThickness 0.1;
    nGrow 0; featureAngle 60; nRelaxIter 3; nSmoothSurfaceNormals 1; nSmoothNormals 3; nSmoothThickness 10;
    maxFaceThicknessRatio 0.5; maxThicknessToMedialRatio 0.3; minMedianAxisAngle 90; nBufferCellsNoExtrude 0; nLayerIter 50; }}
meshQualityControls {{ maxNonOrtho 65; maxBoundarySkewness 20; maxInternalSkewness 4; maxConcave 80; minVol 1e-13;
    minTetQuality 1e-15; minArea -1; minTwist 0.02; minDeterminant 0.001; minFaceWeight 0.05; minVolRatio 0.01;
    minTriangleTwist -1; nSmoothScale 4; errorReduction 0.75; }}
mergeTolerance 1e-6;""")  # noqa: E501  (an OpenFOAM dictionary: wrapping would change it)
    if not os.path.exists(os.path.join(case, "system/controlDict")):
        write(case, "system/controlDict", "dictionary", "application snappyHexMesh; startFrom startTime; startTime 0; "
              "stopAt endTime; endTime 1; deltaT 1; writeControl timeStep; writeInterval 1; writeFormat ascii; "
              "writePrecision 8; timeFormat general; runTimeModifiable no;")
        write(case, "system/fvSchemes", "dictionary", "ddtSchemes { default Euler; } gradSchemes { default Gauss "
              "linear; } divSchemes { default none; } laplacianSchemes { default Gauss linear corrected; } "
              "interpolationSchemes { default linear; } snGradSchemes { default corrected; }")
        write(case, "system/fvSolution", "dictionary", "solvers {} ")
    os.makedirs(os.path.join(case, "constant/triSurface"), exist_ok=True)
    return h


def copy_surfaces(mesh_dir, case):
    for f in ("chamber.stl", "rotor.stl"):
        shutil.copy(os.path.join(mesh_dir, f), os.path.join(case, "constant/triSurface", f))


def check_mesh_summary(log_text):
    """cells, hexahedra, largest and mean non-orthogonality, 'Mesh OK.' from checkMesh's log."""
    def num(pat, cast=float):
        m = re.search(pat, log_text)
        return cast(m.group(1)) if m else None
    return {"cells": num(r"(?m)^\s*cells:\s+(\d+)", int), "hexahedra": num(r"(?m)^\s*hexahedra:\s+(\d+)", int),
            "non_orthogonality_max_deg": num(r"Mesh non-orthogonality Max: ([0-9.eE+-]+)"),
            "non_orthogonality_mean_deg": num(r"Mesh non-orthogonality Max: \S+ average: ([0-9.eE+-]+)"),
            "checkMesh_ok": "Mesh OK." in log_text}


def foam_body(path):
    """An ascii OpenFOAM mesh file without its comments and FoamFile header."""
    text = re.sub(r"(?s)/\*.*?\*/", "", read_text(path, errors="replace"))
    return re.sub(r"(?s)FoamFile\s*\{.*?\}", "", re.sub(r"//.*", "", text))


def rotor_faces_outside_zone(case, zone="rotor_zone", patch="rotor"):
    """Faces of the rotor patch whose cell is not in the MRF zone (recorded). MRF gives the
    patch's faces in the zone the rotor's speed and leaves the others at rest: at 25 cells
    per radius 34 of 11 650 (cells beside the staircase blade tips whose centres lie beyond
    the zone's 96.5 mm), at 15 and 18 none. Widening the zone to take them in brings its edge
    to the casing and the outlet port, and the solver stops (adjustPhi), measured at 15 cells
    per radius with 98.3 mm. Returns (outside, total)."""
    pm = os.path.join(case, "constant", "polyMesh")
    b = read_text(os.path.join(pm, "boundary"))
    m = re.search(patch + r"\s*\{[^}]*?nFaces\s+(\d+);[^}]*?startFace\s+(\d+);", b)
    if not m:
        raise caserunner.FoamError(f"no patch {patch} in {pm}/boundary")
    n, start = int(m.group(1)), int(m.group(2))
    owner_text = foam_body(os.path.join(pm, "owner"))
    i = owner_text.index("(")
    owner = owner_text[i + 1:owner_text.rindex(")")].split()
    zones = foam_body(os.path.join(pm, "cellZones"))
    zm = re.search(zone + r"\s*\{.*?cellLabels\s+List<label>\s+(\d+)\s*\((.*?)\)", zones, re.S)
    if not zm:
        raise caserunner.FoamError(f"no cell zone {zone} in {pm}/cellZones")
    in_zone = set(zm.group(2).split())
    outside = sum(1 for f in range(start, start + n) if owner[f] not in in_zone)
    return outside, n


def make(mesh_dir, out, cells_per_radius):
    """The castellated mesh of the geometry in mesh_dir, in out/constant/polyMesh."""
    geo = read_json(os.path.join(mesh_dir, "geometry.json"))
    t0 = time.time()
    h = write_dicts(out, geo, cells_per_radius)
    copy_surfaces(mesh_dir, out)
    caserunner.run_app(out, ["blockMesh"])
    caserunner.run_app(out, ["snappyHexMesh", "-overwrite"])
    caserunner.run_app(out, ["checkMesh"], check=False)
    rec = check_mesh_summary(read_text(os.path.join(out, "log.checkMesh"), errors="replace"))
    b = read_text(os.path.join(out, "constant/polyMesh/boundary"))
    missing = [pt for pt in PATCHES if not re.search(pt + r"\s*\{\s*type\s+wall;", b)]
    if missing:
        raise caserunner.FoamError(f"snappyHexMesh made no wall patch {missing}: check the STL surfaces of {mesh_dir}")
    if b"rotor_zone" not in read_bytes(os.path.join(out, "constant/polyMesh/cellZones")):
        raise caserunner.FoamError("snappyHexMesh made no cell zone rotor_zone")
    outside, total = rotor_faces_outside_zone(out)
    rec.update(rotor_faces=total, rotor_faces_outside_zone=outside)
    if not rec["checkMesh_ok"]:
        raise caserunner.FoamError(f"checkMesh fails the castellated mesh: see {os.path.join(out, 'log.checkMesh')}")
    rec.update(cell_size_m=h, cells_per_radius=cells_per_radius, geometry_id=geo["geometry_id"],
               mesh_dir=os.path.abspath(mesh_dir), wall_s=time.time() - t0)
    write_json_atomic(os.path.join(out, RECORD), rec, indent=1)
    return rec


def main(argv=None):
    ap = argparse.ArgumentParser(description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter)
    ap.add_argument("--mesh", required=True, help="folder written by meshes/hybridizer.py")
    ap.add_argument("--out", required=True)
    ap.add_argument("params", nargs="*")
    a = ap.parse_args(argv)
    try:
        p = PARAMS.parse(a.params)
    except ParamError as e:
        print(f"castellated: {e}", file=sys.stderr)
        return 2
    if not os.path.exists(os.path.join(a.mesh, "geometry.json")):
        print(f"castellated: {a.mesh} has no geometry.json: give a folder written by meshes/hybridizer.py",
              file=sys.stderr)
        return 2
    if os.path.exists(a.out):
        shutil.rmtree(a.out)
    os.makedirs(a.out)
    try:
        rec = make(a.mesh, os.path.abspath(a.out), p["cells_per_radius"])
    except caserunner.FoamError as e:
        print(f"castellated: {e}", file=sys.stderr)
        return 3
    print(f"castellated: {rec['cells']} cells ({rec['hexahedra']} hexahedra) of {rec['cell_size_m'] * 1e3:.3g} mm, "
          f"non-orthogonality {rec['non_orthogonality_max_deg']} deg max, {rec['non_orthogonality_mean_deg']} mean; "
          f"{rec['wall_s']:.0f} s")
    return 0


if __name__ == "__main__":
    sys.exit(run_stage(main))
