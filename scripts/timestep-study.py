#!/usr/bin/env python3
"""The timestep study (docs/REPRODUCTION.md, "The time step"), read from a shearflow server.

Usage: scripts/timestep-study.py URL OUT_DIR [--sweep ID] [--name NAME]

Reads the jobs of the study's sweep (examples/studies/timestep.json, or
examples/studies/timestep-large.json with --sweep; by default the sweep named "timestep
study...") and each job's samples up to the sweep's t_end, so that a job extended
later by another sweep (the ensemble at the chosen dt shares its trajectories) is
compared over the same run length as the others. Per dt and case (u, the vibrated wall
with its omega where one vibrates, and whichever of phi, b_n, L_y, b_t and the bulk
thermostat's T the sweep varies), over the seeds:
- the steady <sigma_xy>_t (virial, Eq. 4) and wall stress |F_x| / L_x (mean of the two
  walls), each seed's average over t >= t_end / 2, as the server's steady state;
- the steady profiles v_x/u, phi and <dv_y^2> over the same window, and for a vibrated
  wall <dv_y^2> about the mean at the same phase (dvy2_phase, the Delta T of Figs. 8, 9);
- t_l: the last time <Delta(t)>_y of the ensemble profile, averaged over t +- 15 % (the
  server's default smoothing), is above 0.05, against the reference of the last 25 % of
  the run, one bin left out at each wall; its error is a leave-one-seed-out jackknife.
Each dt is compared with the smallest: z = (a - b) / (sqrt(2) err) for the scalars and
chi^2 per bin for the profiles (central bins), err the standard error pooled over the
study's dt (the root mean square of each dt's error): the seed scatter is the physics',
the same at every dt, and six seeds estimate it better pooled. A dt agrees when every
|z| < 3 and every chi^2 / bin < 2: the study makes about 30 comparisons, and at |z| < 2
a dt that has converged would fail one by chance three times in four.
Writes OUT_DIR/NAME.csv (default timestep.csv) and prints the table in Markdown. Standard
library only.
"""
import argparse
import json
import math
import os
import sys

from seed_statistics import mean, standard_error
from timestep_verdict import against_reference, csv_row, find_sweep, fmt, get, largest_agreeing_dt

THRESHOLD = 0.05
PROFILES = ("v_x_over_u", "phi", "dvy2", "dvy2_phase")  # dvy2_phase: vibrated cases only
CASE_KEYS = {"phi": "phi", "b_n": "b_n", "L_y": "L_y", "b_t": "b_t", "bulk_temperature": "T"}
SMOOTHING = 0.3  # relative width of the averaging window in time (t +- 15 %)
REFERENCE_FRACTION = 0.25


def pooled(errors):
    known = [e for e in errors if e is not None]
    return math.sqrt(sum(e * e for e in known) / len(known)) if known else None


def linearization_time(seeds, t_end):
    """t_l of the ensemble of `seeds` (lists of (time, v_x profile)), or None."""
    times = [t for t, _ in seeds[0]]
    count = min(len(s) for s in seeds)
    times = times[:count]
    profiles = [[mean([s[i][1][b] for s in seeds]) for b in range(len(seeds[0][0][1]))]
                for i in range(count)]
    reference_start = (1 - REFERENCE_FRACTION) * times[-1]
    late = [p for t, p in zip(times, profiles) if t >= reference_start]
    reference = [mean([p[b] for p in late]) for b in range(len(late[0]))]
    central = range(1, len(reference) - 1)
    last_above = None
    for i, t in enumerate(times):
        window = [p for s, p in zip(times, profiles) if abs(s - t) <= 0.5 * SMOOTHING * t]
        smoothed = [mean([p[b] for p in window]) for b in range(len(reference))]
        delta = mean([abs(1 - smoothed[b] / reference[b]) for b in central if reference[b] != 0])
        if delta > THRESHOLD:
            last_above = i
    if last_above is None or last_above + 1 >= len(times):
        return None
    return times[last_above + 1]


def jackknife(seeds, estimate):
    full = estimate(seeds)
    if full is None or len(seeds) < 2:
        return full, None
    replicates = [estimate(seeds[:k] + seeds[k + 1:]) for k in range(len(seeds))]
    replicates = [r for r in replicates if r is not None]
    if len(replicates) < 2:
        return full, None
    m = mean(replicates)
    g = len(replicates)
    return full, math.sqrt((g - 1) / g * sum((r - m) ** 2 for r in replicates))


def main():
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("url")
    parser.add_argument("out")
    parser.add_argument("--sweep", help="sweep id (default: the sweep named 'timestep study...')")
    parser.add_argument("--name", default="timestep", help="the CSV's name in OUT_DIR, without .csv")
    args = parser.parse_args()
    api = f"{args.url.rstrip('/')}/api/v1"
    sweep_id = find_sweep(api, args.sweep, "timestep study")["id"]
    t_end = get(f"{api}/sweeps/{sweep_id}")
    t_end = (t_end.get("request") or {}).get("base", {}).get("t_end") or 20000.0
    jobs = get(f"{api}/jobs?sweep={sweep_id}&limit=1000")["jobs"]

    # The keys besides dt, u and the vibrated wall that the sweep varies name its cases too.
    varying = [key for key in CASE_KEYS
               if len({json.dumps(job["spec"].get(key)) for job in jobs}) > 1]
    runs = {}  # (dt, case) -> list of per-seed dicts
    for job in jobs:
        spec = job["spec"]
        samples = get(f"{api}/jobs/{job['id']}/samples?from=0&to=100000")["samples"]
        samples = [s for s in samples if s["time"] <= t_end + 1e-9]
        if not samples or samples[-1]["time"] < t_end - 1e-9:
            continue  # not run to the study's t_end yet
        steady = [s for s in samples if s["time"] >= 0.5 * t_end]
        u = spec["u"]
        wall = spec.get("vibrated_wall", "none")
        case = f"{u:g}" if wall == "none" else f"{u:g} {wall} omega {spec['omega']:g}"
        case += "".join(f" {CASE_KEYS[key]} {spec[key]:g}" for key in varying)
        seed = {
            "stress": mean([s["shear_stress"] for s in steady]),
            "wall_stress": mean([0.5 * (abs(s["wall_stress_top"]) + abs(s["wall_stress_bottom"]))
                                 for s in steady]),
            "v_x_over_u": [mean([s["v_x"][b] for s in steady]) / u for b in range(len(steady[0]["v_x"]))],
            "phi": [mean([s["phi"][b] for s in steady]) for b in range(len(steady[0]["phi"]))],
            "dvy2": [mean([s["dvy2"][b] for s in steady]) for b in range(len(steady[0]["dvy2"]))],
            "curve": [(s["time"] - 0.5 * spec["sample_interval"], s["v_x"]) for s in samples],
        }
        if wall != "none":
            seed["dvy2_phase"] = [mean([s["dvy2_phase"][b] for s in steady])
                                  for b in range(len(steady[0]["dvy2_phase"]))]
        runs.setdefault((spec["dt"], case), []).append(seed)

    dts = sorted({dt for dt, _ in runs})
    cases = sorted({case for _, case in runs}, key=lambda c: (len(c), c))
    table = {}
    for key, seeds in runs.items():
        row = {"seeds": len(seeds)}
        for name in ("stress", "wall_stress"):
            values = [s[name] for s in seeds]
            row[name], row[name + "_error"] = mean(values), standard_error(values)
        for name in PROFILES:
            if name not in seeds[0]:
                continue
            bins = len(seeds[0][name])
            row[name] = [mean([s[name][b] for s in seeds]) for b in range(bins)]
            row[name + "_error"] = [standard_error([s[name][b] for s in seeds]) for b in range(bins)]
        row["t_l"], row["t_l_error"] = jackknife([s["curve"] for s in seeds],
                                                 lambda group: linearization_time(group, t_end))
        table[key] = row

    rows, verdict = [], {}
    reference_dt = dts[0]
    for case, dt, row, ref in against_reference(table, dts, cases):
        z = {}
        for name in ("stress", "wall_stress", "t_l"):
            error = pooled([table[(d, case)][name + "_error"] for d in dts if (d, case) in table])
            z[name] = (None if row[name] is None or ref[name] is None or not error
                       else (row[name] - ref[name]) / (math.sqrt(2) * error))
        chi2 = {}
        for name in PROFILES:
            if name not in row:
                continue
            terms = []
            for b in range(1, len(row[name]) - 1):
                error = pooled([table[(d, case)][name + "_error"][b] for d in dts if (d, case) in table])
                if error:
                    terms.append((row[name][b] - ref[name][b]) ** 2 / (2 * error * error))
            chi2[name] = sum(terms) / len(terms) if terms else None
        agrees = dt == reference_dt or (all(abs(v) < 3 for v in z.values() if v is not None)
                                        and all(v is not None and v < 2 for v in chi2.values()))
        verdict[(dt, case)] = agrees
        rows.append((dt, case, row, z, chi2, agrees))

    os.makedirs(args.out, exist_ok=True)
    with open(os.path.join(args.out, args.name + ".csv"), "w") as out:
        out.write("dt,case,seeds,stress,stress_error,stress_z,wall_stress,wall_stress_error,"
                  "wall_stress_z,t_l,t_l_error,t_l_z,v_x_chi2_per_bin,phi_chi2_per_bin,"
                  "dvy2_chi2_per_bin,dvy2_phase_chi2_per_bin,agrees\n")
        for dt, case, row, z, chi2, agrees in rows:
            values = [dt, case, row["seeds"], row["stress"], row["stress_error"], z["stress"],
                      row["wall_stress"], row["wall_stress_error"], z["wall_stress"], row["t_l"],
                      row["t_l_error"], z["t_l"], chi2["v_x_over_u"], chi2["phi"], chi2["dvy2"],
                      chi2.get("dvy2_phase")]
            out.write(csv_row(values, agrees))
    print(f"sweep {sweep_id}, samples up to t = {t_end:g}")
    print("| dt | case (u) | seeds | <sigma_xy>_t (virial) | z | wall stress | z | t_l | z "
          f"| chi2/bin v_x, phi, dvy2 (, dvy2_phase) | agrees with dt = {reference_dt:g} |")
    print("|---|---|---|---|---|---|---|---|---|---|---|")
    for dt, case, row, z, chi2, agrees in rows:
        print(f"| {dt:g} | {case} | {row['seeds']} | {fmt(row['stress'])} +- {fmt(row['stress_error'], 2)} "
              f"| {fmt(z['stress'], 2)} | {fmt(row['wall_stress'])} +- {fmt(row['wall_stress_error'], 2)} "
              f"| {fmt(z['wall_stress'], 2)} | {fmt(row['t_l'])} +- {fmt(row['t_l_error'], 2)} "
              f"| {fmt(z['t_l'], 2)} | {fmt(chi2['v_x_over_u'], 2)}, {fmt(chi2['phi'], 2)}, "
              f"{fmt(chi2['dvy2'], 2)}"
              + (f", {fmt(chi2['dvy2_phase'], 2)}" if "dvy2_phase" in chi2 else "")
              + f" | {'yes' if agrees else 'no'} |")
    chosen = largest_agreeing_dt(verdict, dts, cases)
    print(f"\nlargest dt that agrees with dt = {reference_dt:g} (and every smaller dt too): {chosen:g}")
    return 0


if __name__ == "__main__":
    sys.exit(main())
