#!/usr/bin/python3
"""Cost of fix contact/events and fix exit/zone in a bed (tests/liggghts/in.events_bed):
spheres (d = 1 mm) created on a lattice in the annulus between a hub (r = 10 mm) and a
casing (r = 30 mm), falling under gravity onto a floor and colliding; exit arc 0..60 deg.
Three runs of the same scene, one core: no counting fix, contact/events, contact/events +
exit/zone. Prints particle-steps/s of each and the fixes' own time per particle-step (from
their summary lines).

    tests/bench/bench_events.py [layers=3] [steps=1000]
"""
import os
import re
import subprocess
import sys
import tempfile

ROOT = os.path.abspath(os.path.join(os.path.dirname(__file__), "..", ".."))
DRIVER = os.path.join(os.environ.get("DRYCOAT_BUILD", os.path.join(ROOT, "build")), "coupling", "liggghts",
                      "drycoat-liggghts")

BED = os.path.join(ROOT, "tests", "liggghts", "in.events_bed")


def run(tmp, events, exit_zone, layers, steps):
    cmd = ["stdbuf", "-o0", DRIVER, "-in", BED, "-log", "none", "-var", "layers", str(layers), "-var", "nsteps",
           str(steps), "-var", "events", str(events), "-var", "exit", str(exit_zone), "-var", "out",
           os.path.join(tmp, "counts")]
    r = subprocess.run(cmd, capture_output=True, text=True, cwd=tmp)
    if r.returncode != 0:
        sys.exit(f"LIGGGHTS failed\n{r.stdout[-2000:]}{r.stderr[-2000:]}")
    loop = re.search(r"Loop time of ([0-9.eE+-]+) on 1 procs for (\d+) steps with (\d+) atoms", r.stdout)
    t, n, atoms = float(loop.group(1)), int(loop.group(2)), int(loop.group(3))
    fix_t = {m.group(1): float(m.group(2)) for m in
             re.finditer(r"fix (contact/events|exit/zone) summary: .*?time in the fix ([0-9.eE+-]+) s", r.stdout)}
    summary = [ln for ln in r.stdout.splitlines() if "summary" in ln]
    return t, n, atoms, fix_t, summary


def main():
    layers = int(sys.argv[1]) if len(sys.argv) > 1 else 3
    steps = int(sys.argv[2]) if len(sys.argv) > 2 else 1000
    variants = [("plain", 0, 0), ("events", 1, 0), ("events+exit", 1, 1)]
    with tempfile.TemporaryDirectory() as tmp:
        base = None
        for name, events, exit_zone in variants:
            t, n, atoms, fix_t, summary = run(tmp, events, exit_zone, layers, steps)
            ps = atoms * n
            base = base or t
            costs = ", ".join(f"{k} {1e9 * v / ps:.1f} ns/particle-step" for k, v in fix_t.items())
            print(f"{name:12s} {atoms} atoms x {n} steps: {t:.3g} s, {ps / t / 1e6:.3g} M particle-steps/s "
                  f"({t / base:.3f} x plain){'; ' + costs if costs else ''}")
            for s in summary:
                print("    " + s)


if __name__ == "__main__":
    main()
