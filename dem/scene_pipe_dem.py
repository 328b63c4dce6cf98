"""Scene pipe-dem: particles in the recirculation pipe with its air -- the thesis' straight pipe of
equal length (the bent pipe's air mapped onto it) against our bent pipe with its CFD field."""
from drycoat import PY, airflow, contacts, hybridizer, reduced_chamber, straight_pipe
from drycoat.engine import Scene, Stage
from drycoat.scenes import AIR_SOURCE, cfd_stage, mesh_stage, script, view_stage

import pipe

PIPE_FIELD = straight_pipe.PARAMS
PIPE_DEM = pipe.PARAMS.without("pipe")


def build(p):
    """Mesh and air (reused from the cache) -> the straight pipe's mapped field -> particles in the
    straight and in the bent pipe -> the comparison."""
    field = Stage("pipe-field", "pipe-field",
                  lambda P: [PY, script("openfoam-cases/straight_pipe.py"), "--mesh", P["mesh"], "--case",
                             P["cfd"], "--out", P["pipe-field"]] + PIPE_FIELD.args(p), deps=["mesh", "cfd"])

    def dem(kind):
        return Stage(f"dem-{kind}", f"dem-{kind}",
                     lambda P: [PY, script("dem/pipe.py"), "--mesh", P["mesh"], "--case", P["cfd"],
                                "--field", P["pipe-field"], "--out", P[f"dem-{kind}"], f"pipe={kind}"]
                     + PIPE_DEM.args(p) + contacts.PARAMS.args(p), deps=["mesh", "cfd", "pipe-field"])
    report = Stage("report", "report", lambda P: [PY, script("postprocess/pipe_report.py"), "--out",
                                                  P["report"], P["dem-straight"], P["dem-bent"]],
                   deps=["dem-straight", "dem-bent"])
    view = view_stage(["dem-bent", "report"], f"{p['n']} {p['particles']} particles in the bent pipe, "
                      f"{p['rpm']:g} rpm air", walls=[("dem-bent", "pipe_walls.stl")],
                      particles=("report", "particles_bent.pvd"))
    return [mesh_stage(p), cfd_stage(p), field, dem("straight"), dem("bent"), report, view]


def check(p):
    """Before any stage: the contacts resolve the time step and a head-on wall impact at the
    tip speed (the bound of the pipe's air; dem/pipe.py checks the field's own largest speed)."""
    d, rho = reduced_chamber.PARTICLE_SETS[p["particles"]]
    c = {k: p[k] for k in contacts.PARAMS.names()}
    pairs = contacts.contact_pairs(c, [(d, rho)])
    contacts.check_time_step(pipe.time_step(p, c), pairs)
    v = airflow.tip_speed(p, hybridizer.scaled(p))
    contacts.check_wall_impact(c, [q for q in pairs if q.wall][0], v, d,
                               f"meeting the pipe wall head-on at the tip speed {v:.1f} m/s (the bound of the "
                               "pipe's air)", "pipe wall")


SCENE = Scene("pipe-dem", "particles in the recirculation pipe with its air: the thesis' straight pipe of equal "
              "length (the bent pipe's air mapped onto it) against our bent pipe with its CFD field; transit, "
              "collisions, forces along the pipe",
              [hybridizer.PARAMS, airflow.PARAMS, AIR_SOURCE, PIPE_FIELD, PIPE_DEM, contacts.PARAMS], build,
              [hybridizer.check, airflow.check, check], reuses_air=True)
