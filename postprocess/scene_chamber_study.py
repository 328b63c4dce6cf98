"""Scene reduced-chamber-study (was chamber-study): the reduced chamber over loadings x rotor
speeds (and air fields): one table of collisions and regions beside the thesis' trends."""
from drycoat import PY, contacts
from drycoat.engine import Scene, Stage
from drycoat.scenes import air_input_stages, script

import chamber_study as st


def build(p):
    air = air_input_stages(p["air_fields"], "air_fields")     # declared inputs: a new field redoes the study
    return air + [Stage("study", "report", lambda P: [PY, script("postprocess/chamber_study.py"), "--out",
                                                      P["study"]] + st.PARAMS.args(p) + st.CHAMBER_PARAMS.args(p)
                        + contacts.PARAMS.args(p), deps=[a.name for a in air])]


SCENE = Scene("reduced-chamber-study", "the reduced chamber over loadings x rotor speeds: one table of collisions and "
              "regions beside the thesis' trends, and plots", [st.CHAMBER_PARAMS, st.PARAMS, contacts.PARAMS], build,
              [st.check], defaults={"t_end": 0.02, "kn": 5000.0}, aliases=("chamber-study",))
