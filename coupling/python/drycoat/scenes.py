"""The scene registry and the stages most scenes share.

A scene is declared in its own file next to its stage scripts: `<folder>/scene_<name>.py`
in meshes/, openfoam-cases/, dem/ or postprocess/, defining `SCENE = Scene(...)`
(drycoat.engine.Scene). `all_scenes()` finds them: adding a scene is adding one file.
A scene file imports the package and its own folder's stage modules, as the stage scripts
do (its folder is put on the path while the scenes are loaded; nothing else is), and it
needs Python's standard library only at import (`--list`, `--help` and `--dry-run` run
before setup has installed numpy or gmsh).
"""
import glob
import importlib
import os
import sys

from drycoat import PY, ROOT, airflow, hybridizer
from drycoat.aircache import air_identity
from drycoat.engine import Scene, Stage
from drycoat.params import Param, ParamSet

STAGE_FOLDERS = ("meshes", "openfoam-cases", "dem", "postprocess")

#: the air-field source of the scenes that reuse one
AIR_SOURCE = ParamSet("air-field", [
    Param("air", "auto", "-", "air field: auto (reuse a finished one with the same geometry and air parameters, "
          "else compute), new (compute here) or the name of a run folder holding one", kind=str)])


def script(rel):
    """The absolute path of a stage script, e.g. script("dem/sector.py")."""
    return os.path.join(ROOT, rel)


def mesh_stage(p, name="mesh"):
    return Stage(name, name, lambda P: [PY, script("meshes/hybridizer.py"), "--out", P[name]]
                 + hybridizer.PARAMS.args(p), kind="mesh", identity={k: p[k] for k in hybridizer.PARAMS.names()})


def cfd_stage(p, name="cfd", mesh="mesh", keep_not_converged=False):
    return Stage(name, name, lambda P: [PY, script("openfoam-cases/airflow.py"), "--mesh", P[mesh], "--case", P[name]]
                 + (["--keep-not-converged"] if keep_not_converged else []) + airflow.PARAMS.args(p),
                 deps=[mesh], kind="cfd", identity=air_identity(p))


def pitot_stage(cases, name="pitot"):
    return Stage(name, "report", lambda P: [PY, script("postprocess/pitot.py"), "--out", P[name]]
                 + [P[c] for c in cases], deps=cases, show=True)


def view_stage(deps, title, case=None, mesh=None, walls=(), particles=None, wall_series=(), rotor_series=None):
    """The ParaView view of the run (view/view.py, and view/view.png when pvbatch is there).
    rotor_series: (stage, .pvd) of a lab-frame DEM run's rotor turning with the particle time,
    shown instead of the mesh's rotor at t = 0."""
    def cmd(P):
        c = [PY, script("postprocess/paraview_view.py"), "--out", P["view"], "--render", "--title", title]
        if case:
            c += ["--case", P[case]]
        if mesh:
            c += ["--mesh", P[mesh]]
        if walls:
            c += ["--walls"] + [os.path.join(P[s], f) for s, f in walls]
        if wall_series:
            c += ["--wall-series"] + [os.path.join(P[s], f) for s, f in wall_series]
        if particles:
            c += ["--particles", os.path.join(P[particles[0]], particles[1])]
        if rotor_series:
            c += ["--rotor-series", os.path.join(P[rotor_series[0]], rotor_series[1])]
        return c
    return Stage("view", "view", cmd, deps=deps)


def air_input_stages(names, key):
    """The air fields a DEM stage reads by run-folder name (the reduced chamber's air_field=,
    the study's air_fields=), as declared inputs: one reused stage per field, whose digest the
    DEM stage depends on, so that a recomputed field redoes it (the full chamber's air= does
    the same through the field's records). A field is found as the stage finds it
    (reduced_chamber.air_source: a path, or a run folder name under the runs folder; its
    cfd/ converged, and whole where its stage records say so); its digest is that of its
    convergence record, which every solve rewrites. names: comma-separated ("none": no air)."""
    import hashlib
    from drycoat.params import ParamError
    from drycoat.aircache import air_run_folder
    from drycoat.records import check_record, record_path
    out = []
    for i, nm in enumerate(n for n in names.split(",") if n and n != "none"):
        run = air_run_folder(nm)
        conv = os.path.join(run, "cfd", "convergence.json")
        try:
            with open(conv, "rb") as f:
                digest = hashlib.sha1(f.read()).hexdigest()
        except OSError:
            raise ParamError(f"{key}={nm}: {run} holds no finished air field (no cfd/convergence.json; ./Allrun air "
                             f"... name={nm} makes one)")
        # a field made by ./Allrun: its records say whether cfd/ and mesh/ are whole (a copy
        # with a file deleted is refused, not run on what is left)
        why = next((w for w in (check_record(run, stage, os.path.join(run, stage)) for stage in ("cfd", "mesh")
                                if os.path.exists(record_path(run, stage))) if w), None)
        if why:
            raise ParamError(f"{key}={nm}: the air field in {run} is incomplete: {why} (./Allrun air ... name={nm} "
                             "redoes it)")
        st = Stage(f"air-field-{i + 1}", "cfd", None, kind="cfd")
        st.external = (run, {"stage": "cfd", "out": os.path.join(run, "cfd"), "digest": digest, "input_only": True})
        out.append(st)
    return out


_REGISTRY = None


def scene_files():
    """Every scene file: the air scenes (openfoam-cases/) first, then dem/, then postprocess/."""
    return [f for d in STAGE_FOLDERS for f in sorted(glob.glob(os.path.join(ROOT, d, "scene_*.py")))]


def all_scenes():
    """{name: Scene} of every scene file, in --list order (air first, then as found)."""
    global _REGISTRY
    if _REGISTRY is not None:
        return _REGISTRY
    reg = {}
    for d in STAGE_FOLDERS:
        folder = os.path.join(ROOT, d)
        if folder not in sys.path:
            sys.path.append(folder)
    for path in scene_files():
        mod = importlib.import_module(os.path.basename(path)[:-3])
        sc = getattr(mod, "SCENE", None)
        if not isinstance(sc, Scene):
            raise TypeError(f"{os.path.relpath(path, ROOT)} defines no SCENE = Scene(...)")
        for n in (sc.name,) + sc.aliases:
            if n in reg:
                raise TypeError(f"scene name {n} declared twice ({os.path.relpath(path, ROOT)})")
            reg[n] = sc
        sc.source = os.path.relpath(path, ROOT)
    _REGISTRY = reg
    return reg


def find(name):
    """The scene of that name or alias, or None."""
    return all_scenes().get(name)
