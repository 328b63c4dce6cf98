"""Physical constants, each defined once.

GRAVITY: standard gravity rounded as the thesis' DEM and the LIGGGHTS inputs use it,
9.81 m/s^2 (thesis ch. 3 and 7: gravity along -y, in the plane of rotation; PHYSICS.md
section 4). Every LIGGGHTS input, the mixture's settling velocity and the sector's
pendulum frequency take it from here.
"""

GRAVITY = 9.81          # m/s^2, along -y in every scene
