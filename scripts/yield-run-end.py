#!/usr/bin/env python3
"""What spec end_at = decided would have done to a yield sweep that ran to its t_end.

Reads a service's database (read-only; the server may be running) and replays the
engine's rule (core/run_end.hpp, RunEndRule) on every completed stress-mode job at the
given dt that ran to t_end: a run flows once |strain| reaches FLOW_STRAIN; it has stopped
once, below the paper's threshold of 10, its strain stays within a band of REST_STRAIN
over a whole window of REST_WINDOW time units (windows end to end from t = 0). Prints per
stress the mean t_end and the mean time at which the rule ends the run, the share of the
steps needed over all, and the checks that the rule decides as the whole run does:
after a "stopped" end no seed leaves the band or passes 10; after a "flows" end no seed
comes to rest (its strain rate over the run's last quarter stays above a tenth of
10 / t_end, the classifier's flowing bound, analysis::YieldCriterion).

usage: scripts/yield-run-end.py DB [--dt 0.04]
"""
import argparse
import collections
import json
import sqlite3

YIELD_STRAIN = 10.0
FLOW_STRAIN = 2.0 * YIELD_STRAIN
REST_WINDOW = 2000.0
REST_STRAIN = 5e-3


def rule_end(times, strains):
    """Index of the sample that ends the run, and the decision ("flows", "stopped", None)."""
    window_time, low, high = 0.0, 0.0, 0.0
    for i, (time, strain) in enumerate(zip(times, strains)):
        if abs(strain) >= FLOW_STRAIN:
            return i, "flows"
        low, high = min(low, strain), max(high, strain)
        if time - window_time < REST_WINDOW * (1 - 1e-9):
            continue
        if abs(strain) < YIELD_STRAIN and high - low < REST_STRAIN:
            return i, "stopped"
        window_time, low, high = time, strain, strain
    return len(times) - 1, None


def late_rate(times, strains, t_end):
    pts = [(t, s) for t, s in zip(times, strains) if t >= 0.75 * t_end]
    n = len(pts)
    mt = sum(t for t, _ in pts) / n
    ms = sum(s for _, s in pts) / n
    stt = sum((t - mt) ** 2 for t, _ in pts)
    return sum((t - mt) * (s - ms) for t, s in pts) / stt


def main():
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("db", help="the server's SQLite file")
    parser.add_argument("--dt", type=float, default=0.04, help="time step of the runs (0.04)")
    args = parser.parse_args()
    db = sqlite3.connect(f"file:{args.db}?mode=ro", uri=True)
    per_stress = collections.defaultdict(lambda: [0, 0.0, 0.0, 0, 0])
    wrong = []
    for job_id, spec_text, t_end, stored, expected in db.execute(
            "SELECT job_id, spec, t_end, samples_stored, samples_expected FROM jobs "
            "WHERE state = 'completed'"):
        spec = json.loads(spec_text)
        if spec.get("mode") != "stress" or spec.get("dt") != args.dt or stored != expected:
            continue
        times, strains = [], []
        for time, data in db.execute(
                "SELECT time, data FROM samples WHERE job_id = ? ORDER BY sample_index", (job_id,)):
            times.append(time)
            strains.append(json.loads(data)["strain"])
        end, decision = rule_end(times, strains)
        row = per_stress[spec["stress"]]
        row[0] += 1
        row[1] += t_end
        row[2] += times[end]
        if decision == "stopped":
            row[3] += 1
            later = strains[end:]
            if max(later) - min(later) > REST_STRAIN or max(abs(s) for s in later) > YIELD_STRAIN:
                wrong.append((spec["stress"], spec["seed"], "stopped", times[end]))
        elif decision == "flows":
            row[4] += 1
            rate = late_rate(times, strains, t_end)
            if strains[-1] < 0:
                rate = -rate
            if rate < YIELD_STRAIN / (10.0 * t_end) / 10.0:
                wrong.append((spec["stress"], spec["seed"], "flows", times[end]))
    if not per_stress:
        raise SystemExit(f"no completed stress-mode job at dt = {args.dt} in {args.db}")
    print(f"rule: flows at |strain| >= {FLOW_STRAIN:g}; stopped below {YIELD_STRAIN:g} within "
          f"{REST_STRAIN:g} over {REST_WINDOW:g} time units")
    print("stress    jobs  stopped  flows   mean t_end   mean end   share")
    for stress in sorted(per_stress):
        jobs, run, needed, stopped, flows = per_stress[stress]
        print(f"{stress:.5f}  {jobs:4d}  {stopped:7d}  {flows:5d}  {run / jobs:11.0f}  "
              f"{needed / jobs:9.0f}  {needed / run:6.2f}")
    run = sum(r[1] for r in per_stress.values())
    needed = sum(r[2] for r in per_stress.values())
    jobs = sum(r[0] for r in per_stress.values())
    print(f"all       {jobs:4d}  share of the steps needed: {needed / run:.3f}")
    print(f"decided otherwise by the whole run: {len(wrong)} {wrong if wrong else ''}")


if __name__ == "__main__":
    main()
