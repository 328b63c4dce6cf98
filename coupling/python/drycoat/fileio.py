"""Writing outputs so that a reader never sees half a file: a temporary name in the same
folder, flushed and fsync'ed, closed, then renamed over the target (POSIX rename is atomic).
A failed write (a full disk) leaves the old file, removes the temporary one and raises
WriteError, an OSError whose message is one line naming the file and the free space.

Every JSON, CSV and text file the package and the stage scripts write goes through
`atomic_open` (or `write_text_atomic` / `write_json_atomic`, or `atomic_path` for a file
another library writes); `read_text` / `read_json` read one with the file closed again.
A stage script's `__main__` runs its main through `run_stage`, which turns a failed write
into that one line and exit 1 instead of a traceback. Standard library only.
"""
import contextlib
import errno
import json
import os
import shutil
import sys

# errors of a write that did not go through: the disk is full, over quota, read-only, failing
WRITE_ERRNOS = (errno.ENOSPC, errno.EDQUOT, errno.EFBIG, errno.EROFS, errno.EIO)


class WriteError(OSError):
    """A write that did not go through; str() is one line naming the file and the free space."""

    def __str__(self):
        return self.strerror


class OutputError(Exception):
    """An output found incomplete after it was written, by a writer that does not report its
    write errors (LIGGGHTS): str() is one line naming the file."""


def free_space(path):
    """Free bytes on the file system holding path (or its nearest existing parent)."""
    d = os.path.abspath(path)
    while not os.path.exists(d):
        d = os.path.dirname(d)
    return shutil.disk_usage(d).free


def write_error(path, e):
    """The WriteError of a failed write of path (e: the OSError)."""
    if isinstance(e, WriteError):
        return e
    try:
        free = f"{free_space(path) / 1e6:.1f} MB free there"
    except OSError:
        free = "free space unknown"
    return WriteError(e.errno, f"cannot write {path}: {e.strerror or e} ({free})")


def _tmp_name(path):
    """.NAME.tmpPID.EXT beside path: hidden, and with path's extension (the writers that pick
    the format from it: meshio, gmsh, matplotlib)."""
    stem, ext = os.path.splitext(os.path.basename(path))
    return os.path.join(os.path.dirname(path) or ".", f".{stem}.tmp{os.getpid()}{ext}")


def _remove(path):
    try:
        os.remove(path)
    except OSError:
        pass


@contextlib.contextmanager
def atomic_path(path):
    """A temporary path beside `path` for a library that writes the file itself (meshio);
    on leaving the block it is fsync'ed and renamed to path. OSError -> WriteError."""
    tmp = _tmp_name(path)
    try:
        yield tmp
        fd = os.open(tmp, os.O_RDONLY)
        try:
            os.fsync(fd)
        finally:
            os.close(fd)
        os.replace(tmp, path)
    except OSError as e:
        _remove(tmp)
        raise write_error(path, e) from e
    except BaseException:
        _remove(tmp)
        raise


@contextlib.contextmanager
def atomic_open(path, mode="w", **kwargs):
    """open(path, mode) for writing, atomically: the file object of a temporary name beside
    path; on leaving the block it is flushed, fsync'ed, closed and renamed to path. A write
    error (or an exception in the block) leaves path as it was. OSError -> WriteError."""
    with atomic_path(path) as tmp, open(tmp, mode, **kwargs) as f:
        yield f


def save_figure(fig, path, **kwargs):
    """fig.savefig(path, **kwargs) (matplotlib), atomically."""
    with atomic_path(path) as tmp:
        fig.savefig(tmp, **kwargs)


def write_text_atomic(path, text):
    with atomic_open(path) as f:
        f.write(text)


def write_json_atomic(path, obj, indent=1):
    write_text_atomic(path, json.dumps(obj, indent=indent) + "\n")


def read_text(path, errors=None):
    """The text of the file at path (the file closed again)."""
    with open(path, errors=errors) as f:
        return f.read()


def read_bytes(path):
    with open(path, "rb") as f:
        return f.read()


def read_json(path):
    """The JSON document at path (the file closed again)."""
    with open(path) as f:
        return json.load(f)


def run_stage(main, *args):
    """Run a stage script's main(*args) and return its exit code. A write that did not go
    through (WriteError, or an OSError of a full or read-only disk, also from stdout) or an
    output found incomplete (OutputError) ends the stage with one line on stderr naming the
    file (and the free space), and exit 1, instead of a traceback."""
    try:
        rc = main(*args)
        sys.stdout.flush()
        return rc
    except OutputError as e:
        what = e
    except OSError as e:
        if not isinstance(e, WriteError) and e.errno not in WRITE_ERRNOS:
            raise
        what = e if isinstance(e, WriteError) else write_error(e.filename or "stdout (the stage's log)", e)
    label = os.path.splitext(os.path.basename(sys.argv[0] if sys.argv and sys.argv[0] not in ("", "-c") else
                                              "stage"))[0]
    try:
        print(f"{label}: {what}", file=sys.stderr, flush=True)
    except OSError:
        pass
    return 1
