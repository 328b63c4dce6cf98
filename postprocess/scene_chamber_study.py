"""Scene reduced-chamber-study (was chamber-study): the reduced chamber over loadings x rotor
speeds (and air fields): one table of collisions and regions beside the thesis' trends."""
from drycoat import PY, contacts
from drycoat.engine import Scene, Stage
from drycoat.scenes import script

import chamber_study as st


def build(p):
    return [Stage("study", "report", lambda P: [PY, script("postprocess/chamber_study.py"), "--out", P["study"]]
                  + st.PARAMS.args(p) + st.CHAMBER_PARAMS.args(p) + contacts.PARAMS.args(p))]


SCENE = Scene("reduced-chamber-study", "the reduced chamber over loadings x rotor speeds: one table of collisions and "
              "regions beside the thesis' trends, and plots", [st.CHAMBER_PARAMS, st.PARAMS, contacts.PARAMS], build,
              [st.check], defaults={"t_end": 0.02, "kn": 5000.0}, aliases=("chamber-study",),
              runtime="a few min per run (20 ms each, two side by side)")
