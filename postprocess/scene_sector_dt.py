"""Scene sector-dt: the oscillating sector at 10/20/50 steps per contact and 10x stiffness: error
against run time."""
from drycoat import PY, sector
from drycoat.engine import Scene, Stage
from drycoat.scenes import script

import sector_timestep_study as st


def build(p):
    return [Stage("dt-study", "report", lambda P: [PY, script("postprocess/sector_timestep_study.py"), "--stiff",
                                                   "--out", P["dt-study"]] + st.PARAMS.args(p)
                  + st.SECTOR_PARAMS.args(p))]


SCENE = Scene("sector-dt", "oscillating sector at 10/20/50 steps per contact and 10x stiffness: error vs run time",
              [st.SECTOR_PARAMS, st.PARAMS], build, [lambda p: sector.check(dict(p, steps_per_contact=10))],
              defaults={"cycles": 4.0})
