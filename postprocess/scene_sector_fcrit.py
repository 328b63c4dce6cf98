"""Scene sector-fcrit: the critical-frequency search of the oscillating sector (concurrent runs,
bisection; dem/sector.md)."""
import math

from drycoat import PY, sector
from drycoat.engine import Scene, Stage
from drycoat.params import ParamError
from drycoat.scenes import script

import fcrit


def check(p):
    if p["skip_cycles"] >= math.floor(p["cycles"]):          # the analysis counts whole cycles
        raise ParamError(f"skip_cycles={p['skip_cycles']} leaves no cycle of cycles={p['cycles']:g} to judge the "
                         "asymmetry on (whole cycles are judged): give skip_cycles < floor(cycles)")
    tags = [fcrit.freq_tag(f) for f in p["freqs"]]
    if len(set(tags)) != len(tags):
        raise ParamError(f"freqs={','.join(f'{f:g}' for f in p['freqs'])}: each frequency once (to 6 digits: "
                         f"{', '.join(tags)}); two equal frequencies would be one run")
    for f in p["freqs"]:
        sector.check(dict(p, f=f))


def build(p):
    return [Stage("fcrit", "report", lambda P: [PY, script("postprocess/fcrit.py"), "--out", P["fcrit"]]
                  + fcrit.PARAMS.args(p) + fcrit.SECTOR_PARAMS.args(p))]


SCENE = Scene("sector-fcrit", "critical-frequency search of the oscillating sector (concurrent runs, bisection)",
              [fcrit.SECTOR_PARAMS, fcrit.PARAMS], build, [check], defaults={"cycles": 20.0, "skip_cycles": 10},
              runtime="21 min on 2 cores (freqs=2.2,3.4 rounds=1 steps_per_contact=10)")
