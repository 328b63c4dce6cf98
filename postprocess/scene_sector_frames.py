"""Scene sector-frames: the oscillating sector in the lab frame against the container frame: bed
statistics over seeds, throughput."""
from drycoat import PY, sector
from drycoat.engine import Scene, Stage
from drycoat.scenes import script

import sector_frame_study as st


def build(p):
    return [Stage("frame-study", "report", lambda P: [PY, script("postprocess/sector_frame_study.py"), "--out",
                                                      P["frame-study"]] + st.PARAMS.args(p) + st.SECTOR_PARAMS.args(p))]


SCENE = Scene("sector-frames", "oscillating sector in the lab frame vs the container frame: bed statistics over "
              "seeds, throughput", [st.SECTOR_PARAMS, st.PARAMS], build,
              [lambda p: [sector.check(dict(p, f=f, seed=1, frame="lab")) for f in p["freqs"]]],
              defaults={"cycles": 4.0})
