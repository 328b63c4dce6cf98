"""Checks of a stage's outputs, run before the stage is recorded (the engine's default
Stage.check) and by the LIGGGHTS runner after each run: a disk that filled up during a
stage leaves files cut short that no writer reported (LIGGGHTS does not check its writes),
and a stage recorded with them would be "up to date" for ever.

  JSON           parses (an empty file does not)
  LIGGGHTS dump  every frame complete: its NUMBER OF ATOMS (or ENTRIES) rows, each with the
                 header's columns, the file ending with a newline
  STL            an ASCII one ends with `endsolid`, a binary one has its triangles' bytes
  LIGGGHTS log   log.liggghts.<phase> beside its input in.<phase>: every run set up has its
                 'Loop time' line, no ERROR or write error, and the last thermo step is the
                 input's `run N upto` (the step count, where the input states it)

Each check returns None or one sentence naming the file. Standard library only.
"""
import os
import re

from drycoat.fileio import free_space, read_json, read_text

WRITE_ERROR = re.compile(r"No space left|Disk quota|Read-only file system|[Ww]rite error|Cannot open .*file")


def json_problem(path):
    try:
        read_json(path)
    except (OSError, ValueError) as e:
        return f"{path} is not valid JSON ({'empty' if _size(path) == 0 else e})"
    return None


def _size(path):
    try:
        return os.path.getsize(path)
    except OSError:
        return -1


def is_dump(path):
    try:
        with open(path, "rb") as f:
            return f.read(15) == b"ITEM: TIMESTEP\n"
    except OSError:
        return False


def dump_problem(path):
    """None, or which frame of the LIGGGHTS text dump at path is cut short or malformed."""
    frame, step = 0, None
    try:
        with open(path, errors="replace") as f:
            while True:
                line = f.readline()
                if not line:
                    break
                frame += 1
                step = None
                if line != "ITEM: TIMESTEP\n":
                    return f"{path}: frame {frame} does not start with ITEM: TIMESTEP"
                head = [f.readline() for _ in range(8)]
                if not all(h.endswith("\n") for h in head) or not head[1].startswith("ITEM: NUMBER OF") or \
                        not head[3].startswith("ITEM: BOX BOUNDS") or \
                        not head[7].startswith(("ITEM: ATOMS", "ITEM: ENTRIES")):
                    return f"{path}: frame {frame} is cut short in its header"
                step, n, ncol = int(head[0]), int(head[2]), len(head[7].split()) - 2
                for k in range(n):
                    row = f.readline()
                    if not row.endswith("\n") or len(row.split()) != ncol:
                        return f"{path} is cut short: frame {frame} (step {step}) has {k} of {n} rows"
    except (OSError, ValueError) as e:
        return f"{path}: frame {frame} is unreadable ({e})"
    if frame == 0:
        return f"{path}: no frame (empty)"
    return None


def stl_problem(path):
    size = _size(path)
    try:
        with open(path, "rb") as f:
            head = f.read(84)
            f.seek(max(0, size - 256))
            tail = f.read()
    except OSError as e:
        return f"{path}: unreadable ({e.strerror})"
    if size <= 0:
        return f"{path} is empty"
    if head.startswith(b"solid") and b"facet" in head + tail:
        return None if tail.rstrip().rsplit(b"\n", 1)[-1].strip().startswith(b"endsolid") else \
            f"{path} is cut short (no endsolid line)"
    n = int.from_bytes(head[80:84], "little") if len(head) == 84 else -1
    return None if size == 84 + 50 * n else f"{path} is cut short ({size} bytes, a binary STL of {n} triangles)"


def input_last_step(path):
    """The step the LIGGGHTS input at path ends on (its last `run N upto`), or None."""
    try:
        runs = re.findall(r"^\s*run\s+(\d+)\s+upto\b", read_text(path, errors="replace"), re.M)
    except OSError:
        return None
    return int(runs[-1]) if runs else None


def liggghts_log_problem(log_path, last_step=None):
    """None, or why the LIGGGHTS log at log_path is not that of a run that finished: a run
    set up without its 'Loop time' line, an ERROR or a write error, the last thermo step
    short of last_step (if given)."""
    from drycoat.liggghts_run import last_step as log_last_step
    try:
        text = read_text(log_path, errors="replace")
    except OSError as e:
        return f"{log_path}: unreadable ({e.strerror})"
    bad = [ln.strip() for ln in text.splitlines() if "ERROR" in ln or WRITE_ERROR.search(ln)]
    if bad:
        return f"{log_path}: {bad[0][:200]}"
    runs, loops = text.count("Setting up run"), len(re.findall(r"^Loop time of", text, re.M))
    if runs == 0 or loops < runs:
        _, step = log_last_step(log_path)
        return f"{log_path} is cut short: the run did not finish (last step {step}" + \
            (f" of {last_step})" if last_step is not None else ")")
    _, step = log_last_step(log_path)
    if last_step is not None and step != last_step:
        return f"{log_path}: the run ended at step {step}, not at its last step {last_step}"
    return None


def check_outputs(out_dir):
    """None, or the first problem found in the outputs under out_dir (a sentence naming the
    file, and the free space on its disk when that is low)."""
    for dirpath, dirs, files in os.walk(out_dir):
        dirs.sort()
        for fn in sorted(files):
            path = os.path.join(dirpath, fn)
            why = None
            if fn.endswith(".json"):
                why = json_problem(path)
            elif fn.endswith(".stl"):
                why = stl_problem(path)
            elif fn.startswith("log.liggghts.") and ".interrupted" not in fn:
                inp = os.path.join(dirpath, "in." + fn[len("log.liggghts."):])
                if os.path.exists(inp):
                    why = liggghts_log_problem(path, input_last_step(inp))
            elif is_dump(path):
                why = dump_problem(path)
            elif "." not in fn and TIME_FOLDER.fullmatch(os.path.basename(dirpath)) and \
                    float(os.path.basename(dirpath)) > 0 and \
                    "postProcessing" not in os.path.relpath(dirpath, out_dir).split(os.sep):
                # a time the solver wrote (0: the initial fields, copied from the template)
                why = foam_field_problem(path)
            if why:
                return with_free_space(why, path)
    return None


TIME_FOLDER = re.compile(r"[0-9]+(\.[0-9]+)?(e[+-]?[0-9]+)?")


def field_complete(path):
    """True if the OpenFOAM field file at path was written to its end: its FoamFile header
    at the start and the closing divider line OpenFOAM writes last (`// *** ... *** //`), in
    ascii and in binary format alike. A kill or a full disk while writing leaves it short."""
    try:
        with open(path, "rb") as f:
            head = f.read(4096)
            f.seek(max(0, os.path.getsize(path) - 256))
            tail = f.read()
    except OSError:
        return False
    return b"FoamFile" in head and re.search(rb"// \*{20,} //\s*$", tail) is not None


def foam_field_problem(path):
    """None, or why the OpenFOAM field at path (a file in a time folder) is not whole: its
    FoamFile header or the closing divider OpenFOAM writes last is missing (a full disk or a
    kill while the solver wrote it)."""
    return None if field_complete(path) else f"{path} is cut short (an OpenFOAM field without its closing line)"


def with_free_space(why, path, low=100e6):
    """why, with the free space on path's disk when there is little (<100 MB): a full disk
    is the usual reason for a file cut short."""
    try:
        free = free_space(path)
    except OSError:
        return why
    return f"{why} ({free / 1e6:.1f} MB free there)" if free < low else why
