"""Scene air-scale: the device at 0.2x, 1x and 5x size at constant tip speed; normalised radial
profiles, departures from 1x, y+ on the walls. Its scale helpers serve air-scale-mixture too."""
from drycoat import PY, airflow, hybridizer
from drycoat.engine import Scene, Stage
from drycoat.params import Param, ParamError, ParamSet
from drycoat.scenes import cfd_stage, mesh_stage, script

SCALE_STUDY = ParamSet("air-scale", [
    Param("scales", [0.2, 1.0, 5.0], "-", "device scales (every length multiplied; one must be 1)",
          hybridizer.PARAMS.params["scale"].range, kind="floats", min_len=2),
    Param("rpm_1x", 5000.0, "rpm", "rotor speed of the 1x device; each scale turns at rpm_1x / scale (same tip "
          "speed)", airflow.PARAMS.params["rpm"].range),
    Param("baseline", "yes", "-", "also the 1x device remeshed (scale 1.0001: Re +0.01 %, another Gmsh mesh): the "
          "departure a remeshing alone gives, the floor under the scale effects", choices=("yes", "no"))])
BASELINE_SCALE = 1.0001


def scale_tag(sc):
    """The scale as it names its stages (6 digits)."""
    return f"{sc:.6g}"


def scaled_params(p, sc):
    """The stages' parameters at scale sc: rpm from the 1x device's tip speed."""
    return dict(p, scale=sc, rpm=airflow.rpm_for_scale(p["rpm_1x"], sc))


def scale_list(p):
    """The scales run, 1x first, then the remeshed 1x (baseline=yes), then the others as given."""
    rest = [sc for sc in p["scales"] if sc != 1.0]
    return [1.0] + ([BASELINE_SCALE] if p["baseline"] == "yes" else []) + rest


def check(p):
    if 1.0 not in p["scales"]:
        raise ParamError(f"scales={','.join(f'{sc:g}' for sc in p['scales'])}: one scale must be 1 (the reference "
                         "the others are compared with)")
    names = [scale_tag(sc) for sc in p["scales"] + ([BASELINE_SCALE] if p["baseline"] == "yes" else [])]
    if len(set(names)) != len(names):
        raise ParamError(f"scales={','.join(f'{sc:g}' for sc in p['scales'])}: each scale once (to 6 digits; "
                         f"{BASELINE_SCALE:g} is the remeshed 1x of baseline=yes)")
    for sc in scale_list(p):
        q = scaled_params(p, sc)
        hybridizer.check(q)
        airflow.check(q)


def build(p):
    """Mesh and air field at each scale, rpm from the tip speed, then the normalised comparison."""
    st, cases = [], []
    for sc in scale_list(p):            # the 1x case first: a later scale that fails leaves it done
        q, tag = scaled_params(p, sc), scale_tag(sc)
        # a scale whose field ends on a plateau short of the criteria is compared, flagged (scale_study exits 4)
        st += [mesh_stage(q, f"mesh-s{tag}"), cfd_stage(q, f"cfd-s{tag}", f"mesh-s{tag}", True)]
        cases.append(f"cfd-s{tag}")
    study = Stage("scale-study", "report", lambda P: [PY, script("postprocess/scale_study.py"), "--out",
                                                      P["scale-study"]] + [P[c] for c in cases], deps=cases)
    return st + [study]


SCENE = Scene("air-scale", "air field of the device at 0.2x, 1x and 5x size at constant tip speed: normalised "
              "radial profiles, departures from 1x, y+ on the walls",
              [hybridizer.PARAMS.without("scale"), airflow.PARAMS.without("rpm"), SCALE_STUDY], build, [check])
