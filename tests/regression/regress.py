#!/usr/bin/python3
"""Golden regressions (as Lethe does them): each case folder tests/regression/<case>/
holds `case.json` (the ./Allrun command, which output files are compared and with which
tolerances) and `reference/` (the golden outputs, committed). The runner runs the scene,
compares every checked value of the outputs with the reference and prints the
differences; it exits 1 if any value moved beyond its tolerance, a reference band that
passed no longer passes, or a checked value is missing.

  regress.py run CASE [CASE ...] [--runs DIR] [--reuse]   run and compare
  regress.py refresh CASE [--runs DIR] [--reuse]          run, show the diff, rewrite reference/
  regress.py list                                         the cases

case.json:
  {"command": ["air", "mesh=coarse"],          ./Allrun arguments (name= is added)
   "files": {"report/pitot.json": "pitot.json"},  run-folder file -> reference file name
   "checks": [{"key": "pitot.json:cases.*.rows.*.computed", "rel": 0.02},
              {"key": "pitot.json:cases.*.rows.*.pass", "stays_true": true},
              {"key": "pitot.json:cases.*.status", "exact": true}, ...]}
A key is "<reference file>:<path>", the path's parts separated by dots, list indices as
numbers, `*` matching any one part. A numeric check passes if |value - reference| <=
abs + rel |reference| (both default 0).

Runs go to --runs (default $DRYCOAT_REGRESSION_RUNS or build/regression-runs) as
regression-<case>; without --reuse the scene's own stages are redone (--force), so the
comparison is of this code's results. Scenes that reuse an air field find the one of an
earlier case in the same runs folder (the air-field cache).
"""
import argparse
import fnmatch
import json
import os
import shutil
import subprocess
import sys

HERE = os.path.dirname(os.path.abspath(__file__))
ROOT = os.path.dirname(os.path.dirname(HERE))


def cases():
    return sorted(d for d in os.listdir(HERE) if os.path.isfile(os.path.join(HERE, d, "case.json")))


def load_case(name):
    path = os.path.join(HERE, name, "case.json")
    if not os.path.exists(path):
        raise SystemExit(f"regress: no case '{name}'; cases: {', '.join(cases())}")
    with open(path) as f:
        return json.load(f)


def flatten(obj, prefix=""):
    """Nested JSON -> {"a.b.0.c": leaf}."""
    out = {}
    if isinstance(obj, dict):
        for k, v in obj.items():
            out.update(flatten(v, f"{prefix}{k}."))
    elif isinstance(obj, list):
        for i, v in enumerate(obj):
            out.update(flatten(v, f"{prefix}{i}."))
    else:
        out[prefix[:-1]] = obj
    return out


def matches(pattern, key):
    pp, kp = pattern.split("."), key.split(".")
    return len(pp) == len(kp) and all(a == "*" or a == b or fnmatch.fnmatchcase(b, a) for a, b in zip(pp, kp))


def checked_values(files, checks):
    """{file: parsed JSON} -> {"file:path": (value, check)} for every leaf a check covers."""
    out = {}
    for fname, data in files.items():
        for path, v in flatten(data).items():
            for chk in checks:
                f, _, pat = chk["key"].partition(":")
                if f == fname and matches(pat, path):
                    out[f"{fname}:{path}"] = (v, chk)
                    break
    return out


def compare(reference, current, checks):
    """reference, current: {file name: parsed JSON}. Returns (rows, failures): one row per
    checked value (key, reference, current, verdict) and the number of failures."""
    ref = checked_values(reference, checks)
    cur = checked_values(current, checks)
    rows, fails = [], 0
    for key, (rv, chk) in sorted(ref.items()):
        if key not in cur:
            rows.append((key, rv, None, "FAIL: missing"))
            fails += 1
            continue
        cv = cur[key][0]
        if chk.get("stays_true"):
            if rv is True and cv is not True:
                verdict = "FAIL: a band that passed no longer passes"
            elif rv is not True and cv is True:
                verdict = "ok (now passes: refresh the reference)"
            else:
                verdict = "ok"
        elif chk.get("exact") or not isinstance(rv, (int, float)) or isinstance(rv, bool):
            verdict = "ok" if cv == rv else "FAIL: changed"
        else:
            tol = chk.get("abs", 0.0) + chk.get("rel", 0.0) * abs(rv)
            d = cv - rv
            verdict = "ok" if isinstance(cv, (int, float)) and abs(d) <= tol else \
                f"FAIL: {d:+.4g} beyond +-{tol:.3g}"
        fails += verdict.startswith("FAIL")
        rows.append((key, rv, cv, verdict))
    for key in sorted(set(cur) - set(ref)):
        rows.append((key, None, cur[key][0], "new (not in the reference)"))
    return rows, fails


def print_rows(rows, only_changes=False):
    w = max([len(r[0]) for r in rows] + [10])
    for key, rv, cv, verdict in rows:
        if only_changes and rv == cv:
            continue
        fmt = (lambda v: f"{v:.6g}" if isinstance(v, float) else str(v))
        print(f"  {key:{w}}  {fmt(rv):>14} -> {fmt(cv):<14} {verdict}")


def run_case(name, case, runs, reuse):
    cmd = [os.path.join(ROOT, "Allrun"), *case["command"], f"name=regression-{name}", "--runs", runs]
    if not reuse:
        cmd.append("--force")
    print("regress: " + " ".join(cmd), flush=True)
    r = subprocess.run(cmd, text=True, capture_output=True)
    sys.stdout.write(r.stdout)
    sys.stderr.write(r.stderr)
    if r.returncode != 0:
        raise SystemExit(f"regress: case {name}: the scene failed (exit {r.returncode})")
    run = os.path.join(runs, f"regression-{name}")
    current = {}
    for src, dst in case["files"].items():
        path = os.path.join(run, src)
        if not os.path.exists(path):
            raise SystemExit(f"regress: case {name}: the run wrote no {src}")
        with open(path) as f:
            current[dst] = json.load(f)
    return run, current


def load_reference(name, case):
    ref = {}
    for dst in case["files"].values():
        path = os.path.join(HERE, name, "reference", dst)
        if os.path.exists(path):
            with open(path) as f:
                ref[dst] = json.load(f)
    return ref


def main(argv=None):
    ap = argparse.ArgumentParser(description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter)
    ap.add_argument("action", choices=("run", "refresh", "list"))
    ap.add_argument("cases", nargs="*")
    ap.add_argument("--runs", default=os.environ.get("DRYCOAT_REGRESSION_RUNS",
                                                     os.path.join(ROOT, "build", "regression-runs")))
    ap.add_argument("--reuse", action="store_true", help="compare the existing run folder (resume, no --force)")
    a = ap.parse_args(argv)
    if a.action == "list":
        for c in cases():
            print(f"{c:28s} ./Allrun {' '.join(load_case(c)['command'])}")
        return 0
    if not a.cases:
        ap.error("name at least one case (regress.py list)")
    if a.action == "refresh" and len(a.cases) != 1:
        ap.error("refresh takes one case")
    os.makedirs(a.runs, exist_ok=True)
    failed = []
    for name in a.cases:
        case = load_case(name)
        run, current = run_case(name, case, a.runs, a.reuse)
        reference = load_reference(name, case)
        rows, fails = compare(reference, current, case["checks"])
        if a.action == "refresh":
            print(f"regress: {name}: changes against the old reference:")
            print_rows(rows, only_changes=True)
            os.makedirs(os.path.join(HERE, name, "reference"), exist_ok=True)
            for src, dst in case["files"].items():
                shutil.copy(os.path.join(run, src), os.path.join(HERE, name, "reference", dst))
            print(f"regress: {name}: reference/ rewritten from {run}; review with git diff and commit it")
            continue
        if not reference:
            print(f"regress: {name}: no reference yet (regress.py refresh {name})")
            failed.append(name)
            continue
        print(f"regress: {name}: {len(rows)} values checked, {fails} failed")
        print_rows(rows)
        if fails:
            failed.append(name)
    if failed:
        print(f"regress: FAILED: {', '.join(failed)}")
        return 1
    return 0


if __name__ == "__main__":
    sys.exit(main())
