"""Scene air-sweep: the air field at several rotor speeds on one mesh; pitot tables and the
linear-scaling fit."""
from drycoat import airflow, hybridizer
from drycoat.engine import Scene
from drycoat.params import Param, ParamSet
from drycoat.scenes import cfd_stage, mesh_stage, pitot_stage

SWEEP = ParamSet("air-sweep", [
    Param("rpms", [5000.0, 8000.0, 10000.0, 15000.0], "rpm", "rotor speeds of the sweep",
          airflow.PARAMS.params["rpm"].range, kind="floats", min_len=2)])


def build(p):
    st = [mesh_stage(p)]
    cases = []
    for rpm in p["rpms"]:
        st.append(cfd_stage(dict(p, rpm=rpm), name=f"cfd-{rpm:g}"))
        cases.append(f"cfd-{rpm:g}")
    return st + [pitot_stage(cases)]


SCENE = Scene("air-sweep", "air field at several rpm on one mesh (default 5000, 8000, 10000, 15000); pitot tables "
              "and the linear-scaling fit", [hybridizer.PARAMS, airflow.PARAMS.without("rpm"), SWEEP], build,
              [hybridizer.check])
