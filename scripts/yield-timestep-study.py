#!/usr/bin/env python3
"""The timestep study of the yield runs (README, "The time step"), read from a shearflow server.

Usage: scripts/yield-timestep-study.py URL OUT_DIR [--sweep ID]

Reads the sweep of examples/studies/timestep-yield.json (by default the sweep whose name
starts with "timestep study of the yield runs"): runs under a constant applied stress,
ended once decided (end_at = decided). Per stress and dt, over the seeds, from the
served `curves/strain` (each seed's outcome by the engine's rule) and each job's end:
- how many seeds flow, stopped, or are undecided;
- for the seeds that flow, the time at which their run ended (|strain| reached 20): the
  mean and its standard error, a measure of the flow's rate;
- for the seeds that stopped, the strain at which they came to rest: mean and error.
Each dt is compared with the smallest: z = (a - b) / sqrt(err_a^2 + err_b^2) for the
two means, and the share of seeds that flow by its binomial error,
z = (p_a - p_b) / sqrt(p (1 - p) (1/n_a + 1/n_b)) with p the pooled share (0 when both
shares are 0 or 1). A dt agrees when every |z| < 3. Writes OUT_DIR/timestep_yield.csv
and prints the table in Markdown. Standard library only.
"""
import argparse
import math
import os
import sys
import urllib.parse

from seed_statistics import mean, standard_error
from timestep_verdict import against_reference, csv_row, find_sweep, fmt, get, largest_agreeing_dt




def z_of_means(a, a_error, b, b_error):
    if a is None or b is None or not a_error or not b_error:
        return None
    return (a - b) / math.sqrt(a_error ** 2 + b_error ** 2)


def z_of_shares(flows_a, n_a, flows_b, n_b):
    if not n_a or not n_b:
        return None
    p = (flows_a + flows_b) / (n_a + n_b)
    if p in (0.0, 1.0):
        return 0.0
    return (flows_a / n_a - flows_b / n_b) / math.sqrt(p * (1 - p) * (1 / n_a + 1 / n_b))


def main():
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("url")
    parser.add_argument("out")
    parser.add_argument("--sweep", help="sweep id (default: the sweep named 'timestep study of the yield runs...')")
    args = parser.parse_args()
    api = f"{args.url.rstrip('/')}/api/v1"
    sweep_id = find_sweep(api, args.sweep, "timestep study of the yield runs")["id"]
    jobs = get(f"{api}/jobs?sweep={sweep_id}&limit=1000")["jobs"]
    if any(job["state"] != "completed" for job in jobs):
        print("warning: some jobs of the sweep have not completed; they are left out", file=sys.stderr)
    end_time = {}  # (stress, dt, seed) -> the time its run ended
    points = set()
    for job in jobs:
        spec = job["spec"]
        points.add((spec["phi"], spec["b_n"], spec["dt"]))
        if job["state"] == "completed":
            end_time[(spec["stress"], spec["dt"], job["seed"])] = (
                job["samples_stored"] * spec["sample_interval"])

    rows = {}  # (dt, stress) -> row
    for phi, b_n, dt in sorted(points):
        # The route takes no sweep; the seeds are matched to this sweep's jobs below.
        query = urllib.parse.urlencode({"phi": phi, "b_n": b_n, "dt": dt})
        curves = get(f"{api}/curves/strain?{query}")
        for series in curves["series"]:
            stress = series["stress"]
            outcomes = [o for o in series["seed_outcomes"]
                        if (stress, dt, o["seed"]) in end_time]
            flow_times = [end_time[(stress, dt, o["seed"])] for o in outcomes
                          if o["outcome"] == "flows"]
            rest_strains = [abs(o["final_strain"]) for o in outcomes if o["outcome"] == "stopped"]
            rows[(dt, stress)] = {
                "seeds": len(outcomes),
                "flows": sum(o["outcome"] == "flows" for o in outcomes),
                "stopped": sum(o["outcome"] == "stopped" for o in outcomes),
                "undecided": sum(o["outcome"] == "undecided" for o in outcomes),
                "flow_time": mean(flow_times) if flow_times else None,
                "flow_time_error": standard_error(flow_times) if len(flow_times) > 1 else None,
                "rest_strain": mean(rest_strains) if rest_strains else None,
                "rest_strain_error": standard_error(rest_strains) if len(rest_strains) > 1 else None,
            }

    dts = sorted({dt for dt, _ in rows})
    stresses = sorted({stress for _, stress in rows})
    reference_dt = dts[0]
    table, verdict = [], {}
    for stress, dt, row, ref in against_reference(rows, dts, stresses):
        z = {
            "flows": z_of_shares(row["flows"], row["seeds"], ref["flows"], ref["seeds"]),
            "flow_time": z_of_means(row["flow_time"], row["flow_time_error"],
                                    ref["flow_time"], ref["flow_time_error"]),
            "rest_strain": z_of_means(row["rest_strain"], row["rest_strain_error"],
                                      ref["rest_strain"], ref["rest_strain_error"]),
        }
        agrees = dt == reference_dt or all(abs(v) < 3 for v in z.values() if v is not None)
        verdict[(dt, stress)] = agrees
        table.append((stress, dt, row, z, agrees))

    os.makedirs(args.out, exist_ok=True)
    with open(os.path.join(args.out, "timestep_yield.csv"), "w") as out:
        out.write("stress,dt,seeds,flows,stopped,undecided,flows_z,flow_end_time,flow_end_time_error,"
                  "flow_end_time_z,rest_strain,rest_strain_error,rest_strain_z,agrees\n")
        for stress, dt, row, z, agrees in table:
            values = [stress, dt, row["seeds"], row["flows"], row["stopped"], row["undecided"],
                      z["flows"], row["flow_time"], row["flow_time_error"], z["flow_time"],
                      row["rest_strain"], row["rest_strain_error"], z["rest_strain"]]
            out.write(csv_row(values, agrees))
    print(f"sweep {sweep_id}")
    print("| stress | dt | seeds | flows / stopped / undecided | z | end of the flowing runs | z "
          f"| strain at rest | z | agrees with dt = {reference_dt:g} |")
    print("|---|---|---|---|---|---|---|---|---|---|")
    for stress, dt, row, z, agrees in table:
        print(f"| {stress:g} | {dt:g} | {row['seeds']} | {row['flows']} / {row['stopped']} / "
              f"{row['undecided']} | {fmt(z['flows'], 2)} | {fmt(row['flow_time'])} +- "
              f"{fmt(row['flow_time_error'], 2)} | {fmt(z['flow_time'], 2)} | "
              f"{fmt(row['rest_strain'])} +- {fmt(row['rest_strain_error'], 2)} | "
              f"{fmt(z['rest_strain'], 2)} | {'yes' if agrees else 'no'} |")
    chosen = largest_agreeing_dt(verdict, dts, stresses)
    print(f"\nlargest dt that agrees with dt = {reference_dt:g} (and every smaller dt too): {chosen:g}")
    return 0


if __name__ == "__main__":
    sys.exit(main())
