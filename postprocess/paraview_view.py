#!/usr/bin/python3
"""Write a ParaView view of a run: a Python state (`view.py`) that opens the air field
(case.foam: a mid-depth slice coloured by |U|), the walls (STL, translucent) and the
particle series (.pvd: points coloured by speed, with its time steps), and sets the
camera. With --render, pvbatch runs it headless (postprocess/render_view.py) and it
writes view.png (the last time step) and view.pvsm, the same view as a ParaView state,
which the GUI opens:

    paraview --state=RUN/view/view.pvsm

(the Python state also opens with `paraview --script=RUN/view/view.py` where ParaView's
Python modules are installed; the render prints one line per object it loaded, with its
number of points and cells).

Usage: paraview_view.py --out DIR [--case CASE] [--mesh MESH] [--walls STL ...]
                        [--wall-series PVD ...] [--particles PVD] [--title TEXT] [--render]
"""
import argparse
import json
import os
import sys

from drycoat.fileio import atomic_open, run_stage

STATE = r'''# drycoat ParaView view, written by postprocess/paraview_view.py -- open with
#   paraview --script=THIS_FILE   (or render: postprocess/render_view.py THIS_FILE out.png, which also
#   writes view.pvsm beside it: paraview --state=view.pvsm)
import json
import os
from paraview.simple import *

CFG = json.loads(r"""@CFG@""")
# the paths in CFG are relative to this file's folder: a run folder moved or copied keeps its view
try:
    HERE = os.path.dirname(os.path.abspath(__file__))
except NameError:                      # paraview --script: no __file__; run it from the view folder
    HERE = os.getcwd()


def here(path):
    return path if os.path.isabs(path) else os.path.normpath(os.path.join(HERE, path))


for key in ("case", "particles"):
    if CFG.get(key):
        CFG[key] = here(CFG[key])
CFG["walls"] = [here(w) for w in CFG.get("walls", [])]
CFG["wall_series"] = [here(w) for w in CFG.get("wall_series", [])]

view = GetActiveViewOrCreate("RenderView")
view.ViewSize = [1000, 800]
try:
    view.UseColorPaletteForBackground = 0
except AttributeError:
    pass
view.Background = [0.32, 0.34, 0.43]          # ParaView's own (white text reads on it)
view.OrientationAxesVisibility = 1
loaded = []


def report(name, src):
    src.UpdatePipeline(max(times) if times else 0.0)
    info = src.GetDataInformation()
    loaded.append((name, info.GetNumberOfPoints(), info.GetNumberOfCells()))


times = []
coloured = []
moving = bool(CFG.get("particles") or CFG.get("wall_series"))   # a time axis of the particles' own
if CFG.get("case"):
    foam = OpenFOAMReader(registrationName="air field", FileName=CFG["case"])
    foam.MeshRegions = ["internalMesh"]
    foam.CellArrays = ["U", "p", "k"]
    foam_times = list(foam.TimestepValues) if hasattr(foam.TimestepValues, "__len__") else [foam.TimestepValues]
    cut = Slice(registrationName="air speed, mid-depth", Input=foam)
    cut.SliceType = "Plane"
    cut.SliceType.Origin = CFG["slice_origin"]
    cut.SliceType.Normal = CFG["normal"]
    if moving:
        # the steady field's "times" are solver iterations, not seconds: keep them off the time
        # axis (it is the particles'), and show the converged iteration at every particle time
        GetTimeKeeper().SuppressedTimeSources = [foam]
        cut = ForceTime(registrationName="air speed, mid-depth (converged iteration)", Input=cut)
        cut.ForcedTime = max(foam_times)
        cut.IgnorePipelineTime = 1
    else:
        times += foam_times
    d = Show(cut, view)
    ColorBy(d, ("POINTS", "U", "Magnitude"))
    GetColorTransferFunction("U").ApplyPreset("Viridis (matplotlib)", True)
    coloured.append((d, "U", "air speed |U| (m/s)"))
    report("air field slice", cut)
for k, path in enumerate(CFG.get("walls", [])):
    w = STLReader(registrationName=os.path.basename(path), FileNames=[path])
    d = Show(w, view)
    d.Opacity = 0.25
    d.DiffuseColor = [0.45, 0.45, 0.5]
    d.AmbientColor = [0.45, 0.45, 0.5]
    report("walls " + os.path.basename(path), w)
for path in CFG.get("wall_series", []):
    ws = PVDReader(registrationName=os.path.basename(path), FileName=path)
    times += list(ws.TimestepValues) if hasattr(ws.TimestepValues, "__len__") else [ws.TimestepValues]
    d = Show(ws, view)
    d.Opacity = 0.4
    d.DiffuseColor = [0.85, 0.85, 0.9]
    d.AmbientColor = [0.85, 0.85, 0.9]
    report("walls " + os.path.basename(path), ws)
if CFG.get("particles"):
    pv = PVDReader(registrationName="particles", FileName=CFG["particles"])
    times += list(pv.TimestepValues) if hasattr(pv.TimestepValues, "__len__") else [pv.TimestepValues]
    d = Show(pv, view)
    d.SetRepresentationType("Points")
    d.PointSize = CFG.get("point_size", 4)
    try:
        d.RenderPointsAsSpheres = 1
    except AttributeError:
        pass
    ColorBy(d, ("POINTS", "speed"))
    GetColorTransferFunction("speed").ApplyPreset("Inferno (matplotlib)", True)
    coloured.append((d, "speed", "particle speed (m/s)"))
    report("particles", pv)
scene = GetAnimationScene()
scene.UpdateAnimationUsingDataTimeSteps()
if times:
    scene.AnimationTime = max(times)
    view.ViewTime = max(times)
corners = ("Upper Right Corner", "Lower Right Corner")
for k, (d, array, title) in enumerate(coloured):
    d.RescaleTransferFunctionToDataRange(False, True)
    bar = GetScalarBar(GetColorTransferFunction(array), view)
    bar.Title = title
    bar.ComponentTitle = ""
    bar.WindowLocation = corners[k % 2]
    bar.ScalarBarLength = 0.3
    bar.AutomaticLabelFormat = 0          # "62.0", not "6.2e+01"
    bar.LabelFormat = "%-#6.3g"
    bar.RangeLabelFormat = "%-#6.3g"
    d.SetScalarBarVisibility(view, True)
view.ResetCamera()
cam = view.GetActiveCamera()
n = CFG["normal"]
c = cam.GetFocalPoint()
dist = cam.GetDistance()
cam.SetPosition(c[0] + n[0] * dist, c[1] + n[1] * dist, c[2] + n[2] * dist)
cam.SetViewUp(*CFG["view_up"])
view.ResetCamera()
if CFG.get("title"):
    t = Text(registrationName="title", Text=CFG["title"])
    Show(t, view).FontSize = 12
Render(view)
for name, npts, ncells in loaded:
    print(f"view: {name}: {npts} points, {ncells} cells")
shot = os.environ.get("DRYCOAT_SCREENSHOT")
if shot:
    SaveScreenshot(shot, view, ImageResolution=[1000, 800])
    print(f"view: screenshot {shot}")
    # the same view as a ParaView state file, which the GUI opens without Python
    state = os.path.join(HERE, "view.pvsm")
    SaveState(state)
    # ParaView writes absolute file names: make those inside the run folder relative to the view
    # folder, so that `cd RUN/view && paraview --state=view.pvsm` opens a moved or copied run
    # folder too (a reused air field of another run keeps its absolute name)
    with open(state) as f:
        text = f.read()
    files = [CFG.get("case"), CFG.get("particles")] + CFG["walls"] + CFG["wall_series"]
    run = os.path.dirname(HERE)
    for path in sorted({p for p in files if p and p.startswith(run + os.sep)}, key=len, reverse=True):
        text = text.replace(f'value="{path}"', f'value="{os.path.relpath(path, HERE)}"')
    with open(state + ".tmp", "w") as f:
        f.write(text)
    os.replace(state + ".tmp", state)
    print(f"view: state {state}")
'''


def write_view(out, case=None, walls=(), particles=None, normal=(0.0, 0.0, 1.0), view_up=(0.0, 1.0, 0.0),
               slice_origin=(0.0, 0.0, 0.0), title="", point_size=4, wall_series=()):
    """Every path inside the run folder is stored relative to `out` (the view folder)."""
    os.makedirs(out, exist_ok=True)

    run = os.path.dirname(os.path.abspath(out))

    def rel(path):
        """Inside the run folder: relative to the view folder (the folder may move); outside
        (an air field reused from another run): absolute."""
        path = os.path.abspath(path)
        return os.path.relpath(path, os.path.abspath(out)) if path.startswith(run + os.sep) else path
    cfg = {"case": rel(case) if case else None, "walls": [rel(w) for w in walls],
           "wall_series": [rel(w) for w in wall_series],
           "particles": rel(particles) if particles else None, "normal": list(normal),
           "view_up": list(view_up), "slice_origin": list(slice_origin), "title": title, "point_size": point_size}
    path = os.path.join(out, "view.py")
    with atomic_open(path) as f:
        f.write(STATE.replace("@CFG@", json.dumps(cfg, indent=1)))
    return path


def main(argv=None):
    ap = argparse.ArgumentParser(description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter)
    ap.add_argument("--out", required=True)
    ap.add_argument("--case", help="OpenFOAM case folder (its case.foam)")
    ap.add_argument("--mesh", help="mesh folder of meshes/hybridizer.py: its walls and mid-depth")
    ap.add_argument("--walls", nargs="*", default=[], help="static walls (STL)")
    ap.add_argument("--wall-series", nargs="*", default=[], help="moving walls (.pvd series)")
    ap.add_argument("--particles", help="a .pvd particle series")
    ap.add_argument("--rotor-series", help="the rotor turning with the particle time (.pvd, a lab-frame DEM's "
                    "report): shown instead of the mesh's rotor.stl at t = 0")
    ap.add_argument("--title", default="")
    ap.add_argument("--render", action="store_true", help="also render view.png (pvbatch under Xvfb)")
    a = ap.parse_args(argv)
    walls = list(a.walls)
    origin, point_size = (0.0, 0.0, 0.0), 6
    if a.mesh:
        if a.rotor_series:        # a lab-frame DEM run: the rotor turns with the particle time
            walls += [os.path.join(a.mesh, "chamber.stl")]
            a.wall_series = list(a.wall_series) + [a.rotor_series]
        else:
            walls += [os.path.join(a.mesh, "rotor.stl"), os.path.join(a.mesh, "chamber.stl")]
        with open(os.path.join(a.mesh, "geometry.json")) as f:
            geo = json.load(f)
        origin = (0.0, 0.0, 0.5 * geo["regions"]["chamber_depth"])
        point_size = 3
    for f in walls + a.wall_series + ([a.particles] if a.particles else []):
        if not os.path.exists(f):
            print(f"paraview_view: {f} does not exist", file=sys.stderr)
            return 2
    case = None
    if a.case:
        case = os.path.join(a.case, "case.foam")
        if not os.path.exists(case):
            print(f"paraview_view: {case} does not exist (the air stage writes it)", file=sys.stderr)
            return 2
    path = write_view(a.out, case, walls, a.particles, slice_origin=origin, title=a.title, point_size=point_size,
                      wall_series=a.wall_series)
    print(f"paraview_view: wrote {path}")
    import shutil
    if a.render and shutil.which("pvbatch") and shutil.which("Xvfb"):
        import render_view
        rc, out = render_view.render(path, os.path.join(a.out, "view.png"))
        if rc != 0:      # pvbatch aborts now and then when X is slow to come up: once more
            rc, out = render_view.render(path, os.path.join(a.out, "view.png"))
        for line in out.splitlines():
            if line.startswith("view:"):
                print(line)
        if rc == 0:
            print(f"paraview_view: open with  cd {os.path.abspath(a.out)} && paraview --state=view.pvsm")
        if rc != 0:
            print(f"paraview_view: rendering view.png failed (exit {rc}); the view itself is written:\n"
                  + "\n".join(out.splitlines()[:5]), file=sys.stderr)
    return 0


if __name__ == "__main__":
    sys.exit(run_stage(main))
