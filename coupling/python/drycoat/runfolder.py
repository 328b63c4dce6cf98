"""Run folders: confined names, the lock that keeps two ./Allrun out of one folder, the
versions recorded in `params`.
"""
import fcntl
import os
import re
import shlex
import socket
import subprocess
import sys
import time

from drycoat import ROOT
from drycoat.params import shown


class UsageError(Exception):
    """A command-line mistake: printed as one line, exit 2, nothing run."""


NAME_RE = re.compile(r"[A-Za-z0-9][A-Za-z0-9._,+-]{0,119}")


def check_name(name, key="name"):
    if not NAME_RE.fullmatch(name or ""):
        raise UsageError(f"{key}={shown(name)}: a run name is one folder name of letters, digits and . _ , + - "
                         "(not starting with . , + or -, at most 120 characters)")
    return name


def default_name(scene, given):
    """The scene and the parameters given, as one folder name; a name longer than 120
    characters keeps its first 107 and a digest of the whole (two runs that differ late in a
    long name get two folders, not one)."""
    tag = "-".join(k + v for k, v in given.items())
    name = re.sub(r"[^A-Za-z0-9._,+-]", "_", scene + ("-" + tag if tag else ""))
    if len(name) <= 120:
        return name
    import hashlib
    return name[:107] + "-" + hashlib.sha1(name.encode()).hexdigest()[:12]


# run-folder lock fds; every stage inherits them, so that a stage left running by a killed
# Allrun keeps its folder locked until it ends
HELD_LOCKS = []


class RunLock:
    """An exclusive lock on a run folder (flock: released when the holder dies, even by
    kill -9). The holder's pid, host and command are written into the lock file."""

    def __init__(self, run):
        self.path = os.path.join(run, ".lock")
        self.fd = None

    def acquire(self):
        fd = os.open(self.path, os.O_RDWR | os.O_CREAT, 0o644)
        try:
            fcntl.flock(fd, fcntl.LOCK_EX | fcntl.LOCK_NB)
        except BlockingIOError:
            holder = os.read(fd, 4096).decode(errors="replace").strip() or "another process"
            os.close(fd)
            raise UsageError(f"run folder {os.path.dirname(self.path)} is in use by {holder}; "
                             "wait for it to finish, or choose name=...")
        os.ftruncate(fd, 0)
        os.write(fd, f"pid {os.getpid()} on {socket.gethostname()} since {time.strftime('%H:%M:%S')}: "
                     f"{' '.join(shlex.quote(a) for a in sys.argv)}\n".encode())
        self.fd = fd
        HELD_LOCKS.append(fd)

    def release(self):
        if self.fd is not None:
            os.ftruncate(self.fd, 0)
            os.close(self.fd)
            HELD_LOCKS.remove(self.fd)
            self.fd = None


def lock_holder(run):
    """Who holds the run folder's lock (the lock file's line), or None when nobody does."""
    if not is_locked(run):
        return None
    try:
        with open(os.path.join(run, ".lock"), errors="replace") as f:
            return f.read().strip() or "another process"
    except OSError:
        return "another process"


def is_locked(run):
    path = os.path.join(run, ".lock")
    if not os.path.exists(path):
        return False
    fd = os.open(path, os.O_RDONLY)
    try:
        fcntl.flock(fd, fcntl.LOCK_SH | fcntl.LOCK_NB)
        return False
    except BlockingIOError:
        return True
    finally:
        os.close(fd)


def versions():
    def out(cmd):
        try:
            return subprocess.run(cmd, capture_output=True, text=True, cwd=ROOT, timeout=20).stdout.strip()
        except (OSError, subprocess.TimeoutExpired):
            return "unavailable"
    return {"drycoat": out(["git", "describe", "--always", "--dirty"]) or "unknown",
            "openfoam": out(["dpkg-query", "-W", "-f=${Version}", "openfoam"]),
            "liggghts": out(["dpkg-query", "-W", "-f=${Version}", "liggghts"]),
            "gmsh": out(["dpkg-query", "-W", "-f=${Version}", "gmsh"]),
            "vtk": out(["dpkg-query", "-W", "-f=${Version}", "libvtk9-dev"]),
            "paraview": out(["dpkg-query", "-W", "-f=${Version}", "paraview"])}
