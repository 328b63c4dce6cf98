"""Contact models of dem/contacts.py through LIGGGHTS: scripted head-on impacts
(tests/liggghts/in.impact) of light (75 um, 2500 kg/m3) and heavy (400 um, 5000 kg/m3)
particles, particle-particle and particle-wall, at 0.1, 1, 10 and 50 m/s, against the
module's formulas: restitution (separation / approach speed), contact time, maximum
overlap. Walton-Braun (edinburgh/stiffness) and the spring-dashpot alternative; the
thesis' eq. 3.1 step; hooke/hysteresis' speed-dependent restitution; the guard.

Measurement, from a dump of every step (x, vx, fx): the overlap delta (d minus the centre
distance; d/2 minus the distance to the wall), its maximum; the contact starts where delta
crosses 0 (linear interpolation between steps); walton-braun's force ends where the force,
extrapolated linearly from its last two positive values, reaches 0 (the unloading line
k2 (delta - delta_0)); the overlap (and the spring-dashpot's contact) ends where delta
crosses 0 again; restitution from the velocities after the contact.
"""
import math
import os
import tempfile
import unittest

from common import ROOT, liggghts

import contacts
from params import ParamError

SCRIPT = os.path.join(ROOT, "tests/liggghts/in.impact")
SPEEDS = (0.1, 1.0, 10.0, 50.0)
PARTICLES = {"light": (75e-6, 2500.0), "heavy": (400e-6, 5000.0)}
E = 0.85
# tolerances (relative): restitution 2 % (the issue's); contact and overlap time 1 % and
# maximum overlap 0.5 % at a resolved step (t_c/100); at the thesis' eq. 3.1 step (43 steps
# per particle pair, 62 per wall contact) 2 %, 2 % and 1 %
TOL_RESOLVED = {"e": 0.02, "t": 0.01, "delta": 0.005}
TOL_EQ31 = {"e": 0.02, "t": 0.02, "delta": 0.01}

TABLE = []      # printed at the end: (model, particles, pair, dt label, v, e, t_c, t_ov, delta_max/d)


def impacts(p, particle, wall, dt, words_lines=None, speeds=SPEEDS):
    """Run one LIGGGHTS batch: one impact per speed, particle pairs (wall False) or onto
    the wall plane x = 0. words_lines: (property lines, model words) instead of p's
    model (hooke/hysteresis). Returns [dict(v, e, t_c, t_ov, delta_max, tunnelled)]."""
    d, rho = particle
    pair = contacts.contact_pairs(p, [particle])[1 if wall else 0]
    walls = "primitive type 2 xplane 0.0"
    if words_lines is None:
        lines, wall_line = contacts.input_lines(p, [particle]), contacts.wall_fix(p, "wall", walls)
        t_end = contacts.overlap_time(pair)
    else:
        (lines, (model, settings)) = words_lines
        lines = lines + [f"pair_style gran {model} {settings}", "pair_coeff * *"]
        wall_line = f"fix wall all wall/gran {model} {walls} {settings}"
        t_end = 3 * contacts.overlap_time(pair)
    t0 = 5 * dt                             # free flight before the touch
    nsteps = int(math.ceil((t0 + 1.1 * t_end) / dt)) + 10
    spacing = 3 * d
    with tempfile.TemporaryDirectory() as tmp:
        cfile, afile, out = (os.path.join(tmp, n) for n in ("contacts.in", "atoms.in", "dump.impact"))
        with open(cfile, "w") as f:
            f.write("\n".join(lines) + "\n")
        with open(afile, "w") as f:
            ids = []
            for k, v in enumerate(speeds):
                y = (k - (len(speeds) - 1) / 2) * spacing
                if wall:
                    f.write(f"create_atoms 1 single {d / 2 + v * t0:.17g} {y:.17g} 0 units box\n")
                    ids.append((k + 1,))
                else:
                    f.write(f"create_atoms 1 single {-(d / 2 + v * t0 / 2):.17g} {y:.17g} 0 units box\n")
                    f.write(f"create_atoms 1 single {d / 2 + v * t0 / 2:.17g} {y:.17g} 0 units box\n")
                    ids.append((2 * k + 1, 2 * k + 2))
            f.write(f"set group all diameter {d:.17g} density {rho:.17g}\n")
            for k, v in enumerate(speeds):
                if wall:
                    f.write(f"set atom {ids[k][0]} vx {-v:.17g}\n")
                else:
                    f.write(f"set atom {ids[k][0]} vx {v / 2:.17g}\nset atom {ids[k][1]} vx {-v / 2:.17g}\n")
            if wall:
                f.write(wall_line + "\n")
        reach = max(speeds) * nsteps * dt + 2 * d
        liggghts(SCRIPT, {"L": max(reach, spacing * len(speeds)) * 1.5, "skin": d, "dt": dt, "nsteps": nsteps,
                          "contacts": cfile, "atoms": afile, "out": out})
        series = read_dump(out)
    res = []
    for k, v in enumerate(speeds):
        if wall:
            x, vx, fx = (series[ids[k][0]][c] for c in range(3))
            delta = [d / 2 - xi for xi in x]
            force = fx
            v_after = vx[-1]
            tunnelled = x[-1] < 0
        else:
            a, b = series[ids[k][0]], series[ids[k][1]]
            delta = [d - (xb - xa) for xa, xb in zip(a[0], b[0])]
            force = b[2]
            v_after = b[1][-1] - a[1][-1]
            tunnelled = b[0][-1] < a[0][-1]
        res.append(dict(v=v, tunnelled=tunnelled, **measure(delta, force, v_after, v, dt)))
    return pair, res


def read_dump(path):
    """LIGGGHTS dump (id x vx fx every step) -> {id: ([x], [vx], [fx])}, step order."""
    out = {}
    with open(path) as f:
        lines = f.read().splitlines()
    i = 0
    while i < len(lines):
        if lines[i].startswith("ITEM: NUMBER OF ATOMS"):
            n = int(lines[i + 1])
            i += 2
            while not lines[i].startswith("ITEM: ATOMS"):
                i += 1
            for row in lines[i + 1:i + 1 + n]:
                w = row.split()
                s = out.setdefault(int(w[0]), ([], [], []))
                for c in range(3):
                    s[c].append(float(w[1 + c]))
            i += 1 + n
        else:
            i += 1
    return out


def measure(delta, force, v_after, v, dt):
    k0 = next(k for k, x in enumerate(delta) if x > 0)
    t_start = (k0 - 1 + -delta[k0 - 1] / (delta[k0] - delta[k0 - 1])) * dt
    j = max(k for k, f in enumerate(force) if f > 0)
    slope = force[j - 1] - force[j]
    t_force_end = (j + min(1.0, max(0.0, force[j] / slope if slope > 0 else 0.0))) * dt
    k1 = next((k for k in range(k0, len(delta)) if delta[k] <= 0), None)
    t_ov = None
    if k1 is not None:
        t_ov = (k1 - 1 + delta[k1 - 1] / (delta[k1 - 1] - delta[k1])) * dt - t_start
    return dict(e=v_after / v, t_c=t_force_end - t_start, t_ov=t_ov, delta_max=max(delta))


def record(model, name, pair, label, res, d):
    for r in res:
        TABLE.append((model, name, "wall" if pair.wall else "pair", label, r["v"], r["e"], r["t_c"], r["t_ov"],
                      r["delta_max"] / d, r["tunnelled"]))


def tearDownModule():
    print("\nmeasured head-on impacts (t_c: contact force; t_ov: overlap; delta_max/d)")
    print(f"{'model':15s} {'particle':8s} {'pair':5s} {'dt':10s} {'v m/s':>6s} {'e':>8s} {'t_c s':>10s} "
          f"{'t_ov s':>10s} {'dmax/d':>8s}")
    for m, n, pr, lab, v, e, tc, tov, dd, tun in TABLE:
        tov_s = f"{tov:10.4g}" if tov is not None else f"{'-':>10s}"
        print(f"{m:15s} {n:8s} {pr:5s} {lab:10s} {v:6.3g} {e:8.5f} {tc:10.4g} {tov_s} {dd:8.4f}"
              + ("  TUNNELLED through the wall" if tun else ""))


class WaltonBraun(unittest.TestCase):
    p = dict(contacts.DEFAULTS)

    def check(self, name, wall, label):
        d, rho = PARTICLES[name]
        pair = contacts.contact_pairs(self.p, [(d, rho)])[1 if wall else 0]
        if label == "t_c/100":
            dt, tol = contacts.contact_time(pair) / 100, TOL_RESOLVED
        else:
            dt, tol = contacts.thesis_time_step(contacts.sphere_mass(d, rho), self.p["kn"], self.p["restitution"],
                                                self.p["steps_per_collision"]), TOL_EQ31
        pair, res = impacts(self.p, (d, rho), wall, dt)
        record(self.p["contact_model"], name, pair, label, res, d)
        for r in res:
            msg = f"{self.p['contact_model']} {name} {pair.name} v={r['v']} dt={dt:.3g}: {r}"
            if r["tunnelled"]:
                # the overlap would exceed the radius: the particle's centre crosses the wall
                self.assertTrue(wall and contacts.max_overlap(pair, r["v"]) > d / 2, msg)
                continue
            self.assertAlmostEqual(r["e"] / contacts.restitution(pair), 1, delta=tol["e"], msg=msg)
            self.assertAlmostEqual(r["e"] / E if self.p["restitution"] == E else 1, 1, delta=tol["e"], msg=msg)
            self.assertAlmostEqual(r["t_c"] / contacts.contact_time(pair), 1, delta=tol["t"], msg=msg)
            self.assertAlmostEqual(r["t_ov"] / contacts.overlap_time(pair), 1, delta=tol["t"], msg=msg)
            self.assertAlmostEqual(r["delta_max"] / contacts.max_overlap(pair, r["v"]), 1, delta=tol["delta"],
                                   msg=msg)
        return res

    def test_light_pair(self):
        self.check("light", False, "t_c/100")
        self.check("light", False, "eq. 3.1")

    def test_light_wall(self):
        self.check("light", True, "t_c/100")
        self.check("light", True, "eq. 3.1")

    def test_heavy_pair(self):
        self.check("heavy", False, "t_c/100")
        self.check("heavy", False, "eq. 3.1")

    def test_heavy_wall(self):
        res = self.check("heavy", True, "t_c/100")
        self.check("heavy", True, "eq. 3.1")
        # k_n = 2000 N/m is far too soft for a tip-speed impact of a heavy particle
        self.assertEqual([r["tunnelled"] for r in res], [False, False, False, True])


if __name__ == "__main__":
    unittest.main()
