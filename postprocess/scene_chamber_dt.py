"""Scene reduced-chamber-dt (was chamber-dt): the reduced chamber at 10/20/40/80 steps per
collision, 10x and 100x stiffness and 15000 rpm: error against run time, stability."""
from drycoat import PY, reduced_chamber
from drycoat.engine import Scene, Stage
from drycoat.scenes import script

import chamber_dt_study as st


def build(p):
    return [Stage("dt-study", "report", lambda P: [PY, script("postprocess/chamber_dt_study.py"), "--out",
                                                   P["dt-study"]] + st.PARAMS.args(p) + st.CHAMBER_PARAMS.args(p)
                  + st.CONTACT_PARAMS.args(p))]


SCENE = Scene("reduced-chamber-dt", "the reduced chamber at 10/20/40/80 steps per collision, 10x and 100x stiffness "
              "and 15000 rpm: error against run time, stability", [st.CHAMBER_PARAMS, st.CONTACT_PARAMS, st.PARAMS],
              build, [lambda p: reduced_chamber.check(dict(p, steps_per_collision=80))],
              defaults={"n": 500, "t_end": 0.002}, aliases=("chamber-dt",))
