"""drycoat: the Python side of the CFD-DEM workflow (one package).

It holds what more than one stage uses: parameter declarations and their parser
(`params`), the stage engine with its records and run-folder lock (`engine`), the scene
registry (`scenes`), the device model (`hybridizer`), the air field's layer and the
OpenFOAM case runner (`airflow`, `caserunner`), the LIGGGHTS runner and dump reader
(`liggghts_run`, `liggghts_dump`), the particle sets, gravity and the contact laws
(`particles`, `constants`, `contacts`), and the DEM scenes' models (`sector`,
`reduced_chamber`, `straight_pipe`).

The stage scripts stay in the project's folders (meshes/, openfoam-cases/, dem/,
postprocess/) and import from here; nothing here imports from them. Importing the
package needs Python's standard library only: numpy, gmsh, meshio and matplotlib are
imported inside the functions that use them (after `./Allrun --setup` has installed them).
"""
import os

#: the repository (the folder holding Allrun)
ROOT = os.path.dirname(os.path.dirname(os.path.dirname(os.path.dirname(os.path.abspath(__file__)))))
#: the folder holding this package (what PYTHONPATH needs for a stage script run by hand)
PYTHON_DIR = os.path.dirname(os.path.dirname(os.path.abspath(__file__)))


def pythonpath(current=None):
    """A PYTHONPATH with this package's folder first (once), then `current` (default: this
    process's): what every stage script needs, since it imports drycoat."""
    current = os.environ.get("PYTHONPATH", "") if current is None else current
    return os.pathsep.join([PYTHON_DIR] + [x for x in current.split(os.pathsep) if x and x != PYTHON_DIR])


#: Debian's interpreter: it has gmsh, meshio, numpy and matplotlib (the first python3 on PATH may not)
PY = "/usr/bin/python3"
