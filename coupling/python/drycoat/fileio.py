"""Writing outputs so that a reader never sees half a file: a temporary name in the same
folder, flushed and fsync'ed, then renamed over the target (POSIX rename is atomic). A
failed write (a full disk) leaves the old file, removes the temporary one and raises
OSError naming the file and the free space.
"""
import json
import os
import shutil


def free_space(path):
    """Free bytes on the file system holding path (or its nearest existing parent)."""
    d = os.path.abspath(path)
    while not os.path.exists(d):
        d = os.path.dirname(d)
    return shutil.disk_usage(d).free


def write_text_atomic(path, text):
    tmp = f"{path}.tmp{os.getpid()}"
    try:
        with open(tmp, "w") as f:
            f.write(text)
            f.flush()
            os.fsync(f.fileno())
        os.replace(tmp, path)
    except OSError as e:
        try:
            os.remove(tmp)
        except OSError:
            pass
        raise OSError(e.errno, f"cannot write {path} ({e.strerror}; {free_space(path) / 1e6:.1f} MB free)") from e


def write_json_atomic(path, obj, indent=1):
    write_text_atomic(path, json.dumps(obj, indent=indent) + "\n")


def read_json(path):
    """The JSON document at path (the file closed again)."""
    with open(path) as f:
        return json.load(f)
