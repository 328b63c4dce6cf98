"""Scene air: one air field -- Gmsh mesh -> simpleFoam (MRF, k-epsilon) -> pitot-tube regression."""
from drycoat import airflow, hybridizer
from drycoat.engine import Scene
from drycoat.scenes import cfd_stage, mesh_stage, pitot_stage, view_stage


def build(p):
    return [mesh_stage(p), cfd_stage(p), pitot_stage(["cfd"]),
            view_stage(["cfd", "mesh"], f"air field, {p['rpm']:g} rpm", case="cfd", mesh="mesh")]


SCENE = Scene("air", "air field at one rpm: Gmsh mesh -> simpleFoam MRF k-epsilon -> pitot-tube regression",
              [hybridizer.PARAMS, airflow.PARAMS], build, [hybridizer.check, airflow.check],
              runtime="1-2 min (coarse mesh, 2 cores; 64 s measured)")
