#!/usr/bin/python3
"""The README's first command on a bare Debian 12 machine, for real (ctest label `fresh`).

CI runs where every package is already installed, so it cannot see a broken bare machine
(the README's first command was broken for four days: Allrun imported numpy before setup).
This test builds one:

  1. debootstrap --variant=minbase bookworm into a scratch folder (~65 s), with the host's
     apt sources, apt.conf.d, resolv.conf and hosts; proc mounted, /dev, /dev/pts, /dev/shm
     and /sys bound (mpirun needs them);
  2. apt-get install python3 git in it: the new user's machine (~45 s);
  3. git clone of this checkout's HEAD into it (what a user clones: committed files only);
  4. in the chroot, with Python's standard library only: ./Allrun --help, --list,
     air --help, air --dry-run and a refused parameter, each must answer;
  5. ./Allrun --setup air, the README's first command (setup ~8 min, build, the air field):
     its pitot table must appear and the run must end with "drycoat: done".

Everything is unmounted and removed at the end, also when a step fails. Needs root.
Usage: fresh_machine.py [--keep] [--skip-setup]   (--skip-setup: steps 1-4 only, ~3 min)
"""
import os
import shutil
import subprocess
import sys
import tempfile
import time

ROOT = os.path.abspath(os.path.join(os.path.dirname(__file__), "..", ".."))
MIRROR = "http://deb.debian.org/debian"
HOST_FILES = ["etc/resolv.conf", "etc/hosts"]
HOST_DIRS = ["etc/apt/sources.list.d", "etc/apt/apt.conf.d"]
BINDS = ["dev", "dev/pts", "dev/shm", "sys"]


def step(title, cmd, timeout, env=None, **kw):
    t0 = time.time()
    print(f"fresh: {title} ...", flush=True)
    r = subprocess.run(cmd, capture_output=True, text=True, errors="replace", timeout=timeout, env=env, **kw)
    print(f"fresh: {title}: exit {r.returncode} in {time.time() - t0:.0f} s", flush=True)
    return r


def fail(msg, r=None):
    print(f"fresh: FAILED: {msg}", flush=True)
    if r is not None:
        print("---- stdout (tail)\n" + r.stdout[-4000:] + "\n---- stderr (tail)\n" + r.stderr[-3000:], flush=True)
    return 1


def mounted(path):
    with open("/proc/mounts") as f:
        return any(line.split()[1] == path for line in f)


def teardown(root, keep):
    for m in reversed(["proc"] + BINDS):
        p = os.path.join(root, m)
        if mounted(p):
            subprocess.run(["umount", "-l", p])
    if not keep:
        shutil.rmtree(root, ignore_errors=True)
    else:
        print(f"fresh: kept {root}")


def chroot(root, shell_cmd, title, timeout):
    """A login-like shell in the chroot: a clean environment, PATH of a new Debian machine."""
    env = {"PATH": "/usr/local/sbin:/usr/local/bin:/usr/sbin:/usr/bin:/sbin:/bin", "HOME": "/root",
           "LANG": "C.UTF-8", "DEBIAN_FRONTEND": "noninteractive", "TERM": "dumb"}
    return step(title, ["chroot", root, "/bin/bash", "-c", shell_cmd], timeout, env=env)


def main(argv):
    keep, skip_setup = "--keep" in argv, "--skip-setup" in argv
    if os.geteuid() != 0:
        return fail("needs root (debootstrap, chroot, mounts)")
    if not shutil.which("debootstrap"):
        return fail("debootstrap is not installed (.ci/setup installs it)")
    root = tempfile.mkdtemp(prefix="drycoat-fresh-", dir="/var/tmp")
    t_all = time.time()
    try:
        r = step("debootstrap --variant=minbase bookworm", ["debootstrap", "--variant=minbase", "bookworm", root,
                                                             MIRROR], 900)
        if r.returncode != 0:
            return fail("debootstrap failed", r)
        for f in HOST_FILES:
            if os.path.exists("/" + f):
                shutil.copy2("/" + f, os.path.join(root, f))
        for d in HOST_DIRS:
            if os.path.isdir("/" + d):
                shutil.copytree("/" + d, os.path.join(root, d), dirs_exist_ok=True)
        subprocess.run(["mount", "-t", "proc", "proc", os.path.join(root, "proc")], check=True)
        for m in BINDS:
            os.makedirs(os.path.join(root, m), exist_ok=True)
            subprocess.run(["mount", "--bind", "/" + m, os.path.join(root, m)], check=True)
        r = chroot(root, "apt-get update -qq && apt-get install -y -qq --no-install-recommends python3 git "
                   "ca-certificates", "apt-get install python3 git (the bare machine)", 900)
        if r.returncode != 0:
            return fail("installing python3 and git in the chroot failed", r)
        r = step("git clone of HEAD", ["git", "clone", "-q", ROOT, os.path.join(root, "root", "drycoat")], 300)
        if r.returncode != 0:
            return fail("git clone failed", r)
        r = chroot(root, "python3 -c 'import numpy' 2>&1 || true", "numpy absent", 60)
        if "ModuleNotFoundError" not in r.stdout:
            return fail("numpy is importable in the bare chroot: the test would prove nothing", r)
        quick = [("./Allrun --help", "drycoat: run a scene"), ("./Allrun --list", "air "),
                 ("./Allrun air --help", "stages: mesh -> cfd -> pitot -> view"),
                 ("./Allrun air --dry-run", "mesh           would run")]
        for cmd, needle in quick:
            r = chroot(root, f"cd /root/drycoat && {cmd}", cmd, 120)
            if r.returncode != 0 or needle not in r.stdout or "Traceback" in r.stderr:
                return fail(f"`{cmd}` on the bare machine (exit {r.returncode})", r)
        r = chroot(root, "cd /root/drycoat && ./Allrun air rpm=-5", "./Allrun air rpm=-5 (refused)", 120)
        if r.returncode != 2 or "rpm" not in r.stderr or "Traceback" in r.stderr:
            return fail("a bad parameter on the bare machine was not refused in one line", r)
        if skip_setup:
            print(f"fresh: steps 1-4 passed in {time.time() - t_all:.0f} s (--skip-setup)")
            return 0
        r = chroot(root, "cd /root/drycoat && ./Allrun --setup air", "./Allrun --setup air (the README's first "
                   "command)", 3000)
        out = r.stdout + r.stderr
        with open(os.path.join(tempfile.gettempdir(), "drycoat-fresh-setup-air.log"), "w") as f:
            f.write(out)
        if r.returncode != 0:
            return fail("./Allrun --setup air failed on the fresh machine", r)
        if "verdict" not in out or "drycoat: done" not in out:
            return fail("./Allrun --setup air printed no pitot table, or no summary", r)
        table = os.path.join(root, "root", "drycoat-runs", "air", "report", "pitot.csv")
        if not os.path.exists(table):
            return fail(f"no pitot table at {table}", r)
        with open(table) as f:
            rows = f.read().strip().splitlines()
        print("fresh: pitot table of the fresh machine's air field:\n  " + "\n  ".join(rows[:8]))
        if len(rows) < 2:
            return fail("the pitot table is empty", r)
        print(f"fresh: passed in {time.time() - t_all:.0f} s")
        return 0
    except subprocess.TimeoutExpired as e:
        return fail(f"timed out: {e}")
    finally:
        teardown(root, keep)


if __name__ == "__main__":
    sys.exit(main(sys.argv[1:]))
