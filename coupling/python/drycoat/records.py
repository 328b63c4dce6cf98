"""Stage records: what a stage made (its command, the fingerprints of its inputs and of
its output files), so that a rerun can tell whether the stage still holds.

records/<stage>.json in the run folder; written atomically (temp file, fsync, rename) by
`write_record` once the stage's outputs are checked. A record names no absolute path: its
output folder is relative to the run folder, and its command is written with $RUN (the run
folder), $RUNS (the runs folder: other run folders, a reused air field) and $DRYCOAT (the
repository) for those paths (`portable`), so that a run folder moved or copied, to
another runs folder or another machine, is up to date where it lands.
"""
import hashlib
import json
import os
import re
import time

from drycoat import ROOT
from drycoat.fileio import write_json_atomic


def portable(cmd, run):
    """A stage command as it is recorded and compared: each path in the run folder written
    $RUN/..., in its runs folder (another run's output) $RUNS/..., in the repository
    $DRYCOAT/... (a path at a word's start, or after = , or :). Anything but a list of
    words (a garbled record) is returned as it is."""
    if not isinstance(cmd, list) or not all(isinstance(c, str) for c in cmd):
        return cmd
    run = os.path.abspath(run)
    subs = {p: k for p, k in ((ROOT, "$DRYCOAT"), (os.path.dirname(run), "$RUNS"), (run, "$RUN")) if p != os.sep}
    pat = re.compile(r"(?:^|(?<=[=,:]))(" + "|".join(re.escape(p) for p in sorted(subs, key=len, reverse=True))
                     + r")(?=/|,|:|$)")
    return [pat.sub(lambda m: subs[m.group(1)], c) for c in cmd]


def record_out(run, rec):
    """The absolute output folder a record of `run` names, or None when it names a folder
    outside the run folder (a record written with absolute paths by drycoat before #20
    defect 6, in the folder this one was copied or moved from)."""
    out = rec.get("out") if isinstance(rec, dict) else None
    if not isinstance(out, str) or not out:
        return None
    run = os.path.abspath(run)
    path = os.path.normpath(os.path.join(run, out))
    return path if path == run or path.startswith(run + os.sep) else None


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
            rec = json.load(f)
    except (OSError, ValueError):
        return None
    return rec if isinstance(rec, dict) else None


def check_record(run, name, out_dir, cmd=None, deps=None):
    """Why the stage's record no longer holds (a sentence), or None if it does."""
    rec = read_record(run, name)
    if rec is None:
        return "not run yet"
    if cmd is not None and portable(rec.get("command"), run) != portable(cmd, run):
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
    rec = {"stage": stage.name, "kind": stage.kind, "identity": stage.identity,
           "out": os.path.relpath(out_dir, run), "command": portable(cmd, run),
           "deps": deps, "outputs": outputs, "digest": outputs_digest(outputs), "wall_s": wall,
           "finished": time.strftime("%Y-%m-%d %H:%M:%S")}
    os.makedirs(os.path.join(run, "records"), exist_ok=True)
    write_json_atomic(record_path(run, stage.name), rec)
    return rec
