"""Scene original-size: the full chamber with the pipe, 1 mm particles, air drag, the rotor turning
(thesis 5.2's original-size DEM); the DEM walls tessellated from the same Gmsh model."""
from drycoat.engine import Scene
from drycoat.particles import PARTICLE_SETS

from scene_chamber_air import CHECKS, PARAM_SETS, build

# 1 mm, 2500 kg/m3: kn 2e5 N/m, raised where a head-on wall impact at speed_bound = 3 tip speeds
# (the fastest measured, fix speed/max: 2.35 at 5000 rpm, 2.45-2.83 at 10000; PHYSICS.md section 4)
# would overlap beyond d/2 -- at 10000 rpm to 4.7e5 (a particle went through the pipe's elbow at
# 2e5); 5000 rpm keeps 2e5
SCENE = Scene("original-size", "the full chamber with the pipe, 1 mm particles, air drag, the rotor turning (thesis "
              "5.2's original-size DEM); DEM walls tessellated for the DEM from the same Gmsh model", PARAM_SETS,
              build, CHECKS, reuses_air=True,
              defaults={"d_p": PARTICLE_SETS["original"][0], "rho_p": PARTICLE_SETS["original"][1], "n": 1000,
                        "walls": "dem", "kn": 2e5, "kn_rule": "tunnel", "t_end": 0.05,
                        "start": "chamber"})
