#!/usr/bin/python3
"""Air stage: the case template filled, gmshToFoam -> simpleFoam (MRF, k-epsilon) -> the convergence verdict.

The model lives in the drycoat package (drycoat.airflow); this is the stage script a scene runs
(`--help` lists its options). Run by hand: PYTHONPATH=coupling/python openfoam-cases/airflow.py --help
"""
import sys

from drycoat.fileio import run_stage
from drycoat.airflow import main

if __name__ == "__main__":
    sys.exit(run_stage(main))
