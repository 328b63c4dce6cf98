#!/usr/bin/python3
"""Parametric Gmsh (OpenCASCADE) model of the Nara hybridizer -- the one geometry source.

The same model gives the CFD mesh (Gmsh MSH 2.2, read by gmshToFoam) and the DEM walls
(STL of the rotor and of the chamber + pipe, written with meshio), so field and walls
cannot disagree.

Geometry (SPEC.md section 1; exact dimensions are not published, these are the
project's defaults, every one a parameter, all lengths in metres and multiplied by
`scale`):

  * chamber: cylinder of radius `casing_radius` (0.100), axis z, from z = 0 (back
    cover) to z = `chamber_depth` (0.040, front cover); gravity is -y.
  * rotor: hub cylinder of radius `hub_radius` (0.030) and `n_blades` (6) radial
    blades (flat plates of `blade_thickness`) reaching `blade_tip_radius` (0.095);
    blade k lies along the angle `blade_start_angle_deg` + k*360/n about +z.
    The rotor rotates about +z for positive rpm, so at the top of the chamber
    (+y) the air moves towards -x.
  * recirculation pipe (inner diameter `pipe_diameter`, 0.030): leaves the top of the
    casing tangentially towards -x (outlet port), turns towards the front (+z), runs
    back to the axis in front of the chamber and enters the centre of the front cover
    along -z. Elbows are spheres of the pipe radius.
  * rotor zone (MRF cell zone): cylinder of radius `zone_radius` from the back cover
    to `zone_front_gap` before the front cover, minus a recess of radius
    `zone_recess_radius` in front of the hub, so that the zone boundary stays away
    from the pipe's exit into the chamber.

Usage: hybridizer.py --out DIR [key=value ...]   (see --help for the parameters)
"""
import argparse
import json
import math
import os
import sys

# ----------------------------------------------------------------------------------
# Parameters: one home, one set of checks.
# ----------------------------------------------------------------------------------
DEFAULTS = {
    "scale": 1.0,
    "casing_radius": 0.100,
    "chamber_depth": 0.040,
    "blade_tip_radius": 0.095,
    "hub_radius": 0.030,
    "n_blades": 6,
    "blade_thickness": 0.004,
    "blade_axial_gap": 0.003,
    "blade_start_angle_deg": 0.0,
    "hub_front_gap": 0.012,
    "pipe_diameter": 0.030,
    "outlet_length": 0.050,
    "pipe_front_offset": 0.060,
    "zone_radius": 0.0965,
    "zone_front_gap": 0.0015,
    "zone_recess_radius": 0.022,
    "mesh": "coarse",
}

# Mesh size levels: background cell size and the finer size near the rotor, as
# fractions of the casing radius (so they scale with the geometry).
MESH_LEVELS = {
    "coarse": {"size": 0.100, "rotor_size": 0.056},
    "medium": {"size": 0.050, "rotor_size": 0.028},
    "fine": {"size": 0.038, "rotor_size": 0.021},
}

LENGTHS = [k for k in DEFAULTS if k not in ("scale", "n_blades", "blade_start_angle_deg", "mesh")]


class GeometryError(ValueError):
    """Invalid geometry parameter; the message names the parameter and its accepted range."""


def parse_params(pairs):
    """key=value strings -> full parameter dict (unscaled), with type conversion."""
    p = dict(DEFAULTS)
    for item in pairs:
        if "=" not in item:
            raise GeometryError(f"'{item}': expected key=value")
        k, v = item.split("=", 1)
        if k not in DEFAULTS:
            raise GeometryError(f"unknown geometry parameter '{k}'; known: {', '.join(sorted(DEFAULTS))}")
        if k == "mesh":
            p[k] = v
        elif k == "n_blades":
            try:
                p[k] = int(v)
            except ValueError:
                raise GeometryError(f"n_blades={v}: must be an integer in [1, 24]")
        else:
            try:
                p[k] = float(v)
            except ValueError:
                raise GeometryError(f"{k}={v}: must be a number")
    return p


def validate(p):
    """Refuse invalid geometry before any meshing. Raises GeometryError."""
    def need(cond, msg):
        if not cond:
            raise GeometryError(msg)

    need(p["mesh"] in MESH_LEVELS, f"mesh={p['mesh']}: accepted values are {', '.join(MESH_LEVELS)}")
    need(0.01 <= p["scale"] <= 100, f"scale={p['scale']}: accepted range is [0.01, 100]")
    for k in LENGTHS:
        need(p[k] > 0 and math.isfinite(p[k]), f"{k}={p[k]}: must be a positive length (m)")
    need(1 <= p["n_blades"] <= 24, f"n_blades={p['n_blades']}: accepted range is [1, 24]")
    Rc, Rt, Rh, D = p["casing_radius"], p["blade_tip_radius"], p["hub_radius"], p["chamber_depth"]
    need(Rt < Rc, f"blade_tip_radius={Rt}: must be smaller than casing_radius={Rc}")
    need(Rh < Rt, f"hub_radius={Rh}: must be smaller than blade_tip_radius={Rt}")
    need(Rt < p["zone_radius"] < Rc,
         f"zone_radius={p['zone_radius']}: must lie between blade_tip_radius={Rt} and casing_radius={Rc}")
    need(p["pipe_diameter"] < D,
         f"pipe_diameter={p['pipe_diameter']}: must be smaller than chamber_depth={D}")
    need(p["pipe_diameter"] < Rc - Rh,
         f"pipe_diameter={p['pipe_diameter']}: must be smaller than casing_radius - hub_radius={Rc - Rh:.4g}")
    need(2 * p["blade_axial_gap"] < D,
         f"blade_axial_gap={p['blade_axial_gap']}: must be smaller than chamber_depth/2={D / 2}")
    need(p["blade_axial_gap"] < p["hub_front_gap"] < D - p["blade_axial_gap"],
         f"hub_front_gap={p['hub_front_gap']}: must lie between blade_axial_gap and chamber_depth - blade_axial_gap")
    need(p["zone_front_gap"] < p["blade_axial_gap"],
         f"zone_front_gap={p['zone_front_gap']}: must be smaller than blade_axial_gap={p['blade_axial_gap']} "
         "(the blades must lie inside the rotor zone)")
    rp = p["pipe_diameter"] / 2
    need(rp < p["zone_recess_radius"] < Rh,
         f"zone_recess_radius={p['zone_recess_radius']}: must lie between the pipe radius {rp} and hub_radius={Rh}")
    need(p["n_blades"] * p["blade_thickness"] < 2 * math.pi * Rh,
         f"blade_thickness={p['blade_thickness']}: {p['n_blades']} blades do not fit around the hub")
    need(p["blade_thickness"] < Rh, f"blade_thickness={p['blade_thickness']}: must be smaller than hub_radius={Rh}")
    need(p["outlet_length"] > rp, f"outlet_length={p['outlet_length']}: must exceed the pipe radius {rp}")
    need(p["pipe_front_offset"] > 2 * rp, f"pipe_front_offset={p['pipe_front_offset']}: must exceed the pipe diameter")
    return p


def scaled(p):
    """Lengths multiplied by scale (the 0.2x / 5x study keeps the shape)."""
    s = dict(p)
    for k in LENGTHS:
        s[k] = p[k] * p["scale"]
    return s


# ----------------------------------------------------------------------------------
# Analytic values (for tests and for the run record)
# ----------------------------------------------------------------------------------
def blade_area_outside_hub(Rh, Rt, tb):
    """Area (z-section) of one flat blade of width tb between the hub circle and r=Rt's
    chord x = Rt (blade end is flat at x = Rt)."""
    h = tb / 2
    # integral over y in [-h, h] of (Rt - sqrt(Rh^2 - y^2))
    seg = h * math.sqrt(Rh * Rh - h * h) + Rh * Rh * math.asin(h / Rh)  # int sqrt(Rh^2-y^2) dy over [-h,h]
    return 2 * h * Rt - seg


def analytic_volumes(p):
    """Exact volumes (m^3, scaled) of the rotor solid and the rotor zone's fluid."""
    s = scaled(p)
    Rh, Rt, tb, D = s["hub_radius"], s["blade_tip_radius"], s["blade_thickness"], s["chamber_depth"]
    g = s["blade_axial_gap"]
    hub_len = D - s["hub_front_gap"] - g
    blade_len = D - 2 * g
    # blades are buried in the hub over its length and stand free in front of it
    box_area = (Rt - (Rh - 0.5 * tb)) * tb
    blade = blade_area_outside_hub(Rh, Rt, tb) * hub_len + box_area * (blade_len - hub_len)
    rotor = math.pi * Rh ** 2 * hub_len + s["n_blades"] * blade
    recess_depth = s["hub_front_gap"] - s["zone_front_gap"] - recess_gap(s)
    zone = math.pi * s["zone_radius"] ** 2 * (D - s["zone_front_gap"]) \
        - math.pi * s["zone_recess_radius"] ** 2 * recess_depth
    chamber = math.pi * s["casing_radius"] ** 2 * D
    return {"rotor_solid": rotor, "rotor_zone_fluid": zone - rotor, "chamber_fluid": chamber - rotor}


def recess_gap(s):
    """Axial layer of rotor zone kept in front of the hub face (so the whole hub face
    rotates with the zone)."""
    return 0.25 * s["hub_front_gap"]


def pipe_centreline(s):
    """Points of the recirculation pipe's centreline (outside part and stubs inside)."""
    Rc, D = s["casing_radius"], s["chamber_depth"]
    rp = s["pipe_diameter"] / 2
    yc = Rc - 1.2 * rp              # slightly inside the tangent, so surfaces cross cleanly
    zc = D / 2
    x1 = -(Rc + s["outlet_length"])
    zf = D + s["pipe_front_offset"]
    return [(0.0, yc, zc), (x1, yc, zc), (x1, yc, zf), (0.0, 0.0, zf), (0.0, 0.0, D - 0.5 * rp)]


def pipe_length_outside(s):
    """Centreline length of the pipe outside the chamber (analytic), m."""
    pts = pipe_centreline(s)
    Rc = s["casing_radius"]
    yc = pts[0][1]
    x_exit = -math.sqrt(Rc * Rc - yc * yc)        # centreline leaves the casing here
    L = abs(pts[1][0] - x_exit)
    L += math.dist(pts[1], pts[2]) + math.dist(pts[2], pts[3])
    L += pts[3][2] - s["chamber_depth"]
    return L


# ----------------------------------------------------------------------------------
# Model
# ----------------------------------------------------------------------------------
def build(p, with_pipe=True, mesh=True, verbose=False):
    """Build the OCC model in the current gmsh session; returns dict of tags/volumes.

    p: validated, unscaled parameters."""
    import gmsh
    s = scaled(p)
    occ = gmsh.model.occ
    Rc, Rt, Rh, D = s["casing_radius"], s["blade_tip_radius"], s["hub_radius"], s["chamber_depth"]
    rp = s["pipe_diameter"] / 2
    g = s["blade_axial_gap"]
    gmsh.model.add("hybridizer")

    chamber = occ.addCylinder(0, 0, 0, 0, 0, D, Rc)
    fluid = [(3, chamber)]
    if with_pipe:
        pts = pipe_centreline(s)
        pieces = []
        for a, b in zip(pts[:-1], pts[1:]):
            pieces.append((3, occ.addCylinder(*a, b[0] - a[0], b[1] - a[1], b[2] - a[2], rp)))
        for q in pts[1:-1]:
            pieces.append((3, occ.addSphere(*q, rp)))
        fluid, _ = occ.fuse(fluid, pieces)

    # rotor: hub + blades
    hub = occ.addCylinder(0, 0, g, 0, 0, D - s["hub_front_gap"] - g, Rh)
    blades = []
    r0 = Rh - 0.5 * s["blade_thickness"]  # blade root buried in the hub
    for k in range(p["n_blades"]):
        b = occ.addBox(r0, -s["blade_thickness"] / 2, g, Rt - r0, s["blade_thickness"], D - 2 * g)
        ang = math.radians(p["blade_start_angle_deg"]) + 2 * math.pi * k / p["n_blades"]
        occ.rotate([(3, b)], 0, 0, 0, 0, 0, 1, ang)
        blades.append((3, b))
    rotor, _ = occ.fuse([(3, hub)], blades)
    occ.synchronize()
    fluid, _ = occ.cut(fluid, rotor)

    # rotor zone with a recess in front of the hub
    zone = occ.addCylinder(0, 0, 0, 0, 0, D - s["zone_front_gap"], s["zone_radius"])
    z_recess = D - s["hub_front_gap"] + recess_gap(s)
    recess = occ.addCylinder(0, 0, z_recess, 0, 0, D - z_recess, s["zone_recess_radius"])
    zone_dt, _ = occ.cut([(3, zone)], [(3, recess)])
    frag, fmap = occ.fragment(fluid, zone_dt)
    occ.synchronize()
    fluid_children = {t for dt in fmap[:len(fluid)] for t in dt}
    zone_children = {t for dt in fmap[len(fluid):] for t in dt}
    rotor_zone = sorted(t[1] for t in fluid_children & zone_children)
    stator_zone = sorted(t[1] for t in fluid_children - zone_children)
    junk = sorted(zone_children - fluid_children)   # zone parts inside the rotor solid
    if junk:
        occ.remove(list(junk), recursive=True)
        occ.synchronize()

    # classify boundary surfaces
    eps = 1e-6 * max(Rc, 1e-3) * 100
    groups = {"chamber_walls": [], "rotor_walls": [], "pipe_walls": []}
    for dim, tag in gmsh.model.getEntities(2):
        up, _ = gmsh.model.getAdjacencies(2, tag)
        if len(up) != 1:
            continue  # internal face between the two zones
        xmin, ymin, zmin, xmax, ymax, zmax = gmsh.model.getBoundingBox(2, tag)
        rext = max(abs(xmin), abs(xmax), abs(ymin), abs(ymax))
        if zmax > D + eps or xmin < -Rc - eps:
            groups["pipe_walls"].append(tag)
        elif (zmax - zmin) < eps and (abs(zmax) < eps or abs(zmax - D) < eps):
            groups["chamber_walls"].append(tag)
        elif rext > Rt + eps:
            groups["chamber_walls"].append(tag)
        else:
            groups["rotor_walls"].append(tag)
    for name, tags in groups.items():
        if tags:
            gmsh.model.addPhysicalGroup(2, tags, name=name) if _has_name_kw() else \
                gmsh.model.setPhysicalName(2, gmsh.model.addPhysicalGroup(2, tags), name)
    for name, tags in (("rotor_zone", rotor_zone), ("stator_zone", stator_zone)):
        tg = gmsh.model.addPhysicalGroup(3, tags)
        gmsh.model.setPhysicalName(3, tg, name)

    vols = {"rotor_zone_fluid": sum(occ.getMass(3, t) for t in rotor_zone),
            "stator_zone_fluid": sum(occ.getMass(3, t) for t in stator_zone)}
    vols["fluid"] = vols["rotor_zone_fluid"] + vols["stator_zone_fluid"]
    info = {"volumes": vols, "surfaces": {k: len(v) for k, v in groups.items()},
            "rotor_zone": rotor_zone, "stator_zone": stator_zone, "groups": groups}

    if mesh:
        lvl = MESH_LEVELS[p["mesh"]]
        h = lvl["size"] * Rc
        hr = lvl["rotor_size"] * Rc
        gmsh.option.setNumber("Mesh.MeshSizeMax", h)
        gmsh.option.setNumber("Mesh.MeshSizeMin", 0.2 * hr)
        gmsh.option.setNumber("Mesh.MeshSizeFromCurvature", 12)
        # finer cells in and around the rotor zone (blade region)
        f = gmsh.model.mesh.field
        fb = f.add("Box")
        f.setNumber(fb, "VIn", hr)
        f.setNumber(fb, "VOut", h)
        for k, v in (("XMin", -Rc), ("XMax", Rc), ("YMin", -Rc), ("YMax", Rc), ("ZMin", 0), ("ZMax", D)):
            f.setNumber(fb, k, v)
        f.setNumber(fb, "Thickness", 0.3 * Rc)
        f.setAsBackgroundMesh(fb)
        gmsh.option.setNumber("Mesh.MeshSizeExtendFromBoundary", 0)
        gmsh.option.setNumber("Mesh.Algorithm3D", 1)   # Delaunay
        gmsh.option.setNumber("Mesh.Optimize", 1)
        gmsh.model.mesh.generate(3)
        _, elem_tags, _ = gmsh.model.mesh.getElements(3)
        info["cells"] = int(sum(len(t) for t in elem_tags))
    return info


def _has_name_kw():
    import inspect
    import gmsh
    try:
        return "name" in inspect.signature(gmsh.model.addPhysicalGroup).parameters
    except (TypeError, ValueError):
        return False


def surface_triangles(group_names):
    """(points, triangles) of the meshed surfaces of the named physical groups."""
    import gmsh
    import numpy as np
    node_tags, coords, _ = gmsh.model.mesh.getNodes()
    pts = np.asarray(coords).reshape(-1, 3)
    index = {int(t): i for i, t in enumerate(node_tags)}
    tris = []
    for dim, tag in gmsh.model.getPhysicalGroups(2):
        if gmsh.model.getPhysicalName(dim, tag) not in group_names:
            continue
        for ent in gmsh.model.getEntitiesForPhysicalGroup(dim, tag):
            types, _, enodes = gmsh.model.mesh.getElements(2, ent)
            for ty, en in zip(types, enodes):
                if ty == 2:  # 3-node triangle
                    tris.extend(np.asarray(en, dtype=int).reshape(-1, 3).tolist())
    tri = np.array([[index[a] for a in t] for t in tris], dtype=int)
    used = np.unique(tri)
    remap = -np.ones(len(pts), dtype=int)
    remap[used] = np.arange(len(used))
    return pts[used], remap[tri]


def write_stl(path, group_names):
    import meshio
    pts, tri = surface_triangles(group_names)
    meshio.write(path, meshio.Mesh(pts, [("triangle", tri)]), file_format="stl", binary=False)
    return len(tri)


def main(argv=None):
    ap = argparse.ArgumentParser(description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter,
                                 epilog="parameters (defaults): " + ", ".join(f"{k}={v}" for k, v in DEFAULTS.items()))
    ap.add_argument("--out", required=True, help="output folder (hybridizer.msh, STL walls, geometry.json)")
    ap.add_argument("--no-pipe", action="store_true", help="chamber without recirculation pipe")
    ap.add_argument("--check", action="store_true", help="validate parameters only")
    ap.add_argument("params", nargs="*", help="key=value")
    a = ap.parse_args(argv)
    try:
        p = validate(parse_params(a.params))
    except GeometryError as e:
        print(f"hybridizer: invalid geometry: {e}", file=sys.stderr)
        return 2
    if a.check:
        print("hybridizer: parameters valid")
        return 0
    import gmsh
    os.makedirs(a.out, exist_ok=True)
    gmsh.initialize(["gmsh", "-v", "2"])
    try:
        info = build(p, with_pipe=not a.no_pipe)
        gmsh.option.setNumber("Mesh.MshFileVersion", 2.2)
        gmsh.option.setNumber("Mesh.SaveAll", 0)
        gmsh.write(os.path.join(a.out, "hybridizer.msh"))
        n_rot = write_stl(os.path.join(a.out, "rotor.stl"), ["rotor_walls"])
        n_ch = write_stl(os.path.join(a.out, "chamber.stl"), ["chamber_walls", "pipe_walls"])
    finally:
        gmsh.finalize()
    s = scaled(p)
    record = {"params": p, "scaled": {k: s[k] for k in LENGTHS}, "cells": info["cells"],
              "volumes_m3": info["volumes"], "analytic_m3": analytic_volumes(p),
              "surfaces": info["surfaces"], "stl_triangles": {"rotor": n_rot, "chamber": n_ch},
              "rotor_axis": [0, 0, 1], "rotor_origin": [0, 0, 0]}
    with open(os.path.join(a.out, "geometry.json"), "w") as f:
        json.dump(record, f, indent=1)
    print(f"hybridizer: {info['cells']} tetrahedra, fluid volume {info['volumes']['fluid']:.4e} m3, "
          f"surfaces {info['surfaces']}, STL rotor {n_rot} / chamber {n_ch} triangles -> {a.out}")
    return 0


if __name__ == "__main__":
    sys.exit(main())
