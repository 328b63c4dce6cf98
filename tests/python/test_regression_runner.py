"""The golden-regression runner (tests/regression/regress.py): it catches a deliberate
change beyond a tolerance, a reference band that stops passing and a missing value, and
lets a change within the tolerance pass."""
import copy
import os
import sys
import unittest

from common import ROOT

sys.path.insert(0, os.path.join(ROOT, "tests", "regression"))
import regress  # noqa: E402

TIER = "unit"  # tests/list_tests.py: unit runs no Gmsh, OpenFOAM or LIGGGHTS

REFERENCE = {"pitot.json": {"cases": [{"status": "converged", "rows": [
    {"quantity": "mean_air_speed", "computed": 24.76, "pass": False},
    {"quantity": "air_speed", "computed": 40.81, "pass": True}]}]}}
CHECKS = [{"key": "pitot.json:cases.*.rows.*.pass", "stays_true": True},
          {"key": "pitot.json:cases.*.rows.*.computed", "rel": 0.02},
          {"key": "pitot.json:cases.*.status", "exact": True}]


class Runner(unittest.TestCase):
    def verdicts(self, current):
        rows, fails = regress.compare(REFERENCE, current, CHECKS)
        return {k: v for k, _, _, v in rows}, fails

    def test_same_outputs_pass(self):
        _, fails = self.verdicts(copy.deepcopy(REFERENCE))
        self.assertEqual(fails, 0)

    def test_pipe_speed_30_percent_higher_fails(self):
        cur = copy.deepcopy(REFERENCE)
        cur["pitot.json"]["cases"][0]["rows"][0]["computed"] *= 1.3
        v, fails = self.verdicts(cur)
        self.assertEqual(fails, 1)
        self.assertTrue(v["pitot.json:cases.0.rows.0.computed"].startswith("FAIL"))

    def test_within_tolerance_passes(self):
        cur = copy.deepcopy(REFERENCE)
        cur["pitot.json"]["cases"][0]["rows"][1]["computed"] *= 1.01
        self.assertEqual(self.verdicts(cur)[1], 0)

    def test_a_band_that_stops_passing_fails_and_a_new_pass_is_noted(self):
        cur = copy.deepcopy(REFERENCE)
        cur["pitot.json"]["cases"][0]["rows"][1]["pass"] = False
        cur["pitot.json"]["cases"][0]["rows"][0]["pass"] = True
        v, fails = self.verdicts(cur)
        self.assertEqual(fails, 1)
        self.assertIn("no longer passes", v["pitot.json:cases.0.rows.1.pass"])
        self.assertIn("now passes", v["pitot.json:cases.0.rows.0.pass"])

    def test_missing_and_changed_words_fail(self):
        cur = copy.deepcopy(REFERENCE)
        del cur["pitot.json"]["cases"][0]["rows"][1]
        cur["pitot.json"]["cases"][0]["status"] = "diverged"
        v, fails = self.verdicts(cur)
        self.assertEqual(fails, 3)        # the missing row's two values and the status

    def test_every_case_folder_is_well_formed(self):
        for name in regress.cases():
            case = regress.load_case(name)
            self.assertTrue(case["command"][0])
            ref = regress.load_reference(name, case)
            self.assertEqual(sorted(ref), sorted(case["files"].values()), f"{name}: reference files")
            vals = regress.checked_values(ref, case["checks"])
            for chk in case["checks"]:       # every check covers at least one reference value
                self.assertTrue(any(c is chk for _, c in vals.values()), f"{name}: {chk['key']} covers nothing")


if __name__ == "__main__":
    unittest.main()
