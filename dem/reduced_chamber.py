#!/usr/bin/python3
"""DEM stage of the thesis' reduced hybridizer (ch. 3, table 3.1): LIGGGHTS in the rotor or lab frame.

The model lives in the drycoat package (drycoat.reduced_chamber); this is the stage script a scene runs
(`--help` lists its options). Run by hand: PYTHONPATH=coupling/python dem/reduced_chamber.py --help
"""
import sys

from drycoat.fileio import run_stage
from drycoat.reduced_chamber import main

if __name__ == "__main__":
    sys.exit(run_stage(main))
