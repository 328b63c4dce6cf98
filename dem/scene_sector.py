"""Scene sector: the oscillating sectorial container (thesis ch. 7), 2D DEM only (no CFD, no drag):
heaps, locus, mixing, snapshots (dem/sector.md)."""
from drycoat import PY, sector
from drycoat.engine import Scene, Stage
from drycoat.scenes import script, view_stage


def build(p):
    dem = Stage("dem", "dem", lambda P: [PY, script("dem/sector.py"), "--out", P["dem"]] + sector.PARAMS.args(p))
    diag = Stage("diagnostics", "report",
                 lambda P: [PY, script("postprocess/sector_diagnostics.py"), P["dem"], "--out", P["diagnostics"]],
                 deps=["dem"])
    view = view_stage(["dem", "diagnostics"], f"{p['bed']} bed, {p['f']:g} Hz",
                      wall_series=[("diagnostics", "walls.pvd")], particles=("diagnostics", "particles.pvd"))
    return [dem, diag, view]


SCENE = Scene("sector", "oscillating sectorial container, 2D DEM (no CFD, no drag): heaps, locus, mixing, snapshots",
              [sector.PARAMS], build, [sector.check])
