#!/usr/bin/python3
"""Pipe-field stage: the bent pipe's CFD air mapped onto the thesis' straight pipe of equal length.

The model lives in the drycoat package (drycoat.straight_pipe); this is the stage script a scene runs
(`--help` lists its options). Run by hand: PYTHONPATH=coupling/python openfoam-cases/straight_pipe.py --help
"""
import sys

from drycoat.fileio import run_stage
from drycoat.straight_pipe import main

if __name__ == "__main__":
    sys.exit(run_stage(main))
