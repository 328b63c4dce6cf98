#!/usr/bin/python3
"""Error against run time for the reduced hybridizer (chamber-dem): the same scene at 10,
20, 40 and 80 steps per collision (thesis eq. 3.1's n), at 10x and 100x the contact
stiffness (40 steps per collision), and at 15000 rpm (at the given and at 10x the
stiffness); each case runs, or is refused before
it starts with the reason (the contacts' checks: a wall impact overlapping more than d/2),
or stops and says why (a particle through a wall). Per case: the time step, the wall time,
each diagnostic (particle-wall and particle-particle event rates, mean normal and
tangential contact force, Blade-region share, re-entries) and its change relative to the
finest step of the base stiffness (80 steps per collision).

Usage: chamber_dt_study.py --out DIR [jobs=2] [chamber-dem key=value ...]
Writes dt_study.csv and dt_study.md.
"""
import argparse
import csv
import os
import sys

from drycoat import concurrent_runs
from drycoat import contacts
from drycoat import reduced_chamber
from drycoat.params import Param, ParamError, ParamSet
from drycoat.fileio import atomic_open, read_json, read_text, run_stage, write_text_atomic
HERE = os.path.dirname(os.path.abspath(__file__))
ROOT = os.path.dirname(HERE)

CORES = os.cpu_count() or 1
PARAMS = ParamSet("dt-study", [
    Param("jobs", min(2, CORES), "-", "runs at once (one core each; at most the cores)", (1, CORES)),
])
CHAMBER_PARAMS = reduced_chamber.PARAMS
CONTACT_PARAMS = contacts.PARAMS.without("steps_per_collision")
QUANTITIES = ("pw_events_per_particle_per_s", "pp_events_per_particle_per_s", "mean_normal_force_N",
              "mean_tangential_force_N", "blade_region_share_last", "reentries")


def cases(q, c):
    """(name, chamber-dem overrides, contact overrides) of the study."""
    out = [(f"spc{n}", {}, {"steps_per_collision": n}) for n in (10, 20, 40, 80)]
    out += [(f"stiff{k}x", {}, {"steps_per_collision": 40, "kn": k * c["kn"]}) for k in (10, 100)]
    out.append(("rpm15000", {"rpm": 15000.0}, {"steps_per_collision": 40}))
    out.append(("rpm15000-stiff10x", {"rpm": 15000.0}, {"steps_per_collision": 40, "kn": 10 * c["kn"]}))
    return out


def main(argv=None):
    ap = argparse.ArgumentParser(description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter)
    ap.add_argument("--out", required=True)
    ap.add_argument("params", nargs="*")
    a = ap.parse_args(argv)
    try:
        o = PARAMS.parse([x for x in a.params if x.partition("=")[0] in PARAMS])
        c = CONTACT_PARAMS.parse([x for x in a.params if x.partition("=")[0] in CONTACT_PARAMS])
        rest = [x for x in a.params if x.partition("=")[0] not in PARAMS and x.partition("=")[0] not in CONTACT_PARAMS]
        if any(x.startswith("steps_per_collision=") for x in rest):
            raise ParamError("steps_per_collision is what the study varies (10, 20, 40, 80)")
        q = CHAMBER_PARAMS.parse(rest)
        reduced_chamber.check(dict(q, **c, steps_per_collision=80))      # the reference case must run
    except ParamError as e:
        print(f"chamber-dt: {e}", file=sys.stderr)
        return 2
    os.makedirs(a.out, exist_ok=True)
    rows, tasks = [], []
    for name, qo, co in cases(q, c):
        qq, cc = dict(q, **qo), dict(contacts.PARAMS.defaults(), **c) | co
        row = {"case": name, "rpm": qq["rpm"], "kn": cc["kn"], "steps_per_collision": cc["steps_per_collision"]}
        try:
            reduced_chamber.check(dict(qq, **cc))
        except ParamError as e:
            row["status"] = f"refused: {e}"
            rows.append(row)
            continue
        out = os.path.join(a.out, name)
        tasks.append((out, CHAMBER_PARAMS.args(qq) + contacts.PARAMS.args(cc)))
        row["out"] = out
        rows.append(row)

    def done(out, targs):
        mine = CHAMBER_PARAMS.parse([x for x in targs if x.partition("=")[0] in CHAMBER_PARAMS])
        theirs = contacts.PARAMS.parse([x for x in targs if x.partition("=")[0] in contacts.PARAMS])
        return concurrent_runs.finished(out, "chamber.json", mine) and \
            read_json(os.path.join(out, "chamber.json")).get("contacts") == theirs
    codes = concurrent_runs.run_many(o["jobs"], tasks, os.path.join(ROOT, "dem/reduced_chamber.py"), done)
    for row in rows:
        out = row.get("out")
        if not out:
            continue
        if codes[out] != 0:
            why = [ln.strip() for ln in read_text(out + ".log", errors="replace").splitlines()
                   if "failed" in ln or "ERROR" in ln][-1:]
            row["status"] = f"stopped (exit {codes[out]}): " + (why[0] if why else f"see {out}.log")
            continue
        import chamber_zones  # numpy: imported where used, so that the scene loads before setup
        s = chamber_zones.analyse(out, os.path.join(out, "report"))
        rec = read_json(os.path.join(out, "chamber.json"))
        row.update(status="ok", dt_s=rec["dt"], wall_s=rec["wall_s"], nsteps=rec["nsteps"],
                   **{k: s.get(k) for k in QUANTITIES})
    ref = next((r for r in rows if r["case"] == "spc80" and r.get("status") == "ok"), None)
    if ref is None:
        print("chamber-dt: the reference case (80 steps per collision) did not finish", file=sys.stderr)
        return 3
    for r in rows:
        if r.get("status") == "ok":
            for k in QUANTITIES:
                if r.get(k) is not None and ref.get(k):
                    r[f"d_{k}"] = r[k] / ref[k] - 1
    keys = ["case", "rpm", "kn", "steps_per_collision", "status", "dt_s", "nsteps", "wall_s"] + \
        [x for k in QUANTITIES for x in (k, f"d_{k}")]
    with atomic_open(os.path.join(a.out, "dt_study.csv"), newline="") as fh:
        w = csv.DictWriter(fh, fieldnames=keys, extrasaction="ignore")
        w.writeheader()
        w.writerows(rows)
    short = {"pw_events_per_particle_per_s": "pw ev/(p s)", "pp_events_per_particle_per_s": "pp ev/(p s)",
             "mean_normal_force_N": "<F_n> N", "mean_tangential_force_N": "<F_t> N",
             "blade_region_share_last": "Blade share", "reentries": "exits"}
    head = ["case", "dt (s)", "wall (s)"] + [f"{short[k]} (change)" for k in QUANTITIES] + ["status"]
    lines = [f"# chamber-dem: error against run time ({q['n']} {q['particles']} particles, {q['rpm']:g} rpm, "
             f"t_end {q['t_end']:g} s, kn {c['kn']:g} N/m, {q['frame']} frame); changes relative to 80 steps per "
             "collision", "", "| " + " | ".join(head) + " |", "|" + "---|" * len(head)]
    for r in rows:
        if r.get("status") != "ok":
            lines.append(f"| {r['case']} | - | - | " + " | ".join("-" for _ in QUANTITIES) + f" | {r['status']} |")
            continue
        cells = [f"{r[k]:.4g} ({100 * r[f'd_{k}']:+.1f} %)" if r.get(f"d_{k}") is not None else
                 (f"{r[k]:.4g}" if r.get(k) is not None else "-") for k in QUANTITIES]
        lines.append(f"| {r['case']} | {r['dt_s']:.3g} | {r['wall_s']:.0f} | " + " | ".join(cells) + " | ok |")
    write_text_atomic(os.path.join(a.out, "dt_study.md"), "\n".join(lines) + "\n")
    print("\n".join(lines))
    bad = [r for r in rows if r.get("status", "").startswith("stopped")]
    return 3 if bad else 0


if __name__ == "__main__":
    sys.exit(run_stage(main))
