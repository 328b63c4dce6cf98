"""Reused air fields: a scene that needs an air field (chamber-air, original-size,
pipe-dem) takes `air=RUN` (a finished run folder holding one), or with `air=auto` (the
default) any finished, converged field under the runs folder with the same identity
(geometry and air parameters), and computes one only if there is none (`air=new` always).
"""
import os

from drycoat import hybridizer, airflow
from drycoat.fileio import read_json
from drycoat.params import format_value
from drycoat.records import check_record, read_record, record_out
from drycoat.runfolder import UsageError, check_name, is_locked


def air_run_folder(name):
    """The run folder an air field is named by (air_field=, air_fields=): a run folder name
    under the runs folder ($DRYCOAT_RUNS, which ./Allrun sets from --runs; default
    ~/drycoat-runs), or a path to a folder (a name with a /). A plain name is always looked
    up there, never in the current folder: ./Allrun and the stage (run in its run folder)
    find the same field, and a copied run finds it in the runs folder it is run with."""
    if os.sep in name:
        return os.path.abspath(name)
    runs = os.environ.get("DRYCOAT_RUNS") or os.path.join(os.path.expanduser("~"), "drycoat-runs")
    return os.path.join(runs, name)


def air_identity(p):
    """What an air field depends on: the geometry and the air parameters (not the number of
    ranks it was solved on). Two fields with one identity are the same field."""
    return {k: p[k] for k in hybridizer.PARAMS.names() + airflow.PARAMS.names() if k != "nprocs"}


def converged_field(case_dir):
    """True if the air field's convergence.json says converged (a study may keep a
    not-converged one, flagged; it is never reused)."""
    try:
        return read_json(os.path.join(case_dir, "convergence.json")).get("status") == "converged"
    except (OSError, ValueError):
        return False


def air_field_in(run):
    """(mesh record, cfd record) pairs of the valid, converged air fields in a run folder;
    each record's "out" the absolute folder in `run` (a record names it relative to its run
    folder: a copy's field is the copy's own)."""
    return air_fields(run)[0]


def air_fields(run):
    """(air_field_in(run), why there is none: a sentence naming the file or folder, or None)."""
    out, why = [], None
    rec_dir = os.path.join(run, "records")
    if not os.path.isdir(run):
        return out, "no such run folder"
    if is_locked(run):
        return out, "a run is at work in it"
    names = sorted(fn[:-5] for fn in os.listdir(rec_dir) if fn.endswith(".json")) if os.path.isdir(rec_dir) else []
    for name in names:
        rec = read_record(run, name)
        if not rec or rec.get("kind") != "cfd":
            continue
        mesh = next(iter(rec.get("deps") or {}), None)       # a cfd stage's one input: its mesh
        mrec = read_record(run, mesh) if mesh else None
        stage = rec.get("stage", name)
        cfd_out, mesh_out = record_out(run, rec), record_out(run, mrec)
        if mrec is None:
            problem = f"its {mesh or 'mesh'} stage has not finished"
        elif cfd_out is None or mesh_out is None:
            problem = f"its records name {rec.get('out') if cfd_out is None else mrec.get('out')}, outside the " \
                "folder (written with absolute paths by an older drycoat, before it was moved or copied)"
        elif not os.path.isdir(cfd_out):
            problem = f"its {os.path.relpath(cfd_out, run)}/ is missing"
        else:
            problem = check_record(run, stage, cfd_out) or check_record(run, mesh, mesh_out) or \
                (None if rec["deps"].get(mesh) == mrec.get("digest") else f"its {stage} was computed on another "
                 f"{mesh}") or \
                (None if converged_field(cfd_out) else f"its {os.path.relpath(cfd_out, run)} has not converged")
        if problem is None:
            out.append((dict(mrec, out=mesh_out), dict(rec, out=cfd_out)))
        elif why is None:
            why = f"stage {stage}: {problem}"
    if not out and why is None:
        why = "no finished cfd stage"
    return out, (None if out else why)


def recorded_air_field(run):
    """The name of the run folder whose air field `run` reused when it last ran (its params
    record; an older drycoat wrote the folder's path), or None."""
    try:
        name = read_json(os.path.join(run, "params")).get("air_field")
    except (OSError, ValueError, AttributeError):
        return None
    return os.path.basename(name.rstrip(os.sep)) if isinstance(name, str) and name.strip(os.sep) else None


def find_air_field(runs_dir, p, here):
    """A finished air field with the identity of p under runs_dir (not in `here`): the one
    `here` reused before if it is still there and valid (a run folder copied with it finds
    it by its name), else the first by name."""
    want = air_identity(p)
    if not os.path.isdir(runs_dir):
        return None
    before = recorded_air_field(here)
    for name in sorted(os.listdir(runs_dir), key=lambda n: (n != before, n)):
        run = os.path.join(runs_dir, name)
        if os.path.abspath(run) == os.path.abspath(here) or not os.path.isdir(run):
            continue
        for mrec, rec in air_field_in(run):
            if rec.get("identity") == want:
                return run, mrec, rec
    return None


def resolve_air(scene, p, given, runs_dir, run):
    """For a scene that reuses air fields: decide where mesh and cfd come from. Returns
    (p, external) where external is None (compute here) or (run, mesh record, cfd record);
    p takes the field's geometry and air parameters where the user gave none."""
    src = p["air"]
    if src == "new":
        return p, None
    if src == "auto":
        if check_record(run, "cfd", os.path.join(run, "cfd")) is None:
            return p, None                    # already computed in this folder
        found = find_air_field(runs_dir, p, run)
        return p, found
    other = os.path.join(runs_dir, check_name(src, "air"))
    fields, why = air_fields(other)
    if not fields:
        raise UsageError(f"air={src}: {other} holds no finished air field ({why}; its mesh and cfd stages must "
                         "have finished and be unchanged)")
    if len(fields) > 1 and "rpm" in given:
        fields = [f for f in fields if f[1]["identity"]["rpm"] == p["rpm"]] or fields
    if len(fields) > 1:
        raise UsageError(f"air={src}: {other} holds {len(fields)} air fields ("
                         + ", ".join(f"{r['stage']} at {r['identity']['rpm']:g} rpm" for _, r in fields)
                         + "); give rpm=... to choose one")
    mrec, rec = fields[0]
    ident = rec["identity"]
    # the field owns its geometry and air parameters: a value given here must agree
    clash = [f"{k}: field {format_value(ident[k])}, given {format_value(p[k])}" for k in ident
             if k in given and ident[k] != p[k]]
    if clash:
        raise UsageError(f"air={src}: the air field {rec['stage']} of {other} was made with other parameters ("
                         + "; ".join(clash) + "); leave them out to use the field's, or use another air field")
    q = dict(p)
    q.update(ident)
    return q, (other, mrec, rec)
