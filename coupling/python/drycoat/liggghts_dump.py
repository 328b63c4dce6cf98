"""Reader of LIGGGHTS/LAMMPS `dump custom` (per-atom) and `dump local` (per-contact) text files."""
import numpy as np


class DumpError(ValueError):
    """A dump file that is not what LIGGGHTS writes (truncated, edited, empty); the
    message names the file and what is wrong."""


def read_dump(path):
    """-> list of (step, {column: numpy array}) in file order. Raises DumpError naming the
    file and the frame if it is truncated or malformed."""
    frames = []
    try:
        with open(path) as f:
            text = f.read()
    except OSError as e:
        raise DumpError(f"{path}: cannot be read ({e.strerror})")
    blocks = text.split("ITEM: TIMESTEP\n")
    if len(blocks) < 2:
        raise DumpError(f"{path}: no frame (not a LIGGGHTS dump, or empty)")
    for k, block in enumerate(blocks[1:]):
        rows = block.splitlines()
        try:
            step, n = int(rows[0]), int(rows[2])
            if not (rows[7].startswith("ITEM: ATOMS") or rows[7].startswith("ITEM: ENTRIES")):
                raise ValueError("no ITEM: ATOMS (or ENTRIES) line")
            header = rows[7].split()[2:]
            if len(rows) < 8 + n:
                raise ValueError(f"{len(rows) - 8} of {n} rows")
            data = np.loadtxt(rows[8:8 + n], ndmin=2) if n else np.zeros((0, len(header)))
            if data.shape[1] != len(header):
                raise ValueError(f"{data.shape[1]} columns where the header names {len(header)}")
        except (IndexError, ValueError) as e:
            raise DumpError(f"{path}: frame {k + 1} is truncated or malformed ({e})")
        frames.append((step, {h: data[:, i] for i, h in enumerate(header)}))
    return frames
