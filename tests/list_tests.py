#!/usr/bin/python3
"""The Python test cases, for ctest: one line `tier serial module.Class` per unittest.TestCase
class of tests/python/test_*.py (CMake reads it at configure time: one ctest entry per test
case, so a failure names the case, and a new test file or class is found without editing
CMake; the Lethe way).

A module states its tier at the top, `TIER = "unit"` (no Gmsh, OpenFOAM or LIGGGHTS run;
the whole tier < 20 s) or `TIER = "integration"` (a tool runs for real); a class may
override it with a class attribute `tier = "..."`. `SERIAL = True` (module or class) keeps
the case from running beside another (a CFD case that takes both cores). Read with `ast`:
nothing is imported, so this needs Python's standard library only.
"""
import ast
import glob
import os
import sys

TIERS = ("unit", "integration")


def constant(body, name):
    for node in body:
        if isinstance(node, ast.Assign) and any(isinstance(t, ast.Name) and t.id == name for t in node.targets):
            if isinstance(node.value, ast.Constant):
                return node.value.value
    return None


def cases(path):
    with open(path) as f:
        tree = ast.parse(f.read(), path)
    module = os.path.basename(path)[:-3]
    tier, serial = constant(tree.body, "TIER"), bool(constant(tree.body, "SERIAL"))
    if tier not in TIERS:
        raise SystemExit(f"{path}: declare TIER = \"unit\" or \"integration\" at module level")
    classes = {n.name: n for n in tree.body if isinstance(n, ast.ClassDef)}

    def is_case(c, seen=()):
        for b in c.bases:
            name = b.attr if isinstance(b, ast.Attribute) else getattr(b, "id", "")
            if name == "TestCase" or (name in classes and name not in seen and is_case(classes[name], seen + (name,))):
                return True
        return False

    def has_tests(c):
        own = any(isinstance(n, ast.FunctionDef) and n.name.startswith("test") for n in c.body)
        return own or any(has_tests(classes[b.id]) for b in c.bases if getattr(b, "id", "") in classes)

    out = []
    for name, c in classes.items():
        if is_case(c) and has_tests(c):
            t = constant(c.body, "tier") or tier
            if t not in TIERS:
                raise SystemExit(f"{path}: class {name}: tier {t!r} is none of {TIERS}")
            s = constant(c.body, "serial")
            out.append((t, bool(serial if s is None else s), f"{module}.{name}"))
    return out


def main():
    here = os.path.join(os.path.dirname(os.path.abspath(__file__)), "python")
    for path in sorted(glob.glob(os.path.join(here, "test_*.py"))):
        for tier, serial, name in cases(path):
            print(tier, int(serial), name)
    return 0


if __name__ == "__main__":
    sys.exit(main())
