"""drycoat's command line (./Allrun). Python's standard library only, down to the first stage:
`--help`, `--list`, `SCENE --help`, `--dry-run` and `--setup`/`--test` (which install
numpy, gmsh and the rest) work on a bare machine.
"""
import os
import shutil
import subprocess
import sys
import textwrap

from drycoat import ROOT
from drycoat.engine import run_scene
from drycoat.fileio import WriteError
from drycoat.params import format_value
from drycoat.runfolder import UsageError
from drycoat.scenes import all_scenes, find

USAGE = """drycoat: run a scene (one command per study: Gmsh -> OpenFOAM -> LIGGGHTS -> reports -> ParaView).

  ./Allrun --list                      the scenes, one line each, with what a run costs
  ./Allrun SCENE [key=value ...]       run one scene into its run folder
  ./Allrun SCENE --help                the scene's stages and every parameter (default, unit, range, stage)
  ./Allrun SCENE ... --dry-run         check every parameter and cross-stage check, print the stages that
                                       would run (or be reused, resumed, skipped); write nothing
  ./Allrun --setup [SCENE ...]         install the Debian packages and build first (then run SCENE)
  ./Allrun --test [ctest options]      setup + build + the test suite (ctest; e.g. -L unit)

Options: --force (redo every stage of an existing run folder), --runs DIR (where run
folders go; default $DRYCOAT_RUNS or ~/drycoat-runs), name=NAME (the run folder's name:
one folder name of letters, digits and . _ , + -).

Rerunning a command resumes it: finished stages are skipped, an interrupted one continues
from its restart files. To clean, delete the run folder (rm -r ~/drycoat-runs/NAME).
"""


def width():
    return max(80, min(140, shutil.get_terminal_size((120, 24)).columns))


def print_list():
    scenes = {sc.name: sc for sc in all_scenes().values()}
    w = max(len(n) for n in scenes) + 2
    wrap = textwrap.TextWrapper(width=width(), initial_indent=" " * w, subsequent_indent=" " * w)
    for name, sc in scenes.items():
        text = sc.desc + (f" [{sc.runtime}]" if sc.runtime else "")
        lines = wrap.wrap(text)
        print(f"{name:{w}s}" + lines[0][w:])
        for ln in lines[1:]:
            print(ln)
        if sc.aliases:
            print(" " * w + f"(old name{'s' if len(sc.aliases) > 1 else ''}: {', '.join(sc.aliases)})")


def print_help(sc):
    stages = [st.name for st in sc.build(sc.defaults())]
    print(f"{sc.name}: {sc.desc}")
    if sc.runtime:
        print(f"runs in: {sc.runtime}")
    print(f"declared in: {sc.source}\nstages: {' -> '.join(stages)}")
    print("parameters: " + ", ".join(sc.owner) + "\n")
    rows = []
    for stage, prm in sc.params():
        kv, unit, acc, meaning = prm.describe()
        if prm.name in sc.scene_defaults:
            kv = f"{prm.name}={format_value(sc.scene_defaults[prm.name])}"
        rows.append((kv, unit, acc, stage, meaning))
    w = [min(max([len(r[i]) for r in rows] + [len(h)]), cap)
         for i, (h, cap) in enumerate((("parameter=default", 34), ("unit", 8), ("accepted", 36), ("stage", 12)))]
    head = f"  {'parameter=default':{w[0]}}  {'unit':{w[1]}}  {'accepted':{w[2]}}  {'stage':{w[3]}}  "
    print(head + "meaning")
    indent = " " * len(head)
    wrap = textwrap.TextWrapper(width=max(width(), len(head) + 30), initial_indent=indent, subsequent_indent=indent)
    for kv, unit, acc, stage, meaning in rows:
        cols = [kv, unit, acc, stage]
        line = "  " + "  ".join(f"{c:{w[i]}}" for i, c in enumerate(cols)) + "  "
        if len(line) > len(head):        # a long value: meaning on the next line
            print(line.rstrip())
            line = indent
        out = wrap.wrap(meaning) or [indent]
        print(line + out[0][len(indent):])
        for ln in out[1:]:
            print(ln)
    print("\n  name=NAME   run folder name (default: the scene and the parameters given)")


def setup_and_build():
    rc = subprocess.call(["bash", os.path.join(ROOT, ".ci/setup")])
    if rc == 0:
        rc = subprocess.call(["bash", os.path.join(ROOT, ".ci/build")])
    return rc


def runs_folder(argv):
    """(runs folder, the other arguments). --runs DIR beats $DRYCOAT_RUNS beats ~/drycoat-runs."""
    env = os.environ.get("DRYCOAT_RUNS")
    if env is not None and not env.strip():
        raise UsageError("DRYCOAT_RUNS is set but empty: unset it (runs go to ~/drycoat-runs) or give a folder")
    runs = env or os.path.join(os.path.expanduser("~"), "drycoat-runs")
    rest = []
    it = iter(argv)
    for a in it:
        if a == "--runs" or a.startswith("--runs="):
            val = a.partition("=")[2] if "=" in a else next(it, None)
            if not val or val.startswith("-"):
                raise UsageError("--runs needs a folder: --runs DIR")
            runs = val
        else:
            rest.append(a)
    runs = os.path.abspath(os.path.expanduser(runs))
    if os.path.exists(runs) and not os.path.isdir(runs):
        raise UsageError(f"the runs folder {runs} is a file, not a folder (--runs or DRYCOAT_RUNS)")
    return runs, rest


def main(argv):
    try:
        return _main(argv)
    except UsageError as e:
        print(f"drycoat: {e}", file=sys.stderr)
        return 2
    except WriteError as e:            # the run folder's params or a stage record: a full disk
        print(f"drycoat: {e}", file=sys.stderr)
        return 1
    except BrokenPipeError:            # ./Allrun --list | head
        sys.stderr.close()
        return 0


def _main(argv):
    force = "--force" in argv
    dry_run = "--dry-run" in argv
    runs_dir, args = runs_folder([a for a in argv if a not in ("--force", "--dry-run")])
    os.environ["DRYCOAT_RUNS"] = runs_dir       # the checks and the stages find run folders by name there
    if not args or args[0] in ("-h", "--help"):
        print(USAGE)
        return 0
    if args[0] == "--list":
        print_list()
        return 0
    if args[0] == "--test":
        rc = setup_and_build()
        sel = args[1:]
        if not any(a.startswith(("-L", "-LE", "-R", "-E")) for a in sel):
            sel = ["-LE", "fresh"] + sel          # the bare-machine test on its own: ./Allrun --test -L fresh
        return rc or subprocess.call(["ctest", "--test-dir", os.path.join(ROOT, "build"),
                                      "--output-on-failure", "-j2"] + sel)
    if args[0] == "--setup":
        if len(args) > 1:           # refuse a bad scene line before the long install
            check_scene_line(args[1:], runs_dir)
        rc = setup_and_build()
        args = args[1:]
        if rc or not args:
            return rc
    sc = check_scene_name(args[0])
    if "--help" in args[1:] or "-h" in args[1:]:
        print_help(sc)
        return 0
    bad = [a for a in args[1:] if a.startswith("-")]
    if bad:
        raise UsageError(f"unknown option {bad[0]} (options: --force, --dry-run, --runs DIR, --help)")
    return run_scene(sc, args[1:], force, runs_dir, dry_run=dry_run)


def check_scene_name(name):
    sc = find(name)
    if sc is None:
        import difflib
        near = difflib.get_close_matches(name, list(all_scenes()), n=1)
        raise UsageError(f"unknown scene '{name}'" + (f"; did you mean {near[0]}?" if near else "")
                         + " (./Allrun --list names them)")
    if name != sc.name:
        print(f"drycoat: scene {name} is now called {sc.name} (the old name works for a while)", file=sys.stderr)
    return sc


def check_scene_line(args, runs_dir):
    """--setup SCENE ...: the scene name and its parameters checked before anything is installed."""
    from drycoat.engine import parse_scene, run_checks
    sc = check_scene_name(args[0])
    pairs = [a for a in args[1:] if not a.startswith("-")]
    p = parse_scene(sc, pairs)[0]
    run_checks(sc, p)
