"""Reader of LIGGGHTS/LAMMPS `dump custom` text files."""
import numpy as np


def read_dump(path):
    """-> list of (step, {column: numpy array}) in file order."""
    frames = []
    with open(path) as f:
        blocks = f.read().split("ITEM: TIMESTEP\n")[1:]
    for block in blocks:
        rows = block.splitlines()
        step, n = int(rows[0]), int(rows[2])
        header = rows[7].split()[2:]
        data = np.loadtxt(rows[8:8 + n], ndmin=2) if n else np.zeros((0, len(header)))
        frames.append((step, {h: data[:, i] for i, h in enumerate(header)}))
    return frames
