#!/usr/bin/python3
"""Cost of the oscillating sector bed in the lab frame (walls a mesh turned by move/mesh
riggle, fix gravity) against the container frame (static mesh, fix frame/rotating with the
lab gravity), same particles, same steps, one core each, measured in one run of this script
(LIGGGHTS' loop times, the same drycoat-liggghts binary for both).

The scene is dem/sector.py's unary bed rebuilt by tests/python/frame_scene.py (1399 discs of
0.4 mm, R1 = 10 mm, R2 = 30 mm, 60 deg, 49 chords per arc, dt = t_c/20): discs on arcs with
random velocities, settled for `settle` s in the still container (not timed), then both
runs start from that state and oscillate at f with amplitude th0 for t s.
Also prints the bed's centre of mass in container coordinates at the end of both runs (a
sanity check: the two describe the same physics; a granular bed is chaotic, so they agree
only statistically).

With static=1 a third run times the still container (static walls, fix gravity, no
frame/rotating): the floor of the static-wall cost, so the fix's own share shows.

Usage: bench_frame.py [t=0.2] [settle=0.03] [f=2.6] [th0=30] [n=1399] [seed=1] [static=0]   (simulated seconds)"""
import math
import os
import random
import subprocess
import sys
import tempfile

ROOT = os.path.abspath(os.path.join(os.path.dirname(__file__), "..", ".."))
sys.path.insert(0, os.path.join(ROOT, "tests", "python"))
import frame_scene as fs  # noqa: E402

BUILD = os.environ.get("DRYCOAT_BUILD", os.path.join(ROOT, "build"))
DRIVER = os.path.join(BUILD, "coupling", "liggghts", "drycoat-liggghts")


def parse(argv):
    p = {"t": 0.2, "settle": 0.03, "f": 2.6, "th0": 30.0, "n": 1399, "seed": 1, "static": 0}
    for a in argv:
        k, _, v = a.partition("=")
        if k not in p or not v:
            sys.exit(f"bench_frame: unknown or empty parameter '{a}'; accepted: " + ", ".join(f"{k}=" for k in p))
        p[k] = type(p[k])(v)
    return p


def run(folder, var, frame):
    out = os.path.join(folder, f"final{frame}.dump")
    cmd = ["stdbuf", "-o0", "mpirun", "--allow-run-as-root", "--oversubscribe", "--bind-to", "none", "-np", "1",
           DRIVER, "-in", fs.INPUT, "-log", "none"]
    for k, v in dict(var, frame=frame, out=out).items():
        cmd += ["-var", k, str(v)]
    r = subprocess.run(cmd, capture_output=True, text=True, errors="replace", cwd=folder)
    if r.returncode != 0 or "ERROR" in r.stdout:
        sys.exit(f"bench_frame: LIGGGHTS failed (frame={frame}):\n{r.stdout[-3000:]}\n{r.stderr[-2000:]}")
    loops = [float(ln.split()[3]) for ln in r.stdout.splitlines() if ln.startswith("Loop time of")]
    # LIGGGHTS' breakdown of the last run: Pair, Neigh, Comm, Outpt, Other (= the fixes)
    parts = {}
    for ln in r.stdout.splitlines():
        w = ln.split()
        if len(w) > 4 and w[1] == "time" and w[2] == "(%)":
            parts[w[0]] = float(w[4])
    builds = [int(ln.split()[-1]) for ln in r.stdout.splitlines() if ln.startswith("Neighbor list builds")]
    return loops[-1], dict(parts, builds=builds[-1] if builds else 0), fs.last_snapshot(out)


def main():
    p = parse(sys.argv[1:])
    b = dict(fs.UNARY)
    dt = fs.time_step(b, 20)
    nsteps = int(round(p["t"] / dt))
    parts = fs.bed(b, p["n"], random.Random(p["seed"]))
    load0 = os.getloadavg()
    with tempfile.TemporaryDirectory() as d:
        var = fs.prepare(d, b, parts)
        var.update({"th0": p["th0"], "f": p["f"], "dt": dt})
        n_settle = int(round(p["settle"] / dt))
        if n_settle > 0:
            _, _, parts = run(d, dict(var, nsteps=n_settle, every=n_settle), 2)
            var.update(fs.prepare(d, b, parts))
        var.update({"nsteps": nsteps, "every": nsteps})
        lab_s, lab_wall, lab_xy = run(d, var, 0)
        frm_s, frm_wall, frm_xy = run(d, var, 1)
        if p["static"]:
            sta_s, sta_wall, _ = run(d, var, 2)
    load1 = os.getloadavg()
    n = len(parts)
    th = fs.riggle_angle(p["th0"], p["f"], dt, [nsteps])[0]
    c, s = math.cos(th), math.sin(th)
    lab_c = [(c * q[0] + s * q[1], -s * q[0] + c * q[1]) for q in lab_xy]     # R(-theta) x_lab

    def com(xy):
        return sum(q[0] for q in xy) / len(xy) * 1e3, sum(q[1] for q in xy) / len(xy) * 1e3
    ps_lab, ps_frm = n * nsteps / lab_s, n * nsteps / frm_s

    def split(t):
        return (f"pair {t.get('Pair', 0):.1f} s, neigh {t.get('Neigh', 0):.1f} s, other (fixes: walls, mesh, "
                f"integration, frame) {t.get('Other', 0):.1f} s, {t['builds']} neighbour builds")
    print(f"sector bed, {n} discs of {b['d'] * 1e3:g} mm, f = {p['f']} Hz, theta0 = {p['th0']} deg, "
          f"settled {p['settle']} s, then {nsteps} steps of {dt:.4g} s ({p['t']} s), one core each")
    print(f"  lab frame, move/mesh riggle:        loop {lab_s:7.2f} s  {ps_lab / 1e6:6.2f} M particle-steps/s")
    print(f"      {split(lab_wall)}")
    print(f"  container frame, frame/rotating:    loop {frm_s:7.2f} s  {ps_frm / 1e6:6.2f} M particle-steps/s")
    print(f"      {split(frm_wall)}")
    if p["static"]:
        print(f"  still container, no frame/rotating: loop {sta_s:7.2f} s  "
              f"{n * nsteps / sta_s / 1e6:6.2f} M particle-steps/s")
        print(f"      {split(sta_wall)}")
        print(f"  frame/rotating's own cost: about "
              f"{(frm_wall.get('Other', 0) - sta_wall.get('Other', 0)) / (n * nsteps) * 1e9:.0f} "
              f"ns per particle-step (difference of the 'other' times; "
              "the bed moves differently in the still container)")
    print(f"  ratio frame/rotating vs moving mesh: {ps_frm / ps_lab:.2f}x")
    print(f"  centre of mass at the end, container coordinates (mm): lab ({com(lab_c)[0]:.3f}, {com(lab_c)[1]:.3f}), "
          f"frame ({com(frm_xy)[0]:.3f}, {com(frm_xy)[1]:.3f})")
    print(f"  load average (1 min) before {load0[0]:.2f}, after {load1[0]:.2f} on {os.cpu_count()} cores")


if __name__ == "__main__":
    main()
