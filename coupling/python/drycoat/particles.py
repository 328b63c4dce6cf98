"""The particle sets of the thesis, each defined once: (diameter m, density kg/m^3).

  light     75 um, 2500 kg/m^3: magnesium host particles (thesis ch. 3, text beside
            table 3.1; the table prints "radius" and 3.5 g/cc, the text "diameter" and
            2500 kg/m^3: the text's values are the defaults, PHYSICS.md section 4)
  heavy     400 um, 5000 kg/m^3: titanium (same place)
  original  1 mm, 2500 kg/m^3: the original-size DEM's particles (thesis 5.2: "up to
            1 mm"; density not given there, the light set's is taken)

The reduced chamber and the pipe take a set by name (particles=light|heavy); the full
chamber takes d_p and rho_p, with the light set as its default and `original` for the
original-size scene.
"""

PARTICLE_SETS = {"light": (75e-6, 2500.0), "heavy": (400e-6, 5000.0), "original": (1e-3, 2500.0)}
#: the sets the reduced chamber and the pipe offer (particles=...)
REDUCED_SETS = ("light", "heavy")
