#!/usr/bin/python3
"""DEM stage of the oscillating sectorial container (thesis ch. 7): 2D LIGGGHTS run, settle then oscillate.

The model lives in the drycoat package (drycoat.sector); this is the stage script a scene runs
(`--help` lists its options). Run by hand: PYTHONPATH=coupling/python dem/sector.py --help
"""
import sys

from drycoat.fileio import run_stage
from drycoat.sector import main

if __name__ == "__main__":
    sys.exit(run_stage(main))
