"""Reused air fields: a scene that needs an air field (chamber-air, original-size,
pipe-dem) takes `air=RUN` (a finished run folder holding one), or with `air=auto` (the
default) any finished, converged field under the runs folder with the same identity
(geometry and air parameters), and computes one only if there is none (`air=new` always).
"""
import os

from drycoat import hybridizer, airflow
from drycoat.fileio import read_json
from drycoat.params import format_value
from drycoat.records import check_record, read_record
from drycoat.runfolder import UsageError, check_name, is_locked


def air_run_folder(name):
    """The run folder an air field is named by (air_field=, air_fields=): a path to a folder,
    or a run folder name under the runs folder ($DRYCOAT_RUNS, which ./Allrun sets from --runs;
    default ~/drycoat-runs)."""
    if os.path.isdir(name):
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
    """(mesh record, cfd record) pairs of the valid, converged air fields in a run folder."""
    out = []
    rec_dir = os.path.join(run, "records")
    if not os.path.isdir(rec_dir) or is_locked(run):
        return out
    for fn in sorted(os.listdir(rec_dir)):
        if not fn.endswith(".json"):
            continue
        rec = read_record(run, fn[:-5])
        if not rec or rec.get("kind") != "cfd":
            continue
        mesh = next(iter(rec.get("deps") or {}), None)       # a cfd stage's one input: its mesh
        mrec = read_record(run, mesh) if mesh else None
        if mrec and check_record(run, rec["stage"], rec["out"]) is None and \
                check_record(run, mesh, mrec["out"]) is None and rec["deps"].get(mesh) == mrec["digest"] and \
                converged_field(rec["out"]):
            out.append((mrec, rec))
    return out


def find_air_field(runs_dir, p, here):
    """A finished air field with the identity of p under runs_dir (not in `here`)."""
    want = air_identity(p)
    if not os.path.isdir(runs_dir):
        return None
    for name in sorted(os.listdir(runs_dir)):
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
    fields = air_field_in(other)
    if not fields:
        raise UsageError(f"air={src}: {other} holds no finished air field (its mesh and cfd stages must have "
                         "finished and be unchanged)")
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
