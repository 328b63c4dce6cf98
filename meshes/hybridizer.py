#!/usr/bin/python3
"""Mesh stage: the hybridizer's Gmsh model -> CFD mesh (MSH 2.2), DEM walls (STL), geometry.json.

The model lives in the drycoat package (drycoat.hybridizer); this is the stage script a scene runs
(`--help` lists its options). Run by hand: PYTHONPATH=coupling/python meshes/hybridizer.py --help
"""
import sys

from drycoat.fileio import run_stage
from drycoat.hybridizer import main

if __name__ == "__main__":
    sys.exit(run_stage(main))
