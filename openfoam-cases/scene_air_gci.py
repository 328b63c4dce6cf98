"""Scene air-gci: the air field on coarse, medium and fine meshes; grid convergence index and
error against wall time."""
from drycoat import PY, airflow, hybridizer
from drycoat.engine import Scene, Stage
from drycoat.scenes import cfd_stage, mesh_stage, pitot_stage, script

GCI_LEVELS = ("coarse", "medium", "fine")


def build(p):
    st, cases = [], []
    for lv in GCI_LEVELS:
        q = dict(p, mesh=lv)
        st += [mesh_stage(q, f"mesh-{lv}"), cfd_stage(q, f"cfd-{lv}", f"mesh-{lv}")]
        cases.append(f"cfd-{lv}")
    gci = Stage("gci", "report-gci", lambda P: [PY, script("postprocess/grid_convergence.py"), "--out", P["gci"]]
                + [P[c] for c in cases], deps=cases)
    return st + [pitot_stage(cases), gci]


SCENE = Scene("air-gci", "air field on coarse/medium/fine meshes: grid convergence index and error vs wall time",
              [hybridizer.PARAMS.without("mesh"), airflow.PARAMS], build,
              [lambda p: hybridizer.check(dict(p, mesh="coarse"))])
