"""Scene air-mixture: the air-particle mixture (drift-flux, driftFluxFoam MRF k-epsilon) at
several particle fractions on a castellated hex mesh (MIXTURE.md): the air spun up once,
each fraction from it, and error against run time. Its stage builders serve
air-scale-mixture too."""
from drycoat import PY, hybridizer
from drycoat.engine import Scene, Stage
from drycoat.params import Param, ParamError, ParamSet
from drycoat.scenes import mesh_stage, script, view_stage

import castellated
import mixture

MIXTURE_STUDY = ParamSet("air-mixture", [
    Param("fractions", [0.0, 0.01, 0.03, 0.1], "-", "particle volume fractions (0: the air alone, the reference the "
          "others are compared with)", mixture.PARAMS.params["alpha"].range, kind="floats", min_len=2),
    Param("t_spin", 0.04, "s", "spin-up of the air alone from rest; every fraction starts from it",
          (1e-4, 100.0)),
    Param("t_run", 0.02, "s", "simulated time of each fraction after the spin-up (averaged over its last t_avg)",
          (1e-4, 100.0)),
    Param("error_study", "yes", "-", "also error against run time at error_fraction: the device on a coarser "
          "castellated mesh (0.7 x cells_per_radius; the air alone too) and at half max_co", choices=("yes", "no")),
    Param("error_fraction", 0.03, "-", "the particle fraction of the error study (one of fractions)",
          mixture.PARAMS.params["alpha"].range)])
COARSER = 0.7          # the error study's castellated mesh: 0.7 x the cells per radius


def mixture_tag(a):
    """The fraction as it names its stage (6 digits)."""
    return f"a{a:.6g}"


def cmesh_stage(p, name="cmesh", mesh="mesh"):
    return Stage(name, name, lambda P: [PY, script("openfoam-cases/castellated.py"), "--mesh", P[mesh],
                                        "--out", P[name]] + castellated.PARAMS.args(p), deps=[mesh])


def mixture_case_stage(name, q, init=None, cmesh="cmesh", mesh="mesh"):
    """A mixture case (openfoam-cases/mixture.py) at parameters q, from rest or from `init`'s fields;
    kept when not statistically steady (its study flags it)."""
    def cmd(P):
        return ([PY, script("openfoam-cases/mixture.py"), "--keep-unsteady", "--cmesh", P[cmesh],
                 "--mesh", P[mesh], "--case", P[name]] + (["--init", P[init]] if init else [])
                + mixture.PARAMS.args(q) + mixture.AIR.args(q))
    return Stage(name, name, cmd, deps=[mesh, cmesh] + ([init] if init else []))


def build(p):
    """Gmsh walls -> castellated mesh -> the air alone spun up from rest -> each particle fraction
    from the spun-up air -> the comparison table and plots."""
    cm = cmesh_stage(p)

    case = mixture_case_stage
    st = [mesh_stage(p), cm, case("spinup", dict(p, alpha=0.0, t_end=p["t_spin"]))]
    cases = []
    for a in p["fractions"]:
        st.append(case(f"mix-{mixture_tag(a)}", dict(p, alpha=a, t_end=p["t_spin"] + p["t_run"]), "spinup"))
        cases.append(f"mix-{mixture_tag(a)}")
    study = Stage("mixture-study", "report", lambda P: [PY, script("postprocess/mixture_study.py"),
                                                        "--out", P["mixture-study"]] + [P[c] for c in cases],
                  deps=cases)
    view = view_stage([cases[-1], "mesh"], f"mixture, alpha {p['fractions'][-1]:g}, {p['rpm']:g} rpm",
                      case=cases[-1], mesh="mesh")
    if p["error_study"] == "no":
        return st + [study, view]
    # error against run time: the error fraction (and the air alone) on a coarser mesh, and at half max_co
    a_e, t_end = p["error_fraction"], p["t_spin"] + p["t_run"]
    q = dict(p, cells_per_radius=coarser_cells(p))
    st.append(cmesh_stage(q, "cmesh-coarse"))
    st.append(case("spinup-coarse", dict(q, alpha=0.0, t_end=p["t_spin"]), cmesh="cmesh-coarse"))
    for a in (0.0, a_e):
        st.append(case(f"coarse-{mixture_tag(a)}", dict(q, alpha=a, t_end=t_end), "spinup-coarse", "cmesh-coarse"))
    st.append(case(f"halfco-{mixture_tag(a_e)}", dict(p, alpha=a_e, t_end=t_end, max_co=0.5 * p["max_co"]), "spinup"))
    ref = [f"mix-{mixture_tag(0.0)}", f"mix-{mixture_tag(a_e)}"]
    var = [f"coarse-{mixture_tag(0.0)}", f"coarse-{mixture_tag(a_e)}", f"halfco-{mixture_tag(a_e)}"]
    err = Stage("mixture-error", "report-error",
                lambda P: [PY, script("postprocess/mixture_error.py"), "--out", P["mixture-error"],
                           "--air", P[ref[0]], "--ref", P[ref[1]], "--coarse-air", P[var[0]], "--coarse", P[var[1]],
                           "--half-co", P[var[2]]], deps=ref + var)
    return st + [study, view, err]


def coarser_cells(p):
    return max(castellated.PARAMS.params["cells_per_radius"].range[0], int(round(COARSER * p["cells_per_radius"])))


def check(p):
    if 0.0 not in p["fractions"]:
        raise ParamError(f"fractions={','.join(f'{a:g}' for a in p['fractions'])}: one fraction must be 0 (the air "
                         "alone, the reference the others are compared with)")
    names = [mixture_tag(a) for a in p["fractions"]]
    if len(set(names)) != len(names):
        raise ParamError(f"fractions={','.join(f'{a:g}' for a in p['fractions'])}: each fraction once (to 6 digits)")
    if p["t_avg"] >= p["t_run"]:
        raise ParamError(f"t_avg={p['t_avg']:g}: the averaging window must lie inside t_run={p['t_run']:g} (after "
                         "the spin-up)")
    if p["error_study"] == "yes" and p["error_fraction"] not in p["fractions"]:
        raise ParamError(f"error_fraction={p['error_fraction']:g}: must be one of fractions="
                         f"{','.join(f'{a:g}' for a in p['fractions'])} (its error is measured against that run)")
    if p["error_study"] == "yes" and coarser_cells(p) < 15:
        raise ParamError(f"cells_per_radius={p['cells_per_radius']}: the error study's coarser mesh would have "
                         f"{coarser_cells(p)} ({COARSER:g} x); give at least "
                         f"{next(n for n in range(15, 200) if coarser_cells(dict(p, cells_per_radius=n)) >= 15)} "
                         "(15 per radius is the coarsest mesh whose rotor lies inside the MRF zone at the default "
                         "geometry), or error_study=no")
    hybridizer.check(p)
    for t_end in (p["t_spin"], p["t_spin"] + p["t_run"]):
        mixture.check(dict(p, t_end=t_end, t_avg=min(p["t_avg"], 0.5 * t_end)))


SCENE = Scene("air-mixture", "air-particle mixture (drift-flux, driftFluxFoam MRF k-epsilon) at particle fractions "
              "0, 1, 3, 10 %: castellated mesh, the air spun up once, each fraction from it; velocity, pressure and "
              "particle-fraction table against the air alone",
              [hybridizer.PARAMS, castellated.PARAMS, mixture.AIR, mixture.PARAMS.without("alpha", "t_end"),
               MIXTURE_STUDY], build, [check])
