"""Our fixes continue after read_restart as the uninterrupted run, the way the DEM stages
resume after a kill (dem/liggghts_run.run_phase): a run writes `restart S restart.<x>.*`, a
second input reads the file at step S with read_restart, defines the same fixes with the
same IDs and runs to the end with `run N upto`; its results are compared with one run
from 0 to N.
(a) tests/liggghts/in.restart_bed, 252 spheres falling, colliding and leaving through fix
    exit/zone's arc, undamped: the resumed run is bitwise the uninterrupted one at step N
    (positions, velocities, spins, fix contact/events' and exit/zone's per-atom counts and
    global vectors); the same continuation without the fixes' restart data (other fix IDs)
    differs, as it must (contacts of step S counted again with `initial count`, re-entry
    points of a re-seeded generator, totals from 0); contact/events written on two ranks
    and continued on two (bitwise) and on one;
(b) the same bed with normal damping and fix air/drag: LIGGGHTS evaluates the forces of
    the restart step again at read_restart's setup with the full-step velocities (the run
    had the half-step ones), so velocity-dependent forces differ there by O(dt) and the
    trajectories part; and a restart file written during a run holds the pair contact
    history of the step before. With fix restart/exact the continuation of the file the
    uninterrupted run wrote at step S is bitwise that run; without it (rf=0) the positions
    differ; the fix does not change an uninterrupted run; fix air/drag's cumulative
    statistics continue (particle-steps sampled);
(c) tests/liggghts/in.exit_zone in a frame turning at 165 rad/s (fix frame/rotating with
    velocities lab, exit/zone with frame_omega), restart at step 1000, re-entries at 1900:
    bitwise equal from the restart to the end -- the frame's clock continues (LIGGGHTS
    starts `time` at 0 after read_restart; the fixes set it back) and the velocities are
    not converted from the lab a second time."""
import math
import os
import re
import sys
import tempfile
import unittest

import numpy as np

from common import ROOT, liggghts

TIER = "integration"  # tests/list_tests.py: unit runs no Gmsh, OpenFOAM or LIGGGHTS

LIG = os.path.join(ROOT, "tests", "liggghts")
BED = os.path.join(LIG, "in.restart_bed")
EXIT = os.path.join(LIG, "in.exit_zone")
DT = 5e-6


def log(msg):
    print(msg, file=sys.stderr)


def read_dump(path):
    """LIGGGHTS custom dump (sorted by id) -> {step: array (natoms, ncols)}."""
    frames = {}
    with open(path) as f:
        blocks = f.read().split("ITEM: TIMESTEP\n")[1:]
    for b in blocks:
        lines = b.splitlines()
        n = int(lines[2])
        frames[int(lines[0])] = np.array([[float(v) for v in ln.split()] for ln in lines[8:8 + n]])
    return frames


def final_line(out):
    """'FINAL ev v1..v8 exit v1 v2 atoms n' -> (ev[8], exit[2], atoms)."""
    for line in out.splitlines():
        if line.startswith("FINAL "):
            w = line.split()
            return [float(v) for v in w[2:10]], [float(v) for v in w[11:13]], int(w[14])
    raise AssertionError(f"no FINAL line:\n{out[-3000:]}")


def thermo_at(out, step):
    """The thermo row of a step: step atoms ev[3] ev[4] ev[7] ev[8] exit[2]."""
    for line in out.splitlines():
        w = line.split()
        if len(w) == 7 and w[0] == str(step):
            return [float(v) for v in w]
    raise AssertionError(f"no thermo row at step {step}:\n{out[-3000:]}")


class BedRestart(unittest.TestCase):
    N, S = 4000, 2000          # steps of the run; the restart file's step

    def bed(self, tmp, resume, nsteps, every, gn, drag=0, out="final", script=BED, ranks=1, exit=1, rf=1):
        return liggghts(script, {"resume": resume, "nsteps": nsteps, "every": every, "gn": gn, "drag": drag,
                                 "out": out, "exit": exit, "px": ranks, "rf": rf}, nprocs=ranks, cwd=tmp).stdout

    def three(self, tmp, gn, drag, end):
        """The uninterrupted run to `end`, the run to S writing restart.bed.S, the continuation."""
        a = self.bed(tmp, 0, end, 0, gn, drag, "dump.A")
        b = self.bed(tmp, 0, self.S, self.S, gn, drag, "dump.B")
        self.assertTrue(os.path.exists(os.path.join(tmp, f"restart.bed.{self.S}")))
        c = self.bed(tmp, self.S, end, 0, gn, drag, "dump.C")
        fa, fc = read_dump(os.path.join(tmp, "dump.A")), read_dump(os.path.join(tmp, "dump.C"))
        self.assertEqual(sorted(fc), [end])           # the continuation dumps its last step only
        return a, b, c, fa[end], fc[end]

    def test_undamped_bed_continues_bitwise(self):
        with tempfile.TemporaryDirectory() as tmp:
            a, b, c, da, dc = self.three(tmp, 0, 0, self.N)
            # the same continuation without our fixes' restart data: other IDs
            with open(BED) as f:
                text = f.read()
            for old, new in (("fix             ev all", "fix             ev2 all"), ("f_ev[", "f_ev2["),
                             ("fix exit all", "fix exit2 all"), ("f_exit", "f_exit2")):
                self.assertIn(old, text)
                text = text.replace(old, new)
            other = os.path.join(tmp, "in.other_ids")
            with open(other, "w") as f:
                f.write(text)
            lost = self.bed(tmp, self.S, self.N, 0, 0, out="dump.L", script=other)
            dl = read_dump(os.path.join(tmp, "dump.L"))[self.N]
        ga, gc, gl = final_line(a), final_line(c), final_line(lost)
        at_s = thermo_at(b, self.S)     # step atoms pp pw (cumulative) pp pw (now) re-entries
        dx = np.abs(da[:, 1:4] - dl[:, 1:4]).max()
        log(f"\n  (a) undamped bed, {len(da)} spheres, restart at step {self.S} of {self.N}: uninterrupted "
            f"pp/pw events {ga[0][2]:.0f}/{ga[0][3]:.0f}, contact-steps {ga[0][4]:.0f}/{ga[0][5]:.0f}, "
            f"re-entries {ga[1][1]:.0f} ({at_s[6]:.0f} by step {self.S}, {at_s[4]:.0f} pp and {at_s[5]:.0f} pw "
            f"contacts going on then); continued: {'bitwise equal' if np.array_equal(da, dc) else 'DIFFERENT'} "
            f"(all {da.shape[1]} dump columns), global vectors {'equal' if ga == gc else gc}; continued "
            f"without the restart data: pp/pw events {gl[0][2]:.0f}/{gl[0][3]:.0f} (from step {self.S}, its "
            f"contacts counted again) against {ga[0][2] - at_s[2]:.0f}/{ga[0][3] - at_s[3]:.0f}, re-entries "
            f"{gl[1][1]:.0f}, positions off by up to {dx / 1e-3:.2g} d")
        for fix, style in (("ev", "contact/events"), ("exit", "exit/zone")):
            self.assertIn(f"Resetting global state of Fix {fix} Style {style} from restart file info", c)
        # their per-atom state is kept in fix property/atom <ID>_<name> (coupling/liggghts/per_atom.h)
        for prop in ("ev_events", "ev_partners1", "exit_reentries"):
            self.assertIn(f"Resetting per-atom state of Fix {prop} Style property/atom from restart file info", c)
        # the continuation starts from the state of step S (its setup counts nothing)
        self.assertIn(f"now {at_s[4]:.0f} pp and {at_s[5]:.0f} pw contacts", c)
        self.assertIn(f"{at_s[6]:.0f} re-entries so far", c)
        # a test that means something: contacts going on at S, events and re-entries on both sides
        self.assertGreater(at_s[4], 0)
        self.assertGreater(at_s[5], 0)
        self.assertGreater(ga[0][2] - at_s[2], 100)
        self.assertGreater(ga[0][3] - at_s[3], 100)
        self.assertGreater(at_s[6], 5)
        self.assertGreater(ga[1][1] - at_s[6], 2)
        self.assertEqual(ga[2], len(da))
        # bitwise: x, v, omega, per-atom pp/pw events and re-entries; the global vectors
        self.assertTrue(np.array_equal(da, dc))
        self.assertEqual(ga, gc)
        # the per-atom counts add up to the global ones
        self.assertEqual(da[:, 10].sum(), 2 * ga[0][2])
        self.assertEqual(da[:, 11].sum(), ga[0][3])
        self.assertEqual(da[:, 12].sum(), ga[1][1])
        # without the restart data: counters from 0 and the contacts of step S counted as
        # events at once ('initial count'); re-entry points from a generator seeded again
        lost_s = thermo_at(lost, self.S)
        self.assertEqual(lost_s[2:4], at_s[4:6])
        self.assertEqual(lost_s[6], 0)
        self.assertGreater(dx, 1e-4)

    def test_damped_bed_with_drag_continues_bitwise(self):
        # the restart file written during the uninterrupted run itself (at step S of S + 500),
        # with fix restart/exact (rf=1) and without it (rf=0)
        end = self.S + 500
        dumps = {}
        with tempfile.TemporaryDirectory() as tmp:
            for rf in (1, 0):
                a = self.bed(tmp, 0, end, self.S, 0.003, 1, f"dump.A{rf}", rf=rf)
                c = self.bed(tmp, self.S, end, 0, 0.003, 1, f"dump.C{rf}", rf=rf)
                dumps[rf] = (a, c, read_dump(os.path.join(tmp, f"dump.A{rf}"))[end],
                             read_dump(os.path.join(tmp, f"dump.C{rf}"))[end])
        a, c, da, dc = dumps[1]
        a0, c0, da0, dc0 = dumps[0]
        ga, gc = final_line(a), final_line(c)
        dxn = np.abs(da[:, 1:4] - dc0[:, 1:4]).max()
        dvn = np.abs(da[:, 4:7] - dc0[:, 4:7]).max()
        sampled = [re.search(r"fix air/drag summary: (\d+) particle-steps sampled, (\d+) outside", t) for t in (a, c)]
        self.assertTrue(all(sampled), c[-3000:])
        re_mean = [float(re.search(r"mean Re ([0-9.eE+-]+),", t).group(1)) for t in (a, c)]
        log(f"\n  (b) damped bed with air drag, restart file of step {self.S} written by the run to {end}: continued "
            f"{'bitwise equal' if np.array_equal(da, dc) else 'DIFFERENT'}; the uninterrupted run with and without "
            f"fix restart/exact {'bitwise equal' if np.array_equal(da, da0) else 'DIFFERENT'}; continued without it: "
            f"positions off by up to {dxn / 1e-3:.2g} d, velocities by {dvn:.2g} m/s; pp/pw events "
            f"{ga[0][2]:.0f}/{ga[0][3]:.0f} and {gc[0][2]:.0f}/{gc[0][3]:.0f}, re-entries {ga[1][1]:.0f} and "
            f"{gc[1][1]:.0f}; air/drag: {sampled[0].group(1)} and {sampled[1].group(1)} particle-steps sampled, "
            f"mean Re {re_mean[0]:.6g} and {re_mean[1]:.6g}")
        self.assertIn("Resetting global state of Fix drag Style air/drag from restart file info", c)
        self.assertIn("Resetting per-atom state of Fix drag_cells Style property/atom from restart file info", c)
        self.assertIn(f"forces and torques of step {self.S} put back", c)
        self.assertNotIn("put back", c0)
        self.assertTrue(np.array_equal(da, da0))      # the fix does not change a run that is not resumed
        self.assertTrue(np.array_equal(da, dc))
        self.assertEqual(ga, gc)
        self.assertGreater(dxn, 0)                    # without it the continued run parts from it
        self.assertEqual(sampled[0].group(1), str(len(da) * (end + 1)))   # step 0 (the setup) to end
        self.assertEqual(sampled[0].groups(), sampled[1].groups())
        self.assertEqual(re_mean[1], re_mean[0])

    def test_two_ranks_continued_on_one(self):
        # contact/events alone (exit/zone runs on one rank): written on two ranks (particles
        # cross between them), continued on two and on one
        end = 3000
        with tempfile.TemporaryDirectory() as tmp:
            a = self.bed(tmp, 0, end, 0, 0, out="dump.A", ranks=2, exit=0)
            self.bed(tmp, 0, self.S, self.S, 0, out="dump.B", ranks=2, exit=0)
            c2 = self.bed(tmp, self.S, end, 0, 0, out="dump.C2", ranks=2, exit=0)
            c1 = self.bed(tmp, self.S, end, 0, 0, out="dump.C1", ranks=1, exit=0)
            da, d2, d1 = (read_dump(os.path.join(tmp, f))[end] for f in ("dump.A", "dump.C2", "dump.C1"))
        ga, g2, g1 = final_line(a), final_line(c2), final_line(c1)
        dx = np.abs(da[:, 1:4] - d1[:, 1:4]).max()
        log(f"\n  (a) two ranks, restart at step {self.S}, to {end}: pp/pw events {ga[0][2]:.0f}/{ga[0][3]:.0f}; "
            f"continued on two ranks {'bitwise equal' if np.array_equal(da, d2) else 'DIFFERENT'}, on one rank: "
            f"global vector {'equal' if g1 == ga else g1}, positions off by up to {dx / 1e-3:.2g} d")
        self.assertIn("2 by 1 by 1 MPI processor grid", a)
        self.assertIn("1 by 1 by 1 MPI processor grid", c1)
        self.assertTrue(np.array_equal(da, d2))
        self.assertEqual(ga, g2)
        # another decomposition sums the forces in another order: equal to round-off, and
        # the counts of this short continuation equal
        self.assertLess(dx, 1e-9)
        self.assertEqual(ga, g1)
        self.assertTrue(np.array_equal(da[:, 10:], d1[:, 10:]))


class FrameRestart(unittest.TestCase):
    """tests/liggghts/in.exit_zone as test_events_fixes.ExitZone.test_turning_frame: ten
    spheres flying out radially in a frame turning at W (90 deg when 1..8 reach the casing
    at step 1900), exit arc 0..180 deg in the lab."""
    W = 0.5 * math.pi / (1900 * DT)

    def test_turning_frame_continues_bitwise(self):
        from test_events_fixes import ExitZone
        ez = ExitZone()
        with open(EXIT) as f:
            text = f.read()
        text = text.replace("run             ${nsteps}\n", "restart         ${every} restart.ez.*\n"
                                                            "run             ${nsteps} upto\n")
        with tempfile.TemporaryDirectory() as tmp:
            ez.write_data(os.path.join(tmp, "initial.data"), ez.particles())
            fresh, resume = os.path.join(tmp, "in.fresh"), os.path.join(tmp, "in.resume")
            with open(fresh, "w") as f:
                f.write(text)
            with open(resume, "w") as f:
                f.write(text.replace("read_data       ${data}", "read_restart    ${data}"))
            base = {"omega": self.W, "arc1": 0, "arc2": 180, "seed": 7, "skin": 0, "kn": 100, "dt": DT}
            a = liggghts(fresh, dict(base, data="initial.data", nsteps=2500, every=10 ** 6, out="traj.A"), cwd=tmp)
            liggghts(fresh, dict(base, data="initial.data", nsteps=1000, every=1000, out="traj.B"), cwd=tmp)
            c = liggghts(resume, dict(base, data="restart.ez.1000", nsteps=2500, every=10 ** 6, out="traj.C"),
                         cwd=tmp)
            fa, fc = read_dump(os.path.join(tmp, "traj.A")), read_dump(os.path.join(tmp, "traj.C"))
        self.assertEqual(sorted(fc), list(range(1000, 2501)))
        same = all(np.array_equal(fa[s], fc[s]) for s in fc)
        first = {int(r[0]) for r in fc[2500] if r[8] > 0}
        log(f"\n  (c) turning frame ({self.W:.2f} rad/s), restart at step 1000: steps 1000..2500 "
            f"{'bitwise equal' if same else 'DIFFERENT'}; re-entered {sorted(first)}")
        self.assertIn("fix frame/rotating frame: simulation time set to 0.0050000000000000001 s at step 1000", c.stdout)
        self.assertIn("t = 0.005 s (time_offset 0): theta 0.826735 rad", c.stdout)
        self.assertNotIn("converted from the lab frame", c.stdout)
        self.assertIn("converted from the lab frame", a.stdout)
        self.assertEqual(sorted(first), [1, 2, 3, 4])
        self.assertTrue(same)


if __name__ == "__main__":
    unittest.main()
