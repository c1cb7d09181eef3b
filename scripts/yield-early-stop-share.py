#!/usr/bin/env python3
"""The share of a yield sweep's steps that runs ending at strain 10 would have needed.

Reads a service's database (read-only; the server may be running) and, for every
completed stress-mode job at the given dt, finds the first sample whose |strain|
passes 10 (the paper's flow criterion, analysis::YieldCriterion); a run that never
passes it needs its whole t_end. Prints per stress the mean run and needed time, and
the share over all.

usage: scripts/yield-early-stop-share.py DB [--dt 0.04]
"""
import argparse
import collections
import json
import sqlite3

FLOW_STRAIN = 10.0


def main():
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("db", help="the server's SQLite file")
    parser.add_argument("--dt", type=float, default=0.04, help="time step of the runs (0.04)")
    args = parser.parse_args()
    db = sqlite3.connect(f"file:{args.db}?mode=ro", uri=True)
    per_stress = collections.defaultdict(lambda: [0, 0.0, 0.0])  # jobs, run, needed
    for job_id, spec_text, t_end in db.execute(
            "SELECT job_id, spec, t_end FROM jobs WHERE state = 'completed'"):
        spec = json.loads(spec_text)
        if spec.get("mode") != "stress" or spec.get("dt") != args.dt:
            continue
        needed = t_end
        for time, data in db.execute(
                "SELECT time, data FROM samples WHERE job_id = ? ORDER BY sample_index",
                (job_id,)):
            if abs(json.loads(data)["strain"]) > FLOW_STRAIN:
                needed = time
                break
        row = per_stress[spec["stress"]]
        row[0] += 1
        row[1] += t_end
        row[2] += needed
    if not per_stress:
        raise SystemExit(f"no completed stress-mode job at dt = {args.dt} in {args.db}")
    print("stress    jobs   mean t_end   mean needed   share")
    for stress in sorted(per_stress):
        jobs, run, needed = per_stress[stress]
        print(f"{stress:.5f}  {jobs:4d}  {run / jobs:11.0f}  {needed / jobs:12.0f}  {needed / run:6.2f}")
    run = sum(r[1] for r in per_stress.values())
    needed = sum(r[2] for r in per_stress.values())
    jobs = sum(r[0] for r in per_stress.values())
    print(f"all       {jobs:4d}  share of the steps needed: {needed / run:.3f}")


if __name__ == "__main__":
    main()
