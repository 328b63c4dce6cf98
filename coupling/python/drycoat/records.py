"""Stage records: what a stage made (its command, the fingerprints of its inputs and of
its output files), so that a rerun can tell whether the stage still holds.

records/<stage>.json in the run folder; written atomically (temp file, fsync, rename) by
`write_record` once the stage's outputs are checked.
"""
import hashlib
import json
import os
import time

from drycoat.fileio import write_json_atomic


def file_digest(path, block=1 << 20):
    h = hashlib.sha1()
    with open(path, "rb") as f:
        for chunk in iter(lambda: f.read(block), b""):
            h.update(chunk)
    return h.hexdigest()


def scan_outputs(out_dir, old=None):
    """{relative path: [size, mtime_ns, sha1]} of every file under out_dir; a file whose
    size and mtime are those of `old` keeps its old hash (not read again)."""
    old = old or {}
    res = {}
    for dirpath, dirs, files in os.walk(out_dir):
        dirs.sort()
        for fn in sorted(files):
            path = os.path.join(dirpath, fn)
            rel = os.path.relpath(path, out_dir)
            st = os.stat(path)
            prev = old.get(rel)
            if prev and prev[0] == st.st_size and prev[1] == st.st_mtime_ns:
                res[rel] = prev
            else:
                res[rel] = [st.st_size, st.st_mtime_ns, file_digest(path)]
    return res


def outputs_digest(outputs):
    """One fingerprint of a stage's outputs: their names, sizes and contents."""
    h = hashlib.sha1()
    for rel in sorted(outputs):
        h.update(f"{rel}\0{outputs[rel][0]}\0{outputs[rel][2]}\n".encode())
    return h.hexdigest()


def record_path(run, name):
    return os.path.join(run, "records", f"{name}.json")


def read_record(run, name):
    try:
        with open(record_path(run, name)) as f:
            return json.load(f)
    except (OSError, ValueError):
        return None


def check_record(run, name, out_dir, cmd=None, deps=None):
    """Why the stage's record no longer holds (a sentence), or None if it does."""
    rec = read_record(run, name)
    if rec is None:
        return "not run yet"
    if cmd is not None and rec.get("command") != cmd:
        return "its command changed"
    if deps is not None and rec.get("deps") != deps:
        changed = [d for d in deps if rec.get("deps", {}).get(d) != deps[d]]
        return f"its input from {', '.join(changed)} changed"
    listed = rec.get("outputs", {})
    for rel, (size, mtime, sha) in listed.items():
        path = os.path.join(out_dir, rel)
        try:
            st = os.stat(path)
        except OSError:
            return f"its output {os.path.relpath(path, run)} is missing"
        if st.st_size != size:
            return f"its output {os.path.relpath(path, run)} changed size ({size} -> {st.st_size} bytes)"
        if st.st_mtime_ns != mtime and file_digest(path) != sha:
            return f"its output {os.path.relpath(path, run)} changed"
    return None


def write_record(run, stage, out_dir, cmd, deps, wall):
    outputs = scan_outputs(out_dir)
    rec = {"stage": stage.name, "kind": stage.kind, "identity": stage.identity, "out": out_dir, "command": cmd,
           "deps": deps, "outputs": outputs, "digest": outputs_digest(outputs), "wall_s": wall,
           "finished": time.strftime("%Y-%m-%d %H:%M:%S")}
    os.makedirs(os.path.join(run, "records"), exist_ok=True)
    write_json_atomic(record_path(run, stage.name), rec)
    return rec
