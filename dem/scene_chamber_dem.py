"""Scene reduced-chamber (was chamber-dem): the thesis' reduced hybridizer (ch. 3, table 3.1), DEM
only, in the rotor frame: zones, collisions, regions."""
from drycoat import PY, contacts, reduced_chamber
from drycoat.engine import Scene, Stage
from drycoat.scenes import air_input_stages, script, view_stage


def build(p):
    air = air_input_stages(p["air_field"], "air_field")      # a declared input: a new field redoes dem
    dem = Stage("dem", "dem", lambda P: [PY, script("dem/reduced_chamber.py"), "--out", P["dem"]]
                + reduced_chamber.PARAMS.args(p) + contacts.PARAMS.args(p), deps=[st.name for st in air])
    report = Stage("report", "report", lambda P: [PY, script("postprocess/chamber_zones.py"), P["dem"],
                                                  "--out", P["report"]], deps=["dem"])
    view = view_stage(["dem", "report"], f"{p['n']} {p['particles']} particles, {p['rpm']:g} rpm, {p['frame']} frame",
                      walls=[("dem", "rotor.stl"), ("dem", "casing.stl")], particles=("report", "particles.pvd"))
    return air + [dem, report, view]


SCENE = Scene("reduced-chamber", "the thesis' reduced hybridizer (DEM only, no air): blades of three cylinders, exit "
              "zone, rotor frame; zones, collisions, regions", [reduced_chamber.PARAMS, contacts.PARAMS], build,
              [reduced_chamber.check], aliases=("chamber-dem",))
