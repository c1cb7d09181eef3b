#!/usr/bin/env python3
"""How long the t_l runs of the paper must be, read from a shearflow server.

    scripts/run-length-study.py URL [--out CSV] [--step 2000] [--seeds 50] [FILE ...]

For each point of the sweep files that measure t_l (default: the t_l files of
examples/paper/), asks the served table (tables/tl, tl_phi or tl_bn) what runs to
t_end = T would have given, with `until=T` for T = step, 2 step, ... up to the file's
t_end: the server cuts each run's samples at T (the dynamics do not depend on t_end),
so the reference window, t_l and every check are the server's own. Per point:

- t_l, its jackknife error and seeds at the file's t_end (the runs as they are);
- T_resolved: the first T from which the row stays resolved up to the file's t_end;
- z: (t_l(T) - t_l(t_end)) / error(t_end) at T_resolved, how far a shorter run's t_l
  lies from the longest one's;
- needed: the first T >= T_resolved that is also >= t_end_rule(t_l + 2 sigma_new),
  where t_end_rule(t) = 2 t / (1 - reference_fraction) + one sample is the run a row
  needs to be resolved (its t_l no later than half the reference window's start) and
  sigma_new = error * sqrt(1 + seeds / 50), the scatter of a new ensemble of 50 seeds'
  t_l about this one (this one's error and the new one's, error * sqrt(seeds / 50)):
  the margin for such an ensemble to be resolved at least 97 times in 100; and from
  which t_l's error stays within ERROR_GROWTH (1.5) times the longest runs' (the
  shorter reference window is noisier: a figure's error bars and its fits, Eq. 6 and
  Fig. 5b's slope, must not pay for the saving; a jackknife error over 10 seed groups
  is itself uncertain by about a quarter, hence not tighter);
- unresolved rows (the small u of Fig. 4, where t_l is below the noise floor or spread
  over the seeds) keep the file's t_end: no run length is measured for them.

With --steady, the same question for the files whose figures average a steady state
(vibrated.json, vibrated-bottom.json: Figs. 7, 8, 9, 11, 12), from each job's samples
(GET /jobs/{id}/samples) as the timestep study reads them: for T = each of --ends, the
seed's average over its steady window t in [T / 2, T] (the server's, for a run to
t_end = T) of the virial and wall stress, <Delta>_y of v_x against the linear profile
(Fig. 7's late value), and the profiles v_x / u and <dv_y^2> (Figs. 8, 9, 11), each
compared with the file's t_end as z = (a - b) / (sqrt 2 err) and chi^2 per central bin,
err the standard error over the seeds; T agrees when every |z| < 3 and chi^2 / bin < 2,
the timestep study's test. `needed` is the first T from which every longer T agrees.

Writes the rows to CSV (default docs/reproduction/data/run_length.csv, or
run_length_steady.csv with --steady) and prints them in Markdown. Standard library only.
"""
import argparse
import csv
import itertools
import json
import math
import os
import sys
import urllib.parse
import urllib.request

from seed_statistics import mean, standard_error

REFERENCE_FRACTION = 0.25
ERROR_GROWTH = 1.5
# The t_l files of examples/paper/ and the table that serves each: the key it varies.
DEFAULT_FILES = {
    "planar-shear.json": "u",
    "planar-shear-small-u.json": "u",
    "tl-u-intermediate.json": "u",
    "tl-phi.json": "phi",
    "tl-phi-near-jamming.json": "phi",
    "tl-damping.json": "b_n",
    "tl-damping-elastic.json": "b_n",
}
TABLE_OF = {"u": "tl", "phi": "tl_phi", "b_n": "tl_bn"}


_answers = {}


def fetch(url):
    with urllib.request.urlopen(url, timeout=600) as answer:
        return json.load(answer)


def get(url):
    """The answer to a GET, once per URL (the files of one table ask for the same ones)."""
    if url not in _answers:
        _answers[url] = fetch(url)
    return _answers[url]


def table(api, vary, base, until):
    query = {k: v for k, v in base.items() if k not in ("t_end", vary, "end_at")}
    query["until"] = until
    return get(f"{api}/tables/{TABLE_OF[vary]}?{urllib.parse.urlencode(query)}")["rows"]


def row_at(rows, vary, value):
    for row in rows:
        if math.isclose(row[vary], value, rel_tol=1e-9):
            return row
    return None


def holds_from(ends, holds):
    """The first T of the sorted `ends` from which holds(T) is true for every later T (the
    last T when it fails there too)."""
    first = ends[-1]
    for T in reversed(ends):
        if not holds(T):
            break
        first = T
    return first


def needed_for(t_l, sample_interval):
    """The t_end at which t_l <= half the start of the reference window (the last 25 %):
    t_l <= (1 - f) t_end / 2."""
    return 2.0 * t_l / (1.0 - REFERENCE_FRACTION) + sample_interval


def points_of(sweep):
    """Each point of the sweep file as (its grid values, its t_end), grid by grid ("grid" is
    one object or a list of them)."""
    grid = sweep.get("grid", {})
    for one in grid if isinstance(grid, list) else [grid]:
        keys = sorted(one)
        for values in itertools.product(*(one[k] for k in keys)):
            point = dict(zip(keys, values))
            t_end = float(point.pop("t_end", sweep["base"]["t_end"]))
            yield point, t_end


def study(api, path, vary, step, seeds_wanted):
    with open(path) as f:
        sweep = json.load(f)
    base = sweep["base"]
    interval = float(base.get("sample_interval", 10.0))
    points = list(points_of(sweep))
    longest = max(t_end for _, t_end in points)
    ends = sorted({step * k for k in range(1, int(longest // step) + 1)} |
                  {t_end for _, t_end in points})
    tables = {T: table(api, vary, base, T) for T in ends}
    out = []
    for point, t_end in points:
        value = point[vary]
        full = row_at(tables[t_end], vary, value)
        if full is None:
            continue
        mine = [T for T in ends if T <= t_end]
        row = {"file": os.path.basename(path), "key": vary,
               "value": value, "t_end": t_end, "seeds": full["seeds"],
               "t_l": full["t_l"], "t_l_error": full["t_l_error"],
               "resolved": full["resolved"], "T_resolved": None, "t_l_at_T": None, "z": None,
               "needed": t_end, "t_l_needed": None, "t_l_needed_error": None,
               "resolved_needed": None}
        if full["resolved"] and full["t_l"] is not None and full["t_l_error"] is not None:
            def served(T):
                return row_at(tables[T], vary, value) or {}

            first = holds_from(mine, lambda T: bool(served(T).get("resolved")))
            precise = holds_from(mine, lambda T: served(T).get("t_l_error") is not None
                                 and served(T)["t_l_error"] <= ERROR_GROWTH * full["t_l_error"])
            at = row_at(tables[first], vary, value)
            sigma_new = full["t_l_error"] * math.sqrt(1.0 + full["seeds"] / seeds_wanted)
            rule = needed_for(full["t_l"] + 2.0 * sigma_new, interval)
            needed = next((T for T in mine if T >= max(first, precise) and T >= rule), t_end)
            there = row_at(tables[needed], vary, value)
            row.update(T_resolved=first, t_l_at_T=at["t_l"],
                       z=(at["t_l"] - full["t_l"]) / full["t_l_error"], needed=needed,
                       t_l_needed=there["t_l"], t_l_needed_error=there["t_l_error"],
                       resolved_needed=there["resolved"])
        out.append(row)
    return out


STEADY_FILES = ["vibrated.json", "vibrated-bottom.json"]
STEADY_SCALARS = ["stress", "wall_stress", "delta_linear"]
STEADY_PROFILES = ["v_x_over_u", "dvy2"]


def seed_steady(samples, u, T):
    """One seed's averages over t in [T / 2, T], or None when it has not reached T."""
    samples = [s for s in samples if s["time"] <= T + 1e-9]
    if not samples or samples[-1]["time"] < T - 1e-9:
        return None
    steady = [s for s in samples if s["time"] >= 0.5 * T]
    bins = len(steady[0]["v_x"])
    v_x = [mean([s["v_x"][b] for s in steady]) for b in range(bins)]
    linear = [u * (b + 0.5) / bins for b in range(bins)]
    return {
        "stress": mean([s["shear_stress"] for s in steady]),
        "wall_stress": mean([0.5 * (abs(s["wall_stress_top"]) + abs(s["wall_stress_bottom"]))
                             for s in steady]),
        # Fig. 7's late <Delta>_y: central bins (one left out at each wall), as the routes.
        "delta_linear": mean([abs(1 - v_x[b] / linear[b]) for b in range(1, bins - 1)]),
        "v_x_over_u": [v / u for v in v_x],
        "dvy2": [mean([s["dvy2"][b] for s in steady]) for b in range(bins)],
    }


# The spec keys that tell the paper's systems apart, with the defaults a job or a sweep
# file leaves out (core/spec.hpp).
SPEC_DEFAULTS = {"vibrated_wall": "none", "omega": 0.0, "mode": "velocity", "L_y": 72.7,
                 "aspect": 0.25, "protocol": "shear", "b_t": 0.0, "bulk_temperature": 0.0,
                 "stress": 0.0, "geometry": "planar", "amplitude": 0.2, "b_n": 0.0375}


def same(a, b):
    if isinstance(a, (int, float)) and isinstance(b, (int, float)):
        return math.isclose(a, b, rel_tol=1e-9, abs_tol=1e-15)
    return a == b


def matches(spec, point):
    """Whether a job's spec is a seed of the file's point."""
    wanted = dict(SPEC_DEFAULTS, **point)
    return all(same(spec.get(k, SPEC_DEFAULTS.get(k)), v) for k, v in wanted.items())


def completed_jobs(api):
    jobs = []
    while True:
        page = get(f"{api}/jobs?state=completed&limit=1000&offset={len(jobs)}")["jobs"]
        jobs += page
        if len(page) < 1000:
            return jobs


def steady_study(api, path, ends):
    with open(path) as f:
        sweep = json.load(f)
    base = {k: v for k, v in sweep["base"].items() if k != "t_end"}
    jobs = completed_jobs(api)
    out = []
    all_ends = set()
    for values, t_end in points_of(sweep):
        point = dict(base, **values)
        ends_here = sorted({T for T in ends if T < t_end} | {t_end})
        all_ends |= set(ends_here)
        seeds = {T: [] for T in ends_here}
        for job in jobs:
            if not matches(job["spec"], point) or job["progress"]["t_end"] < t_end:
                continue
            samples = fetch(f"{api}/jobs/{job['id']}/samples?from=0&to=1000000")["samples"]
            for T in ends_here:
                steady = seed_steady(samples, point["u"], T)
                if steady is not None:
                    seeds[T].append(steady)
        full = seeds[t_end]
        if len(full) < 2:
            continue
        row = {"file": os.path.basename(path), "u": point["u"], "omega": point.get("omega", 0.0),
               "wall": point.get("vibrated_wall", "none"), "t_end": t_end, "seeds": len(full)}
        agrees = {}
        for T in ends_here:
            z, chi2 = {}, {}
            for name in STEADY_SCALARS:
                a = [s[name] for s in seeds[T]]
                b = [s[name] for s in full]
                error = math.sqrt(0.5 * (standard_error(a) ** 2 + standard_error(b) ** 2))
                z[name] = (mean(a) - mean(b)) / (math.sqrt(2) * error) if error else 0.0
            for name in STEADY_PROFILES:
                bins = len(full[0][name])
                terms = []
                for k in range(1, bins - 1):
                    a = [s[name][k] for s in seeds[T]]
                    b = [s[name][k] for s in full]
                    error2 = 0.5 * (standard_error(a) ** 2 + standard_error(b) ** 2)
                    if error2 > 0:
                        terms.append((mean(a) - mean(b)) ** 2 / (2 * error2))
                chi2[name] = sum(terms) / len(terms)
            agrees[T] = (all(abs(v) < 3 for v in z.values()) and all(v < 2 for v in chi2.values()))
            tag = f"{T:g}"
            for name in STEADY_SCALARS:
                row[f"{name}_{tag}"] = mean([s[name] for s in seeds[T]])
                row[f"{name}_z_{tag}"] = z[name]
            for name in STEADY_PROFILES:
                row[f"{name}_chi2_{tag}"] = chi2[name]
            row[f"agrees_{tag}"] = agrees[T]
        row["needed"] = holds_from(ends_here, lambda T: agrees[T])
        out.append(row)
    return out, sorted(all_ends)


def fmt(value, digits=4):
    if value is None:
        return "-"
    if isinstance(value, bool):
        return "yes" if value else "no"
    if isinstance(value, float):
        return f"{value:.{digits}g}"
    return str(value)


def main():
    parser = argparse.ArgumentParser(description=__doc__.split("\n")[0])
    parser.add_argument("url")
    parser.add_argument("files", nargs="*", help="sweep files (default: the t_l files)")
    parser.add_argument("--out", default=None, help="CSV to write")
    parser.add_argument("--step", type=float, default=2000.0, help="grid of T (default 2000)")
    parser.add_argument("--seeds", type=int, default=50, help="the ensemble to plan for")
    parser.add_argument("--steady", action="store_true",
                        help="the steady-state files (vibrated*.json) from the jobs' samples")
    parser.add_argument("--ends", default="5000,10000,20000",
                        help="with --steady: the shorter t_end to compare (default 5000,10000,20000)")
    args = parser.parse_intermixed_args()
    if args.steady:
        return main_steady(args)
    root = os.path.dirname(os.path.dirname(os.path.abspath(__file__)))
    paper = os.path.join(root, "examples", "paper")
    files = args.files or [os.path.join(paper, f) for f in DEFAULT_FILES]
    api = f"{args.url.rstrip('/')}/api/v1"
    rows = []
    for path in files:
        name = os.path.basename(path)
        if name not in DEFAULT_FILES:
            sys.exit(f"run-length-study: {name}: not a t_l file ({', '.join(DEFAULT_FILES)})")
        rows += study(api, path, DEFAULT_FILES[name], args.step, args.seeds)
        print(f"{name}: done", file=sys.stderr)
    columns = ["file", "key", "value", "t_end", "seeds", "t_l", "t_l_error", "resolved",
               "T_resolved", "t_l_at_T", "z", "needed", "t_l_needed", "t_l_needed_error",
               "resolved_needed"]
    out = args.out or os.path.join(root, "docs", "reproduction", "data", "run_length.csv")
    with open(out, "w", newline="") as f:
        writer = csv.writer(f)
        writer.writerow(columns)
        for row in rows:
            writer.writerow(["" if row[c] is None else row[c] for c in columns])
    print("| file | point | t_end | seeds | t_l | resolved from T | t_l at T (z) | needed "
          "| t_l at needed |")
    print("|---|---|---|---|---|---|---|---|---|")
    for r in rows:
        print(f"| {r['file']} | {r['key']} = {fmt(r['value'])} | {fmt(r['t_end'], 6)} | "
              f"{r['seeds']} | {fmt(r['t_l'])} +- {fmt(r['t_l_error'], 2)} | "
              f"{fmt(r['T_resolved'], 6)} | {fmt(r['t_l_at_T'])} ({fmt(r['z'], 2)}) | "
              f"{fmt(r['needed'], 6)} | {fmt(r['t_l_needed'])} +- {fmt(r['t_l_needed_error'], 2)} |")


def main_steady(args):
    root = os.path.dirname(os.path.dirname(os.path.abspath(__file__)))
    paper = os.path.join(root, "examples", "paper")
    files = args.files or [os.path.join(paper, f) for f in STEADY_FILES]
    api = f"{args.url.rstrip('/')}/api/v1"
    ends = [float(x) for x in args.ends.split(",")]
    rows, all_ends = [], set()
    for path in files:
        found, used = steady_study(api, path, ends)
        rows += found
        all_ends |= set(used)
        print(f"{os.path.basename(path)}: done", file=sys.stderr)
    tags = [f"{T:g}" for T in sorted(all_ends)]
    columns = ["file", "u", "omega", "wall", "t_end", "seeds"]
    for tag in tags:
        columns += [f"{n}_{tag}" for n in STEADY_SCALARS] + [f"{n}_z_{tag}" for n in STEADY_SCALARS]
        columns += [f"{n}_chi2_{tag}" for n in STEADY_PROFILES] + [f"agrees_{tag}"]
    columns.append("needed")
    out = args.out or os.path.join(root, "docs", "reproduction", "data", "run_length_steady.csv")
    with open(out, "w", newline="") as f:
        writer = csv.writer(f)
        writer.writerow(columns)
        for row in rows:
            writer.writerow([row.get(c, "") for c in columns])
    shorter = [t for t in tags if rows and f"agrees_{t}" in rows[0]][:-1]
    print("| file | u | omega | seeds | " + " | ".join(
        f"T = {t}: max abs z; max chi2/bin" for t in shorter) + " | needed |")
    print("|---" * (5 + len(shorter)) + "|")
    for r in rows:
        cells = []
        for t in shorter:
            if f"agrees_{t}" not in r:
                cells.append("-")
                continue
            z = max(abs(r[f"{n}_z_{t}"]) for n in STEADY_SCALARS)
            c = max(r[f"{n}_chi2_{t}"] for n in STEADY_PROFILES)
            cells.append(f"{z:.2g}; {c:.2g} ({'agrees' if r[f'agrees_{t}'] else 'differs'})")
        print(f"| {r['file']} | {r['u']:g} | {r['omega']:g} | {r['seeds']} | " + " | ".join(cells)
              + f" | {r['needed']:g} |")


if __name__ == "__main__":
    sys.exit(main())
