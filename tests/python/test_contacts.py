"""Contact models of dem/contacts.py through LIGGGHTS: scripted head-on impacts
(tests/liggghts/in.impact) of light (75 um, 2500 kg/m3) and heavy (400 um, 5000 kg/m3)
particles, particle-particle and particle-wall, at 0.1, 1, 10 and 50 m/s, against the
module's formulas: restitution (separation / approach speed), contact time, maximum
overlap, and (Walton-Braun) the stored-energy term F (delta - delta_0) = F^2/k2 on the
measured unloading line. Walton-Braun (edinburgh/stiffness) and the spring-dashpot alternative; the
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

from drycoat import contacts
from drycoat.params import ParamError

TIER = "integration"  # tests/list_tests.py: unit runs no Gmsh, OpenFOAM or LIGGGHTS

SCRIPT = os.path.join(ROOT, "tests/liggghts/in.impact")
SPEEDS = (0.1, 1.0, 10.0, 50.0)
PARTICLES = {"light": (75e-6, 2500.0), "heavy": (400e-6, 5000.0)}
E = 0.85
# tolerances (relative): restitution 2 % (the issue's); contact and overlap time 1 % and
# maximum overlap 0.5 % at a resolved step (t_c/100); at the thesis' eq. 3.1 step (43 steps
# per particle pair, 62 per wall contact) 2 %, 2 % and 1 %
TOL_RESOLVED = {"e": 0.02, "t": 0.01, "delta": 0.005}
TOL_EQ31 = {"e": 0.02, "t": 0.02, "delta": 0.01}
# at the guard's limit (10 steps per half period of the stiffest spring): what it lets through
TOL_GUARD = {"e": 0.05, "t": 0.1, "delta": 0.05}

TABLE = []      # printed at the end: (model, particles, pair, dt label, v, e, t_c, t_ov, delta_max/d)


def write_square_stl(path, half):
    """The wall plane x = 0 as a mesh: a square |y|, |z| <= half of two triangles."""
    import meshio
    pts = [[0.0, -half, -half], [0.0, half, -half], [0.0, half, half], [0.0, -half, half]]
    meshio.write(path, meshio.Mesh(pts, [("triangle", [[0, 1, 2], [0, 2, 3]])]), file_format="stl", binary=False)


def impacts(p, particle, wall, dt, words_lines=None, speeds=SPEEDS, mesh=False):
    """Run one LIGGGHTS batch: one impact per speed, particle pairs (wall False) or onto
    the wall plane x = 0 (a primitive wall, or with mesh a 2-triangle STL of the wall type).
    words_lines: (property lines, (model, settings) words) instead of p's model
    (hooke/hysteresis). Returns pair, [dict(v, e, t_c, t_ov, delta_max, tunnelled)]."""
    d, rho = particle
    pair = contacts.contact_pairs(p, [particle])[1 if wall else 0]
    walls = "mesh n_meshes 1 meshes plane" if mesh else "primitive type 2 xplane 0.0"
    if words_lines is None:
        lines, wall_line = contacts.input_lines(p, [particle]), contacts.wall_fix(p, "wall", walls)
        t_end = contacts.overlap_time(pair)
    else:
        (lines, (model, settings)) = words_lines
        lines = lines + [f"pair_style gran {model} {settings}", "pair_coeff * *"]
        wall_line = f"fix wall all wall/gran {model} {walls} {settings}"
        t_end = 3 * contacts.overlap_time(pair)
    # free flight before the touch, mid-step (a touch exactly on a step would give the dashpot
    # a whole step of v dt at zero overlap or none)
    t0 = 5.5 * dt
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
            if wall and mesh:
                stl = os.path.join(tmp, "plane.stl")
                write_square_stl(stl, spacing * len(speeds))
                f.write(f"fix plane all mesh/surface file {stl} type 2 curvature 1e-6\n")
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
        r = measure(delta, force, v_after, v, dt)
        if pair.model == "spring-dashpot":
            r["t_c"] = r["t_ov"]        # the dashpot pulls in the last part: the contact ends at delta = 0
        res.append(dict(v=v, tunnelled=tunnelled, delta=delta, force=force, **r))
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
        # a tunnelled impact: its measured overlap means nothing, the formula's is shown
        dd = (contacts.max_overlap(pair, r["v"]) if r["tunnelled"] else r["delta_max"]) / d
        TABLE.append((model, name, "wall" if pair.wall else "pair", label, r["v"], r["e"], r["t_c"], r["t_ov"],
                      dd, r["tunnelled"]))


def tearDownModule():
    print("\nmeasured head-on impacts (t_c: contact force; t_ov: overlap; delta_max/d)")
    print(f"{'model':18s} {'particle':8s} {'pair':5s} {'dt':10s} {'v m/s':>6s} {'e':>8s} {'t_c s':>10s} "
          f"{'t_ov s':>10s} {'dmax/d':>8s}")
    for m, n, pr, lab, v, e, tc, tov, dd, tun in TABLE:
        tc_s, tov_s = (f"{x:10.4g}" if x is not None else f"{'-':>10s}" for x in (tc, tov))
        if tun:
            print(f"{m:18s} {n:8s} {pr:5s} {lab:10s} {v:6.3g}  TUNNELLED through the wall (left at {-e:.3f} v "
                  f"beyond it; the formula's delta_max/d = {dd:.3f})")
            continue
        print(f"{m:18s} {n:8s} {pr:5s} {lab:10s} {v:6.3g} {e:8.5f} {tc_s} {tov_s} {dd:8.4f}")


class WaltonBraun(unittest.TestCase):
    p = dict(contacts.DEFAULTS)

    def check(self, name, wall, label, mesh=False):
        d, rho = PARTICLES[name]
        pair = contacts.contact_pairs(self.p, [(d, rho)])[1 if wall else 0]
        if label == "t_c/100":
            dt, tol = contacts.contact_time(pair) / 100, TOL_RESOLVED
        elif label == "guard":
            dt, tol = contacts.check_time_step(0.0, [pair]), TOL_GUARD
        else:
            dt, tol = contacts.thesis_time_step(contacts.sphere_mass(d, rho), self.p["kn"], self.p["restitution"],
                                                self.p["steps_per_collision"]), TOL_EQ31
        pair, res = impacts(self.p, (d, rho), wall, dt, mesh=mesh)
        record(self.p["contact_model"] + (" mesh" if mesh else ""), name, pair, label, res, d)
        for r in res:
            msg = f"{self.p['contact_model']} {name} {pair.name} v={r['v']} dt={dt:.3g}: {r}"
            if r["tunnelled"]:
                # the overlap would exceed the radius: the particle's centre crosses the wall
                self.assertTrue(wall and contacts.max_overlap(pair, r["v"]) > d / 2, msg)
                continue
            self.assertAlmostEqual(contacts.restitution(pair), E, places=12)
            self.assertAlmostEqual(r["e"] / E, 1, delta=tol["e"], msg=msg)
            self.assertAlmostEqual(r["t_c"] / contacts.contact_time(pair), 1, delta=tol["t"], msg=msg)
            self.assertAlmostEqual(r["t_ov"] / contacts.overlap_time(pair), 1, delta=tol["t"], msg=msg)
            self.assertAlmostEqual(r["delta_max"] / contacts.max_overlap(pair, r["v"]), 1, delta=tol["delta"],
                                   msg=msg)
            if label == "t_c/100" and self.p["contact_model"] == "walton-braun":
                self.check_stored_energy(r, msg)     # the spring-dashpot's force holds its dashpot
        return res

    def check_stored_energy(self, r, msg):
        """The stored-energy term F (delta - delta_0) on the measured unloading line: delta_0 where
        the force reaches zero (its last two positive samples extrapolated in delta), against
        contacts.stored_contact_energy (F^2/k2, k2 = k1/e^2)."""
        delta, force = r["delta"], r["force"]
        kmax = max(range(len(delta)), key=lambda k: delta[k])
        j = max(k for k, f in enumerate(force) if f > 0)
        d0 = delta[j] - force[j] * (delta[j - 1] - delta[j]) / (force[j - 1] - force[j])
        sel = range(kmax + 2, j - 1)
        self.assertGreater(len(sel), 20, msg)
        for k in sel:
            term = force[k] * (delta[k] - d0)
            want = float(contacts.stored_contact_energy(self.p, force[k], delta[k]))
            self.assertAlmostEqual(term / want, 1, delta=0.01, msg=f"{msg}: step {k}")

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

    def test_mesh_wall(self):
        """The chamber's walls are meshes: the same impacts on a 2-triangle STL."""
        self.check("light", True, "t_c/100", mesh=True)
        res = self.check("heavy", True, "t_c/100", mesh=True)
        self.assertEqual([r["tunnelled"] for r in res], [False, False, False, True])


class SpringDashpot(WaltonBraun):
    """The linear spring-dashpot alternative, kn = 2000 N/m, eta from e = 0.85 per pair."""
    p = {**contacts.DEFAULTS, "contact_model": "spring-dashpot"}

    def test_light_pair(self):
        self.check("light", False, "t_c/100")

    def test_light_wall(self):
        self.check("light", True, "t_c/100")
        self.check("light", True, "eq. 3.1")

    def test_heavy_pair(self):
        self.check("heavy", False, "t_c/100")

    def test_heavy_wall(self):
        res = self.check("heavy", True, "t_c/100")
        self.assertEqual([r["tunnelled"] for r in res], [False, False, False, True])


class GuardLimit(WaltonBraun):
    """Walton-Braun at the longest step the guard accepts (light particles)."""

    def test_light_pair(self):
        self.check("light", False, "guard")

    def test_light_wall(self):
        self.check("light", True, "guard")

    test_heavy_pair = test_heavy_wall = test_mesh_wall = None


class HookeHysteresis(unittest.TestCase):
    """The mapping the issue asked for: hooke/hysteresis with kn = 2000 N/m from Young's
    moduli, kn2kcMax = 1/e^2, kn2kc = 0, no damping. Its restitution follows Luding's
    k2(delta_max) (contacts.hysteresis_restitution), not e = 0.85: with phiF small the contact
    is elastic at k2Max (e -> 1); with delta* at the 50 m/s overlap e = 0.85 there only."""
    p = dict(contacts.DEFAULTS)

    def run_phi(self, wall, phi_f):
        d, rho = PARTICLES["light"]
        pair = contacts.contact_pairs(self.p, [(d, rho)])[1 if wall else 0]
        lines, words = contacts.hysteresis_lines(self.p, (d, rho), 50.0, phi_f)
        pair, res = impacts(self.p, (d, rho), wall, contacts.contact_time(pair) / 100, (lines, words))
        record(f"hyst. phiF={phi_f:.2g}", "light", pair, "t_c/100", res, d)
        for r in res:
            msg = f"phiF {phi_f} {pair.name} v={r['v']}: {r}"
            self.assertAlmostEqual(r["e"] / contacts.hysteresis_restitution(pair, r["v"], 1 / E ** 2, phi_f), 1,
                                   delta=0.005, msg=msg)
        return pair, res

    def test_small_phi_is_elastic(self):
        for wall in (False, True):
            pair, res = self.run_phi(wall, 1e-5)
            for r in res:
                self.assertGreater(r["e"], 0.99)

    def test_plastic_limit_at_tip_speed(self):
        d, _ = PARTICLES["light"]
        for wall in (False, True):
            pair = contacts.contact_pairs(self.p, [PARTICLES["light"]])[1 if wall else 0]
            K = 1 / E ** 2
            phi_f = contacts.max_overlap(pair, 50.0) * (K - 1) / (K * 2 * pair.r_star)
            pair, res = self.run_phi(wall, phi_f)
            # below delta*, loading is at kn: the Young's moduli give kn = 2000 N/m
            for r in res:
                self.assertAlmostEqual(r["delta_max"] / contacts.max_overlap(pair, r["v"]), 1, delta=0.005)
            self.assertAlmostEqual(res[-1]["e"], E, delta=0.02 * E)
            self.assertGreater(res[1]["e"], 0.99)        # 1 m/s: almost elastic


class Guard(unittest.TestCase):
    tier = "unit"      # no tool runs (tests/list_tests.py)

    def test_eq31_accepted_and_limit(self):
        p = contacts.DEFAULTS
        for name, (d, rho) in PARTICLES.items():
            pairs = contacts.contact_pairs(p, [(d, rho)])
            dt = contacts.thesis_time_step(contacts.sphere_mass(d, rho), p["kn"], p["restitution"],
                                           p["steps_per_collision"])
            limit = contacts.check_time_step(dt, pairs)
            # eq. 3.1 is pi sqrt(m*/k2)/n of the particle pair: the guard's time over n
            self.assertAlmostEqual(limit / dt, p["steps_per_collision"] / contacts.MIN_STEPS, places=9)
            print(f"\n{name}: eq. 3.1 dt = {dt:.4g} s, guard limit {limit:.4g} s, "
                  f"t_c pair {contacts.contact_time(pairs[0]):.4g} s ({contacts.contact_time(pairs[0]) / dt:.1f} "
                  f"steps), wall {contacts.contact_time(pairs[1]):.4g} s ({contacts.contact_time(pairs[1]) / dt:.1f})")
            with self.assertRaises(ParamError) as cm:
                contacts.check_time_step(1.01 * limit, pairs)
            msg = str(cm.exception)
            self.assertIn(f"dt={1.01 * limit:.3g}: too long for the stiffest contact, 1-1", msg)
            self.assertIn(f"accepted dt <= {limit:.3g} s", msg)

    def test_stiffest_of_several_types(self):
        p = {**contacts.DEFAULTS, "contact_model": "spring-dashpot"}
        pairs = contacts.contact_pairs(p, [PARTICLES["heavy"], PARTICLES["light"]])
        self.assertEqual([q.name for q in pairs], ["1-1", "1-2", "2-2", "1-wall", "2-wall"])
        with self.assertRaises(ParamError) as cm:
            contacts.check_time_step(2e-7, pairs)
        self.assertIn("stiffest contact, 2-2", str(cm.exception))


class Tunnelling(unittest.TestCase):
    """contacts.tunnelling_speed and kn_for_speed against LIGGGHTS head-on impacts on a mesh
    wall (the chamber's walls are meshes), both models, heavy particles at kn = 2000 N/m:
    3 % below the tunnelling speed the particle comes back, 3 % above it passes through;
    at kn_for_speed(v) the impact at v overlaps d/2 (measured, 0.5 %)."""

    def run_model(self, model):
        p = {**contacts.DEFAULTS, "contact_model": model}
        d, rho = PARTICLES["heavy"]
        wall = contacts.contact_pairs(p, [(d, rho)])[1]
        vt = contacts.tunnelling_speed(wall, d)
        dt = contacts.contact_time(wall) / 100
        _, res = impacts(p, (d, rho), True, dt, speeds=(0.97 * vt, 1.03 * vt), mesh=True)
        self.assertEqual([r["tunnelled"] for r in res], [False, True], f"{model}: v_t = {vt:.4g} m/s")
        self.assertAlmostEqual(res[0]["delta_max"] / d, 0.5 * 0.97, delta=0.005 * 0.5, msg=model)
        kn = contacts.kn_for_speed(p, wall, 2 * vt, d)
        q = dict(p, kn=kn)
        wall_q = contacts.contact_pairs(q, [(d, rho)])[1]
        _, res = impacts(q, (d, rho), True, contacts.contact_time(wall_q) / 100, speeds=(2 * vt,), mesh=True)
        self.assertAlmostEqual(res[0]["delta_max"] / (d / 2), 1, delta=0.005, msg=f"{model} kn {kn:.4g}")
        return vt

    def test_walton_braun(self):
        # loading spring k1: delta_max = v sqrt(m/k1), so v_t = (d/2) sqrt(k1/m)
        d, rho = PARTICLES["heavy"]
        vt = self.run_model("walton-braun")
        self.assertAlmostEqual(vt, d / 2 * math.sqrt(2000 / contacts.sphere_mass(d, rho)), delta=1e-9 * vt)

    def test_spring_dashpot(self):
        self.run_model("spring-dashpot")


class Mapping(unittest.TestCase):
    tier = "unit"      # no tool runs (tests/list_tests.py)

    def test_params(self):
        p = contacts.parse_params(["contact_model=spring-dashpot", "mu_wall=0.5"])
        self.assertEqual((p["contact_model"], p["kn"], p["restitution"], p["mu"], p["mu_wall"],
                          p["steps_per_collision"]), ("spring-dashpot", 2000.0, 0.85, 0.4, 0.5, 40))
        with self.assertRaises(ParamError):
            contacts.parse_params(["contact_model=hooke/hysteresis"])

    def test_property_lines(self):
        p = contacts.DEFAULTS
        lines = contacts.property_lines(p, [PARTICLES["light"], PARTICLES["heavy"]])
        byname = {ln.split()[4]: ln.split()[5:] for ln in lines}
        self.assertEqual(byname["LoadingStiffness"], ["peratomtypepair", "3"] + ["2000"] * 9)
        self.assertEqual(byname["UnloadingStiffness"][2:], [f"{1 / 0.85 ** 2:.10g}"] * 9)
        self.assertEqual(byname["coefficientRestitution"][2:], ["1"] * 9)      # no damping
        self.assertEqual(byname["coefficientAdhesionStiffness"][2:], ["0"] * 9)
        # types 1, 2 particles, 3 the walls: 0.4 between particles, 0.8 with a wall
        self.assertEqual(byname["coefficientFriction"][2:], ["0.4", "0.4", "0.8", "0.4", "0.4", "0.8",
                                                             "0.8", "0.8", "0.8"])
        sd = contacts.property_lines({**p, "contact_model": "spring-dashpot"}, [PARTICLES["light"],
                                                                                  PARTICLES["heavy"]])
        g = [float(x) for x in {ln.split()[4]: ln.split()[7:] for ln in sd}["gamman_abs"]]
        self.assertEqual(g[1], g[3])                                      # symmetric
        m1, m2 = (contacts.sphere_mass(*PARTICLES[k]) for k in ("light", "heavy"))
        self.assertAlmostEqual(g[1] / contacts.damping(2000, m1 * m2 / (m1 + m2), 0.85), 1, places=8)
        self.assertAlmostEqual(g[5] / contacts.damping(2000, m2, 0.85), 1, places=8)   # heavy-wall: m* = m
        self.assertIn("wall/gran model edinburgh/stiffness tangential history mesh n_meshes 1 meshes w fixKc on",
                      contacts.wall_fix(p, "walls", "mesh n_meshes 1 meshes w"))

    def test_formulas(self):
        for model in contacts.MODELS:
            pair = contacts.Pair("1-1", model, 1e-9, 1e-5, 2000.0, 0.85, 0.4, False)
            self.assertAlmostEqual(contacts.restitution(pair), 0.85, places=12)
        pair = contacts.Pair("1-1", "walton-braun", 1e-9, 1e-5, 2000.0, 0.85, 0.4, False)
        self.assertAlmostEqual(contacts.contact_time(pair), math.pi / 2 * math.sqrt(1e-9 / 2000) * 1.85, places=20)


if __name__ == "__main__":
    unittest.main()
