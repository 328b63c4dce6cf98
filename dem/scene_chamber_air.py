"""Scenes full-chamber (was chamber-air) and original-size: particles in the full chamber with the
rotor turning and the air's drag from an air field (one-way coupled, dem/chamber.py)."""
from drycoat import PY, airflow, contacts, hybridizer
from drycoat.engine import Scene, Stage
from drycoat.scenes import AIR_SOURCE, cfd_stage, mesh_stage, script, view_stage

import chamber


def build(p):
    def dem(P):
        return [PY, script("dem/chamber.py"), "--mesh", P["mesh"], "--case", P["cfd"], "--out",
                P["dem"]] + chamber.PARAMS.args(p) + contacts.PARAMS.args(p)
    report = Stage("dem-report", "dem-report",
                   lambda P: [PY, script("postprocess/chamber_dem.py"), P["dem"], P["mesh"], "--out",
                              P["dem-report"], "--rotor-series", "rotor"], deps=["dem", "mesh"])
    view = view_stage(["cfd", "mesh", "dem-report"], f"{p['n']} particles, air field {p['rpm']:g} rpm", case="cfd",
                      mesh="mesh", particles=("dem-report", "particles.pvd"), rotor_series=("dem-report", "rotor.pvd"))
    return [mesh_stage(p), cfd_stage(p), Stage("dem", "dem", dem, deps=["mesh", "cfd"]), report, view]


PARAM_SETS = [hybridizer.PARAMS, airflow.PARAMS, AIR_SOURCE, chamber.PARAMS, contacts.PARAMS]
CHECKS = [hybridizer.check, airflow.check, chamber.check]

SCENE = Scene("full-chamber", "particles in the chamber with the rotor turning and air drag from the air field "
              "(one-way)", PARAM_SETS, build, CHECKS, reuses_air=True, aliases=("chamber-air",))
