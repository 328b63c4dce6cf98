"""Scene air-scale-mixture: the mixture (drift-flux) and the air alone at 0.2x, 1x and 5x size at
constant tip speed on castellated meshes: normalised profiles, departures from 1x, y+."""
from drycoat import PY, hybridizer
from drycoat.engine import Scene, Stage
from drycoat.params import Param, ParamError, ParamSet
from drycoat.scenes import mesh_stage, script

import castellated
import mixture
from scene_air_mixture import MIXTURE_STUDY, cmesh_stage, mixture_case_stage
from scene_air_scale import SCALE_STUDY, check as check_air_scale, scale_list, scale_tag, scaled_params

SCALE_MIXTURE = ParamSet("air-scale-mixture", [
    Param("fraction", 0.03, "-", "the particle volume fraction run at every scale (beside the air alone)",
          mixture.PARAMS.params["alpha"].range)])


def scaled_mixture_params(p, sc):
    """The mixture stages' parameters at scale sc: rpm from the tip speed, the averaging
    window and the write interval scaled with the size (the rotation period is)."""
    return dict(scaled_params(p, sc), t_avg=p["t_avg"] * sc, write_dt=p["write_dt"] * sc)


def build(p):
    """Per scale: Gmsh walls -> castellated mesh -> the air alone spun up -> the fraction from it (every time
    scaled with the size, rpm from the tip speed); then the normalised comparison of both."""
    st, cases = [], []
    for sc in scale_list(dict(p, baseline="no")):
        tag = scale_tag(sc)
        q = scaled_mixture_params(p, sc)
        st += [mesh_stage(q, f"mesh-s{tag}"), cmesh_stage(q, f"cmesh-s{tag}", f"mesh-s{tag}"),
               mixture_case_stage(f"spinup-s{tag}", dict(q, alpha=0.0, t_end=p["t_spin"] * sc), None,
                                  f"cmesh-s{tag}", f"mesh-s{tag}"),
               mixture_case_stage(f"mix-s{tag}", dict(q, alpha=p["fraction"], t_end=(p["t_spin"] + p["t_run"]) * sc),
                                  f"spinup-s{tag}", f"cmesh-s{tag}", f"mesh-s{tag}")]
        cases += [f"spinup-s{tag}", f"mix-s{tag}"]
    study = Stage("scale-mixture", "report", lambda P: [PY, script("postprocess/mixture_scale.py"),
                                                        "--out", P["scale-mixture"]] + [P[c] for c in cases],
                  deps=cases)
    return st + [study]


def check(p):
    check_air_scale(dict(p, baseline="no"))
    if p["fraction"] <= 0:
        raise ParamError(f"fraction={p['fraction']:g}: give a particle fraction > 0 (the air alone is run at every "
                         "scale anyway: the spin-ups)")
    if p["t_avg"] >= p["t_run"]:
        raise ParamError(f"t_avg={p['t_avg']:g}: the averaging window must lie inside t_run={p['t_run']:g}")
    for sc in scale_list(dict(p, baseline="no")):
        q = scaled_mixture_params(p, sc)
        for t_end in (p["t_spin"] * sc, (p["t_spin"] + p["t_run"]) * sc):
            mixture.check(dict(q, t_end=t_end, t_avg=min(q["t_avg"], 0.5 * t_end)))


SCENE = Scene("air-scale-mixture", "the mixture (drift-flux) at 0.2x, 1x and 5x size at constant tip speed, one "
              "particle fraction and the air alone on the same castellated meshes: normalised profiles, departures "
              "from 1x, y+", [hybridizer.PARAMS.without("scale"), castellated.PARAMS, mixture.AIR.without("rpm"),
                              mixture.PARAMS.without("alpha", "t_end"), SCALE_STUDY.without("baseline"),
                              MIXTURE_STUDY.without("fractions", "error_study", "error_fraction"), SCALE_MIXTURE],
              build, [check])
