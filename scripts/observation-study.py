#!/usr/bin/env python3
"""The observation-interval study, read from a shearflow server.

    scripts/observation-study.py URL [--sweep ID] [--out CSV]

Reads the jobs of examples/studies/observation-interval.json (by default the sweep whose
name starts "observation-interval study"): each seed of each system run twice, observed
every 0.2 and every 1.0 time units. The two runs of a seed follow the same trajectory
(observation_interval changes what a sample averages, never the dynamics), so their
difference is the observation's own noise alone, and it is compared with the spread
between seeds, which sets every error bar the server serves:

- per sample: r2 = <(b - a)^2> / <var_seeds(a)>, over the samples of the steady half
  (t >= t_end / 2), every seed and, for a profile, every central bin; a: observed every
  0.2, b: every 1.0. An ensemble's error grows by sqrt(1 + r2) at most.
- per seed's steady average (what the profiles and stresses of Figs. 8-12 average):
  the same ratio for each seed's mean over the steady half.
- the served estimators of both intervals, side by side (query key observation_interval):
  t_l (tables/tl) with its error, the steady stresses (tables/stress) and, for the
  vibrated systems, Delta T (tables/delta_t), with the difference over the error.

Writes the per-observable ratios to CSV (default
docs/reproduction/data/observation_interval.csv) and prints Markdown. Standard library only.
"""
import argparse
import json
import math
import os
import sys
import urllib.parse
import urllib.request

from seed_statistics import mean

SCALARS = ["shear_stress", "wall_stress_top", "wall_stress_bottom", "kinetic_energy",
           "potential_energy", "contact_number"]
PROFILES = ["v_x", "dvy2", "phi", "dvy2_phase"]
OFTEN, RARELY = 0.2, 1.0


def get(url):
    with urllib.request.urlopen(url, timeout=300) as answer:
        return json.load(answer)


def system_key(spec):
    """The spec without seed, t_end and observation_interval, as a sorted JSON text."""
    rest = {k: v for k, v in spec.items() if k not in ("seed", "t_end", "observation_interval")}
    return json.dumps(rest, sort_keys=True)


def label(spec):
    text = f"u = {spec['u']:g}"
    if spec.get("vibrated_wall", "none") != "none":
        text += f", {spec['vibrated_wall']} wall vibrated at omega = {spec['omega']:g}"
    return text


def values(sample, name):
    """The observable's values in one sample: a scalar, or a profile's central bins."""
    value = sample.get(name)
    if value is None:
        return None
    return [value] if not isinstance(value, list) else value[1:-1]


def ratios(pairs, name, t_end):
    """(r2 per sample, r2 of the steady averages, seeds) over the seeds' pairs."""
    steady = [([s for s in a if s["time"] >= 0.5 * t_end], [s for s in b if s["time"] >= 0.5 * t_end])
              for a, b in pairs]
    if not steady or values(steady[0][0][0], name) is None:
        return None
    count = min(len(a) for a, _ in steady)
    width = len(values(steady[0][0][0], name))
    diff2, seed_var = [], []
    for k in range(count):
        for j in range(width):
            column_a = [values(a[k], name)[j] for a, _ in steady]
            column_b = [values(b[k], name)[j] for _, b in steady]
            diff2 += [(y - x) ** 2 for x, y in zip(column_a, column_b)]
            m = mean(column_a)
            seed_var.append(sum((x - m) ** 2 for x in column_a) / (len(column_a) - 1))
    per_sample = mean(diff2) / mean(seed_var) if mean(seed_var) > 0 else None
    avg_diff2, avg_var = [], []
    for j in range(width):
        avg_a = [mean([values(s, name)[j] for s in a[:count]]) for a, _ in steady]
        avg_b = [mean([values(s, name)[j] for s in b[:count]]) for _, b in steady]
        avg_diff2 += [(y - x) ** 2 for x, y in zip(avg_a, avg_b)]
        m = mean(avg_a)
        avg_var.append(sum((x - m) ** 2 for x in avg_a) / (len(avg_a) - 1))
    averaged = mean(avg_diff2) / mean(avg_var) if mean(avg_var) > 0 else None
    return per_sample, averaged, len(pairs)


def fmt(value, digits=3):
    return "-" if value is None else f"{value:.{digits}g}"


def served(api, route, query):
    return get(f"{api}/{route}?{urllib.parse.urlencode(query)}")


def main():
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("url")
    parser.add_argument("--sweep", help="sweep id (default: 'observation-interval study...')")
    root = os.path.dirname(os.path.dirname(os.path.abspath(__file__)))
    parser.add_argument("--out", default=os.path.join(root, "docs", "reproduction", "data",
                                                      "observation_interval.csv"))
    args = parser.parse_args()
    api = f"{args.url.rstrip('/')}/api/v1"
    sweeps = get(f"{api}/sweeps")["sweeps"]
    sweep = next(s for s in sweeps if (s.get("id") == args.sweep if args.sweep
                                      else s["name"].startswith("observation-interval study")))
    jobs = get(f"{api}/jobs?sweep={sweep['id']}&limit=1000")["jobs"]

    systems = {}  # system key -> {"spec", "t_end", interval -> {seed: samples}}
    for job in jobs:
        if job["state"] != "completed":
            continue
        spec = job["spec"]
        samples = get(f"{api}/jobs/{job['id']}/samples?from=0&to=1000000")["samples"]
        entry = systems.setdefault(system_key(spec), {"spec": spec, "t_end": spec["t_end"]})
        entry.setdefault(spec.get("observation_interval", OFTEN), {})[spec["seed"]] = samples

    rows = []
    print(f"sweep {sweep['id']}: {len(jobs)} jobs")
    print("\n| system | observable | seeds | r2 per sample | r2 of the steady averages |")
    print("|---|---|---|---|---|")
    for key, entry in sorted(systems.items(), key=lambda item: label(item[1]["spec"])):
        often, rarely = entry.get(OFTEN, {}), entry.get(RARELY, {})
        seeds = sorted(set(often) & set(rarely))
        if len(seeds) < 3:
            continue
        pairs = [(often[s], rarely[s]) for s in seeds]
        for name in SCALARS + PROFILES:
            result = ratios(pairs, name, entry["t_end"])
            if result is None:
                continue
            per_sample, averaged, n = result
            rows.append((label(entry["spec"]), name, n, per_sample, averaged))
            print(f"| {label(entry['spec'])} | {name} | {n} | {fmt(per_sample)} | {fmt(averaged)} |")

    print("\nServed estimators, observed every 0.2 and every 1.0 (difference / error):")
    tl = {x: served(api, "tables/tl", {"phi": 0.9, "b_n": 0.0375, "omega": 0,
                                       "dt": 0.04, "sample_interval": 20,
                                       "observation_interval": x}) for x in (OFTEN, RARELY)}
    for row_a in tl[OFTEN]["rows"]:
        row_b = next((r for r in tl[RARELY]["rows"] if r["u"] == row_a["u"]), None)
        if row_b is None or row_a["t_l"] is None or row_b["t_l"] is None:
            continue
        z = (row_b["t_l"] - row_a["t_l"]) / row_a["t_l_error"] if row_a["t_l_error"] else None
        print(f"- t_l at u = {row_a['u']:g} ({row_a['seeds']} seeds): {row_a['t_l']:.0f} +- "
              f"{row_a['t_l_error']:.0f} (resolved {row_a['resolved']}) against {row_b['t_l']:.0f} +- "
              f"{row_b['t_l_error']:.0f} (resolved {row_b['resolved']}), z = {fmt(z, 2)}; noise "
              f"floor {fmt(row_a['noise_floor'])} against {fmt(row_b['noise_floor'])}")
    for vibrated in (False, True):
        query = {"phi": 0.9, "b_n": 0.0375, "dt": 0.04, "sample_interval": 20}
        if vibrated:
            query.update({"vary": "omega", "u": 0.0727})
        else:
            query.update({"vary": "u", "omega": 0})
        stress = {x: served(api, "tables/stress", dict(query, observation_interval=x))
                  for x in (OFTEN, RARELY)}
        for row_a, row_b in zip(stress[OFTEN]["rows"], stress[RARELY]["rows"]):
            where = f"omega = {row_a['omega']:g}" if vibrated else f"u = {row_a['u']:g}"
            for name in ("stress", "wall_stress"):
                err = row_a[name + "_error"]
                z = (row_b[name] - row_a[name]) / err if err else None
                print(f"- {name} at {where}: {row_a[name]:.5g} +- {fmt(err)} against "
                      f"{row_b[name]:.5g} +- {fmt(row_b[name + '_error'])}, z = {fmt(z, 2)}")
    delta = {x: served(api, "tables/delta_t", {"phi": 0.9, "b_n": 0.0375, "u": 0.0727, "dt": 0.04,
                                               "sample_interval": 20, "observation_interval": x})
             for x in (OFTEN, RARELY)}
    for row_a, row_b in zip(delta[OFTEN]["rows"], delta[RARELY]["rows"]):
        if row_a.get("vibrated_wall", "none") == "none":
            continue
        for name in ("delta_T", "delta_T_phase", "nonlinearity"):
            err = row_a.get(name + "_error") or row_a.get("nonlinearity_noise_floor")
            if row_a.get(name) is None or row_b.get(name) is None:
                continue
            z = (row_b[name] - row_a[name]) / err if err else None
            print(f"- {name} at omega = {row_a['omega']:g}: {row_a[name]:.4g} +- {fmt(err)} against "
                  f"{row_b[name]:.4g}, z = {fmt(z, 2)}")

    os.makedirs(os.path.dirname(args.out), exist_ok=True)
    with open(args.out, "w") as out:
        out.write("system,observable,seeds,r2_per_sample,r2_steady_average\n")
        for system, name, n, per_sample, averaged in rows:
            out.write(f"\"{system}\",{name},{n},{fmt(per_sample, 4)},{fmt(averaged, 4)}\n")
    print(f"\nwrote {args.out}")
    return 0


if __name__ == "__main__":
    sys.exit(main())
