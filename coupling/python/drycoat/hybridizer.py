#!/usr/bin/python3
"""Parametric Gmsh (OpenCASCADE) model of the Nara hybridizer -- the one geometry source.

The same model gives the CFD mesh (Gmsh MSH 2.2, read by gmshToFoam) and the DEM walls
(STL of the rotor and of the chamber + pipe, written with meshio), so field and walls
cannot disagree.

Geometry (thesis ch. 1 and 4; PHYSICS.md section 1: the exact dimensions are not published,
these are the project's defaults, every one a parameter, all lengths in metres and
multiplied by `scale`):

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

from drycoat.params import Param, ParamError, ParamSet
from drycoat.fileio import atomic_open, atomic_path, run_stage

# ----------------------------------------------------------------------------------
# Parameters: one home, one set of checks. Lengths in metres, multiplied by `scale`.
# ----------------------------------------------------------------------------------
L = (1e-4, 10.0)     # accepted range of a length (m) before scaling
PARAMS = ParamSet("mesh", [
    Param("scale", 1.0, "-", "multiplies every length (scale study at constant tip speed)", (0.01, 100.0)),
    Param("casing_radius", 0.100, "m", "inner radius of the chamber's casing", L),
    Param("chamber_depth", 0.040, "m", "axial depth of the chamber (back to front cover)", L),
    Param("blade_tip_radius", 0.095, "m", "radius of the blade tips", L),
    Param("hub_radius", 0.030, "m", "radius of the rotor hub", L),
    Param("n_blades", 6, "-", "number of radial blades", (1, 24)),
    Param("blade_thickness", 0.004, "m", "thickness of a flat blade", L),
    Param("blade_axial_gap", 0.003, "m", "gap between the blades and each cover", L),
    Param("blade_start_angle_deg", 0.0, "deg", "angle of blade 0 about +z at t = 0", (-360.0, 360.0)),
    Param("hub_front_gap", 0.012, "m", "gap between the hub's front face and the front cover", L),
    Param("pipe_diameter", 0.030, "m", "inner diameter of the recirculation pipe", L),
    Param("outlet_length", 0.050, "m", "length of the tangential outlet leg outside the casing", L),
    Param("pipe_front_offset", 0.060, "m", "distance of the pipe's return leg in front of the front cover", L),
    Param("zone_radius", 0.0965, "m", "radius of the MRF rotor zone (between tip and casing)", L),
    Param("zone_front_gap", 0.0015, "m", "gap between the MRF zone and the front cover", L),
    Param("zone_recess_radius", 0.022, "m", "radius of the zone's recess in front of the hub (pipe exit)", L),
    Param("mesh", "coarse", "-", "mesh level (cell sizes relative to the casing radius)",
          choices=("coarse", "medium", "fine")),
])
DEFAULTS = PARAMS.defaults()

# Mesh size levels, as fractions of the casing radius (so they scale with the geometry):
# background size, size in and around the rotor zone; and cells across the pipe's
# diameter (a size field along the pipe: its flow is only mesh converged with enough
# cells across; PHYSICS.md section 6).
MESH_LEVELS = {
    "coarse": {"size": 0.100, "rotor_size": 0.056, "pipe_cells": 6},
    "medium": {"size": 0.050, "rotor_size": 0.028, "pipe_cells": 9},
    "fine": {"size": 0.038, "rotor_size": 0.021, "pipe_cells": 12},
}

NOT_SHAPE = ("mesh",)      # how the model is meshed, not what it is
LENGTHS = [k for k in DEFAULTS if k not in ("scale", "n_blades", "blade_start_angle_deg") + NOT_SHAPE]


class GeometryError(ParamError):
    """Invalid geometry parameter; the message names the parameter and its accepted range."""


def parse_params(pairs):
    """key=value strings -> full typed parameter dict (unscaled)."""
    try:
        return PARAMS.parse(pairs)
    except GeometryError:
        raise
    except ParamError as e:
        raise GeometryError(str(e))


def validate(p):
    """Refuse invalid geometry before any meshing. Raises GeometryError."""
    def need(cond, msg):
        if not cond:
            raise GeometryError(msg)

    for prm in PARAMS:
        try:
            prm.check(p[prm.name])
        except ParamError as e:
            raise GeometryError(str(e))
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
    gap = 2 * math.pi * Rh / p["n_blades"] - p["blade_thickness"]
    need(gap >= 0.5 * p["blade_thickness"],
         f"blade_thickness={p['blade_thickness']}: {p['n_blades']} blades leave {max(gap, 0) * 1e3:.3g} mm between "
         f"neighbours at the hub; at least half a blade thickness ({0.5e3 * p['blade_thickness']:.3g} mm) is needed "
         "for cells that the solver can work with (24 blades of 7.8 mm: slivers, the run diverges)")
    need(p["blade_thickness"] < Rh, f"blade_thickness={p['blade_thickness']}: must be smaller than hub_radius={Rh}")
    need(p["outlet_length"] > rp, f"outlet_length={p['outlet_length']}: must exceed the pipe radius {rp}")
    need(p["pipe_front_offset"] > 2 * rp, f"pipe_front_offset={p['pipe_front_offset']}: must exceed the pipe diameter")
    return p


def check(p):
    """Every check of the geometry that needs no meshing: the parameters, and every named
    place later stages use (probes, pressure reference, DEM start zones) in the fluid."""
    validate(p)
    s = scaled(p)
    reg = regions(p)
    named = [("pressure reference point (pRefPoint)", reg["pref_point"])]
    named += [(f"probe {n}", x) for n, x in reg["probes"].items()]
    for zname, z in reg["dem_start"].items():
        if z.get("avoid_rotor"):      # the rotor is left out of it point by point
            continue
        for corner in start_zone_samples(z):
            named.append((f"DEM start zone {zname}", corner))
    for what, x in named:
        if not in_fluid(p, x):
            raise GeometryError(f"{what} at ({x[0]:.4g}, {x[1]:.4g}, {x[2]:.4g}) m lies inside the rotor or "
                                f"outside the chamber for this geometry (n_blades={p['n_blades']}, "
                                f"scale={p['scale']}, blade_thickness={s['blade_thickness']:.4g} m)")
    return p


def geometry_id(p):
    """A short fingerprint of the shape (every geometry parameter but the mesh level):
    an air field and DEM walls with the same id come from the same device."""
    import hashlib
    shape = {k: p[k] for k in DEFAULTS if k not in NOT_SHAPE}
    return hashlib.sha1(json.dumps(shape, sort_keys=True).encode()).hexdigest()[:12]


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


def _rotate_to(a, b, v):
    """v turned by the smallest rotation taking unit vector a to unit vector b (Rodrigues)."""
    k = [a[1] * b[2] - a[2] * b[1], a[2] * b[0] - a[0] * b[2], a[0] * b[1] - a[1] * b[0]]
    sn, c = math.sqrt(sum(x * x for x in k)), sum(x * y for x, y in zip(a, b))
    if sn < 1e-15:
        return list(v)
    k = [x / sn for x in k]
    kv = [k[1] * v[2] - k[2] * v[1], k[2] * v[0] - k[0] * v[2], k[0] * v[1] - k[1] * v[0]]
    kd = sum(x * y for x, y in zip(k, v))
    return [v[i] * c + kv[i] * sn + k[i] * kd * (1 - c) for i in range(3)]


def pipe_path(p):
    """The recirculation pipe as the particles see it (dem/pipe.py, openfoam-cases/straight_pipe.py):
    its centreline from the inlet disc to the exit disc, in straight segments, each with a
    cross-section frame (t along the flow, e1, e2 = t x e1) carried along the centreline by
    parallel transport (turned at each elbow by the smallest rotation taking one segment's
    direction to the next's), so that a point of the pipe is C(s) + a e1(s) + b e2(s).

      inlet   the first whole cross-section of the outlet leg (where the pipe's wall, cut by
              the casing, is a full tube: x = -sqrt(R_c^2 - (y_c - r_p)^2)) plus a tenth of
              the pipe radius downstream; t = -x, e1 = +y (up), e2 = -z
      exit    where the centreline meets the front cover (z = chamber_depth); t = -z
      length  centreline length from inlet to exit (the straight pipe's equivalent length)
      rotation  Rot = F_in F_out^T (F: columns t, e1, e2): takes the exit cross-section to the
              inlet's (fix pipe/loop), Rot t_out = t_in
    Returns {segments: [{a, b, t, e1, e2, s0, length}], inlet, exit, length, radius, rotation}."""
    s = scaled(p)
    Rc, D = s["casing_radius"], s["chamber_depth"]
    rp = s["pipe_diameter"] / 2
    pts = pipe_centreline(s)
    yc = pts[0][1]
    x_in = -math.sqrt(Rc * Rc - (yc - rp) ** 2) - 0.1 * rp
    if x_in <= pts[1][0]:
        raise GeometryError(f"outlet_length={p['outlet_length']}: the outlet leg ends before the pipe is a full tube "
                            f"(x = {x_in:.4g} m)")
    path = [[x_in, yc, pts[0][2]], list(pts[1]), list(pts[2]), list(pts[3]), [0.0, 0.0, D]]
    segs, s0 = [], 0.0
    e1 = [0.0, 1.0, 0.0]
    prev_t = None
    for a, b in zip(path[:-1], path[1:]):
        d = [y - x for x, y in zip(a, b)]
        n = math.sqrt(sum(x * x for x in d))
        t = [x / n for x in d]
        if prev_t is not None:
            e1 = _rotate_to(prev_t, t, e1)
        e2 = [t[1] * e1[2] - t[2] * e1[1], t[2] * e1[0] - t[0] * e1[2], t[0] * e1[1] - t[1] * e1[0]]
        segs.append({"a": a, "b": b, "t": t, "e1": e1, "e2": e2, "s0": s0, "length": n})
        s0 += n
        prev_t = t
    fin, fout = segs[0], segs[-1]
    # Rot = F_in F_out^T, F = [t e1 e2] as columns
    rot = [[sum(fin[k][i] * fout[k][j] for k in ("t", "e1", "e2")) for j in range(3)] for i in range(3)]
    return {"segments": segs, "inlet": {"point": segs[0]["a"], "direction": segs[0]["t"]},
            "exit": {"point": segs[-1]["b"], "direction": segs[-1]["t"]}, "length": s0, "radius": rp,
            "rotation": rot}


def pipe_point(path, s, a, b):
    """The point C(s) + a e1(s) + b e2(s) of the pipe (s in [0, length]; the segment's frame)."""
    seg = segment_at(path, s)
    u = s - seg["s0"]
    return [seg["a"][i] + u * seg["t"][i] + a * seg["e1"][i] + b * seg["e2"][i] for i in range(3)]


def segment_at(path, s):
    for seg in path["segments"]:
        if s < seg["s0"] + seg["length"]:
            return seg
    return path["segments"][-1]


# ----------------------------------------------------------------------------------
# Named places: everything later stages need, from the parameters, scaled. Written to
# geometry.json["regions"]; nothing downstream hard-codes a coordinate.
# ----------------------------------------------------------------------------------
def blade_angles(p):
    a0 = math.radians(p["blade_start_angle_deg"])
    return [a0 + 2 * math.pi * k / p["n_blades"] for k in range(p["n_blades"])]


def in_rotor(p, x, margin=0.0):
    """True if x (m, scaled) lies inside the rotor solid (hub or a blade) at t = 0, or
    within `margin` of it (the solid grown by margin on every face)."""
    s = scaled(p)
    r = math.hypot(x[0], x[1])
    g, D = s["blade_axial_gap"], s["chamber_depth"]
    z_hub = D - s["hub_front_gap"]
    if r < s["hub_radius"] + margin and g - margin < x[2] < z_hub + margin:
        return True
    if not g - margin < x[2] < D - g + margin:
        return False
    r0 = s["hub_radius"] - 0.5 * s["blade_thickness"]
    for a in blade_angles(p):
        u = x[0] * math.cos(a) + x[1] * math.sin(a)        # along the blade
        v = -x[0] * math.sin(a) + x[1] * math.cos(a)       # across it
        if r0 < u < s["blade_tip_radius"] + margin and abs(v) < 0.5 * s["blade_thickness"] + margin:
            return True
    return False


def in_pipe(p, x):
    """True if x lies inside the recirculation pipe (segments and elbow spheres)."""
    s = scaled(p)
    rp = s["pipe_diameter"] / 2
    pts = pipe_centreline(s)
    for a, b in zip(pts[:-1], pts[1:]):
        ab = [bi - ai for ai, bi in zip(a, b)]
        L2 = sum(c * c for c in ab)
        t = sum((xi - ai) * c for xi, ai, c in zip(x, a, ab)) / L2
        if 0 <= t <= 1 and math.dist(x, [ai + t * c for ai, c in zip(a, ab)]) < rp:
            return True
    return any(math.dist(x, q) < rp for q in pts[1:-1])


def in_fluid(p, x):
    """True if x is in the air: in the chamber or the pipe, not in the rotor (t = 0)."""
    s = scaled(p)
    in_chamber = math.hypot(x[0], x[1]) < s["casing_radius"] and 0 < x[2] < s["chamber_depth"]
    return (in_chamber or in_pipe(p, x)) and not in_rotor(p, x)


def start_zone_samples(z, n=3):
    """Points spread over an annular start zone (corners and midpoints, at n angles)."""
    out = []
    for k in range(n):
        a = 2 * math.pi * (k + 0.37) / n
        for r in (z["r_min"] + 1e-9, 0.5 * (z["r_min"] + z["r_max"]), z["r_max"] - 1e-9):
            for zz in (z["z_min"], 0.5 * (z["z_min"] + z["z_max"]), z["z_max"]):
                out.append((r * math.cos(a), r * math.sin(a), zz))
    return out


def regions(p):
    """Every named place of the device (scaled, m). Keys:
      dem_box        LIGGGHTS simulation box [xlo, xhi, ylo, yhi, zlo, zhi] holding chamber and pipe
      dem_start      annular zones {r_min, r_max, z_min, z_max} where particles start:
                     hub (in front of the hub, where the pipe's jet enters), chamber (all
                     of it, avoid_rotor: the rotor solid left out) and front_gap
                     (between the blades' front edges and the front cover; rotor-free)
      radial_zones   {inner, middle, blade}: [r_lo, r_hi]; thirds of the blade span from
                     the hub (the thesis separates them by the air-velocity profile)
      pipe_inlet     where the pipe leaves the casing (point, flow direction, radius)
      pipe_exit      where it enters the front cover's centre (point, flow direction, radius)
      probes         named probe points: pipe_mid (pitot, middle of the return leg),
                     chamber_centre (in front of the hub), blade_region_k (mid-depth, 3/4 of the
                     blade span, midway between blades k and k+1)
      pref_point     pressure reference of the closed loop: midway between blades 0 and 1
      radial_cuts    line samples: radial_mid_depth (between blades) and radial_front
      rotor          axis and origin of rotation (+z through the origin)"""
    s = scaled(p)
    Rc, Rt, Rh, D = s["casing_radius"], s["blade_tip_radius"], s["hub_radius"], s["chamber_depth"]
    g, hg = s["blade_axial_gap"], s["hub_front_gap"]
    rp = s["pipe_diameter"] / 2
    pts = pipe_centreline(s)
    margin = 0.05 * Rc
    box = [pts[1][0] - rp - margin, Rc + margin, -Rc - margin, Rc + margin, -margin,
           pts[2][2] + rp + margin]
    z_hub = D - hg
    span = Rt - Rh
    start = {"hub": {"r_min": 0.0, "r_max": s["zone_recess_radius"], "z_min": z_hub + hg / 6, "z_max": D - hg / 3},
             "front_gap": {"r_min": Rh + 0.15 * span, "r_max": Rt - 0.077 * span,
                           "z_min": D - g + g / 15, "z_max": D - g / 15},
             # the whole chamber, the rotor (grown by a particle diameter) left out
             "chamber": {"r_min": 0.0, "r_max": Rc, "z_min": 0.0, "z_max": D, "avoid_rotor": True}}
    radial = {"inner": [0.0, Rh + span / 3], "middle": [Rh + span / 3, Rh + 2 * span / 3],
              "blade": [Rh + 2 * span / 3, Rc]}
    yc = pts[0][1]
    inlet = {"point": [-math.sqrt(Rc * Rc - yc * yc), yc, pts[0][2]], "direction": [-1.0, 0.0, 0.0], "radius": rp}
    exit_ = {"point": [0.0, 0.0, D], "direction": [0.0, 0.0, -1.0], "radius": rp}
    a, b = pts[2], pts[3]
    mids = blade_angles(p)
    half = math.pi / p["n_blades"]
    probes = {"pipe_mid": [0.5 * (x + y) for x, y in zip(a, b)], "chamber_centre": [0.0, 0.0, D - 0.25 * hg]}
    r_probe = Rh + 0.75 * span
    for k, th in enumerate(mids):
        probes[f"blade_region_{k}"] = [r_probe * math.cos(th + half), r_probe * math.sin(th + half), 0.5 * D]
    r_ref = 0.5 * (Rh + Rt)
    pref = [r_ref * math.cos(mids[0] + half), r_ref * math.sin(mids[0] + half), 0.5 * D]
    th = mids[0] + half
    c, si = math.cos(th), math.sin(th)
    e = 0.002 * Rc
    cuts = {"radial_mid_depth": [[(Rh + e) * c, (Rh + e) * si, 0.5 * D], [(Rc - e) * c, (Rc - e) * si, 0.5 * D]],
            "radial_front": [[e * c, e * si, D - 0.25 * hg], [(Rc - e) * c, (Rc - e) * si, D - 0.25 * hg]]}
    d = [y - x for x, y in zip(a, b)]
    n = math.sqrt(sum(v * v for v in d))
    return {"dem_box": box, "dem_start": start, "radial_zones": radial, "pipe_inlet": inlet, "pipe_exit": exit_,
            "pipe_mid_direction": [v / n for v in d], "probes": probes, "pref_point": pref, "radial_cuts": cuts,
            "rotor": {"axis": [0.0, 0.0, 1.0], "origin": [0.0, 0.0, 0.0]},
            "tip_radius": Rt, "hub_radius": Rh, "casing_radius": Rc, "chamber_depth": D}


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
        fields = [fb]
        if with_pipe:
            # pipe_cells cells across the pipe's diameter: a cylinder field per straight
            # leg and a ball per elbow, combined with the rotor box by their minimum
            hp = s["pipe_diameter"] / lvl["pipe_cells"]
            pts = pipe_centreline(s)
            for a, b in zip(pts[:-1], pts[1:]):
                fc = f.add("Cylinder")
                for k, i in (("X", 0), ("Y", 1), ("Z", 2)):
                    f.setNumber(fc, k + "Center", 0.5 * (a[i] + b[i]))
                    f.setNumber(fc, k + "Axis", 0.5 * (b[i] - a[i]))
                f.setNumber(fc, "Radius", 1.1 * rp)
                f.setNumber(fc, "VIn", hp)
                f.setNumber(fc, "VOut", h)
                fields.append(fc)
            for q in pts[1:-1]:
                fball = f.add("Ball")
                for k, i in (("X", 0), ("Y", 1), ("Z", 2)):
                    f.setNumber(fball, k + "Center", q[i])
                f.setNumber(fball, "Radius", 1.1 * rp)
                f.setNumber(fball, "VIn", hp)
                f.setNumber(fball, "VOut", h)
                fields.append(fball)
            gmsh.option.setNumber("Mesh.MeshSizeMin", min(0.2 * hr, 0.5 * hp))
        fmin = f.add("Min")
        f.setNumbers(fmin, "FieldsList", fields)
        f.setAsBackgroundMesh(fmin)
        gmsh.option.setNumber("Mesh.MeshSizeExtendFromBoundary", 0)
        gmsh.option.setNumber("Mesh.Algorithm3D", 1)   # Delaunay
        gmsh.option.setNumber("Mesh.Optimize", 1)
        gmsh.model.mesh.generate(3)
        _, elem_tags, _ = gmsh.model.mesh.getElements(3)
        info["cells"] = int(sum(len(t) for t in elem_tags))
        # the named places must lie in a cell of the mesh itself (not only pass the
        # analytic check): OpenFOAM skips a probe inside a blade without a word
        reg = regions(p)
        named = dict(reg["probes"], pref_point=reg["pref_point"])
        if not with_pipe:
            named.pop("pipe_mid")
        info["outside_fluid"] = [n for n, x in named.items() if not _in_mesh(x)]
    return info


def _in_mesh(x):
    import gmsh
    try:
        gmsh.model.mesh.getElementByCoordinates(x[0], x[1], x[2], 3)
        return True
    except Exception:          # gmsh raises when no element contains the point
        return False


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
    with atomic_path(path) as tmp:
        meshio.write(tmp, meshio.Mesh(pts, [("triangle", tri)]), file_format="stl", binary=False)
    return len(tri)


def mesh_dem_surfaces(p, size=0.5, segments=36, with_pipe=True):
    """Mesh only the surfaces of the OCC model for the DEM (write_dem_walls). Needs an
    initialised gmsh session."""
    import gmsh
    gmsh.clear()
    build(p, with_pipe=with_pipe, mesh=False)
    Rc = scaled(p)["casing_radius"]
    h = size * Rc
    gmsh.option.setNumber("Mesh.MeshSizeMax", h)
    gmsh.option.setNumber("Mesh.MeshSizeMin", 0.0)
    gmsh.option.setNumber("Mesh.MeshSizeFromCurvature", max(3, segments // 3))
    gmsh.option.setNumber("Mesh.MeshSizeExtendFromBoundary", 1)
    gmsh.model.mesh.setSize(gmsh.model.getEntities(0), min(h, 2 * math.pi * Rc / segments))
    gmsh.model.mesh.generate(2)


def write_dem_walls(p, out, size=0.5, segments=36, with_pipe=True):
    """The DEM's walls: the same OCC model, only its surfaces meshed, instead of the CFD's
    surface mesh (thousands of triangles on the rotor: most of a DEM step goes to the mesh
    neighbour lists). Sizes: every model point at min(size x R_c, 2 pi R_c / segments), so
    the casing's circles get `segments` segments (sagitta R_c (1 - cos(pi / n)): 0.38 mm for
    0.1 m and 36), the flat blade faces a few triangles, and curved surfaces at least
    segments / 3 per full circle (the pipe: 12, sagitta 0.5 mm), triangles at most
    size x R_c. Needs an initialised gmsh session. At the defaults: rotor 634,
    chamber 1045, pipe 1841 triangles (CFD surface mesh, coarse: 3904 / 10406).
    Returns (rotor, chamber + pipe) triangle counts."""
    mesh_dem_surfaces(p, size, segments, with_pipe)
    return (write_stl(os.path.join(out, "rotor_dem.stl"), ["rotor_walls"]),
            write_stl(os.path.join(out, "chamber_dem.stl"), ["chamber_walls", "pipe_walls"]))


def write_dem_pipe_walls(p, path, pipe_segments=24, size=0.5):
    """The recirculation pipe's wall alone for the DEM (dem/pipe.py), `pipe_segments` per
    circle of the pipe (write_dem_walls' curvature rule with 3 x pipe_segments). Needs an
    initialised gmsh session. Returns the triangle count."""
    mesh_dem_surfaces(p, size, 3 * pipe_segments, True)
    return write_stl(path, ["pipe_walls"])


def main(argv=None):
    ap = argparse.ArgumentParser(description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter,
                                 epilog="parameters (defaults): " + ", ".join(f"{k}={v}" for k, v in DEFAULTS.items()))
    ap.add_argument("--out", required=True, help="output folder (hybridizer.msh, STL walls, geometry.json)")
    ap.add_argument("--no-pipe", action="store_true", help="chamber without recirculation pipe")
    ap.add_argument("--check", action="store_true", help="validate parameters only")
    ap.add_argument("params", nargs="*", help="key=value")
    a = ap.parse_args(argv)
    try:
        p = check(parse_params(a.params))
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
        with atomic_path(os.path.join(a.out, "hybridizer.msh")) as tmp:
            gmsh.write(tmp)
        n_rot = write_stl(os.path.join(a.out, "rotor.stl"), ["rotor_walls"])
        n_ch = write_stl(os.path.join(a.out, "chamber.stl"), ["chamber_walls", "pipe_walls"])
    finally:
        gmsh.finalize()
    if info["outside_fluid"]:
        print(f"hybridizer: named places outside the fluid of the model: {', '.join(info['outside_fluid'])}",
              file=sys.stderr)
        return 3
    s = scaled(p)
    record = {"params": p, "geometry_id": geometry_id(p), "scaled": {k: s[k] for k in LENGTHS},
              "cells": info["cells"], "mesh_level": MESH_LEVELS[p["mesh"]], "volumes_m3": info["volumes"],
              "analytic_m3": analytic_volumes(p), "surfaces": info["surfaces"],
              "stl_triangles": {"rotor": n_rot, "chamber": n_ch}, "regions": regions(p)}
    with atomic_open(os.path.join(a.out, "geometry.json")) as f:
        json.dump(record, f, indent=1)
    print(f"hybridizer: {info['cells']} tetrahedra, fluid volume {info['volumes']['fluid']:.4e} m3, "
          f"surfaces {info['surfaces']}, STL rotor {n_rot} / chamber {n_ch} triangles -> {a.out}")
    return 0


if __name__ == "__main__":
    sys.exit(run_stage(main))
