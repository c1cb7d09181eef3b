#!/usr/bin/env python3
"""The Couette cell's Figs. 13 and 14 data (docs/REPRODUCTION.md, "The Couette cell"),
read from a shearflow server's samples (GET /api/v1/jobs/ID/samples).

Usage: scripts/couette-profiles.py URL OUT_DIR --sweep ID [--windows 20-80,60-80]

For each window of rotations (a sample counts when the middle of its averaging interval,
Omega (t - sample_interval / 2) / 2 pi, lies inside), per seed: the time average of
v_theta(r) / (Omega R_1) and of <dv_theta^2>(r) per radial bin; then the mean over the
seeds and its standard error (seed scatter / sqrt(n)); with a single seed, the error
is that of BLOCKS consecutive block means of the window instead (column error_over:
"seeds" or "blocks"). The band width of a seed: the
distance from R_1, in small diameters, at which its time-averaged v_theta first falls to
a tenth of the ring speed Omega R_1 (linear between bin centres); its mean over the seeds
and standard error. Writes OUT_DIR/fig14-profiles.csv (one row per window and bin),
OUT_DIR/couette-band.csv (one row per window) and OUT_DIR/fig13-tracers.csv (each
tracer's position at every sample of the first seed). Standard library only.
"""
import argparse
import json
import math
import os
import urllib.request

BAND_FRACTION = 0.1
BLOCKS = 8


def get(url):
    with urllib.request.urlopen(url, timeout=300) as answer:
        return json.load(answer)


def mean(values):
    return sum(values) / len(values)


def standard_error(values):
    n = len(values)
    if n < 2:
        return float("nan")
    m = mean(values)
    return math.sqrt(sum((v - m) ** 2 for v in values) / (n - 1) / n)


def samples_of(url, job_id):
    samples, start = [], 0
    while True:
        page = get(f"{url}/api/v1/jobs/{job_id}/samples?from={start}&to={start + 1000}")
        samples += page["samples"]
        if page["count"] < 1000:
            return samples
        start += 1000


def band_width(radii, v_norm, r_1):
    """Distance from R_1 where v_norm first falls to BAND_FRACTION, or None."""
    for b in range(1, len(radii)):
        if v_norm[b] <= BAND_FRACTION < v_norm[b - 1]:
            f = (v_norm[b - 1] - BAND_FRACTION) / (v_norm[b - 1] - v_norm[b])
            return radii[b - 1] + f * (radii[b] - radii[b - 1]) - r_1
    return None


def main():
    parser = argparse.ArgumentParser(description=__doc__.split("\n")[0])
    parser.add_argument("url")
    parser.add_argument("out_dir")
    parser.add_argument("--sweep", required=True)
    parser.add_argument("--windows", default="20-80,60-80")
    args = parser.parse_args()
    windows = [tuple(float(x) for x in w.split("-")) for w in args.windows.split(",")]
    os.makedirs(args.out_dir, exist_ok=True)

    jobs = get(f"{args.url}/api/v1/jobs?sweep={args.sweep}&limit=1000")["jobs"]
    runs = [(job["spec"], samples_of(args.url, job["id"])) for job in jobs]
    runs = [run for run in runs if run[1]]
    runs.sort(key=lambda run: run[0]["seed"])
    spec = runs[0][0]
    r_1, r_2, omega = spec["R_1"], spec["R_2"], spec["Omega"]
    ring_speed = omega * r_1
    bins = len(runs[0][1][0]["v_theta"])
    width = (r_2 - r_1) / bins
    radii = [r_1 + (b + 0.5) * width for b in range(bins)]

    profile_rows, band_rows = [], []
    for low, high in windows:
        per_seed_v, per_seed_t, bands, chosen_of = [], [], [], []
        for run_spec, samples in runs:
            chosen = [s for s in samples
                      if low <= omega * (s["time"] - 0.5 * run_spec["sample_interval"]) / (2 * math.pi) <= high]
            if not chosen:
                continue
            v = [mean([s["v_theta"][b] for s in chosen]) / ring_speed for b in range(bins)]
            t = [mean([s["dv_theta2"][b] for s in chosen]) for b in range(bins)]
            per_seed_v.append(v)
            per_seed_t.append(t)
            bands.append(band_width(radii, v, r_1))
            chosen_of.append(chosen)
        seeds = len(per_seed_v)
        if seeds == 0:
            continue
        error_over = "seeds"
        if seeds == 1:  # one seed: the scatter of consecutive blocks of its window
            error_over = "blocks"
            chosen = chosen_of[0]
            size = len(chosen) // BLOCKS
            blocks = [chosen[k * size:(k + 1) * size] for k in range(BLOCKS)] if size else []
            per_seed_v = [[mean([s["v_theta"][b] for s in block]) / ring_speed for b in range(bins)]
                          for block in blocks]
            per_seed_t = [[mean([s["dv_theta2"][b] for s in block]) for b in range(bins)]
                          for block in blocks]
            bands = [band_width(radii, v, r_1) for v in per_seed_v]
        for b in range(bins):
            vs = [v[b] for v in per_seed_v]
            ts = [t[b] for t in per_seed_t]
            profile_rows.append([f"{low:g}-{high:g}", b, (radii[b] - r_1) / (r_2 - r_1), radii[b] - r_1,
                                 mean(vs), standard_error(vs), mean(ts), standard_error(ts), seeds,
                                 error_over])
        known = [w for w in bands if w is not None]
        band_rows.append([f"{low:g}-{high:g}", mean(known) if known else float("nan"),
                          standard_error(known) if known else float("nan"), len(known), seeds,
                          error_over,
                          " ".join(f"{w:.3f}" if w is not None else "none" for w in bands)])

    with open(os.path.join(args.out_dir, "fig14-profiles.csv"), "w") as out:
        out.write("window,bin,r_over_gap,r_minus_R1,v_theta_norm,v_theta_norm_error,"
                  "dv_theta2,dv_theta2_error,seeds,error_over\n")
        for row in profile_rows:
            out.write(",".join(f"{x:.6g}" if isinstance(x, float) else str(x) for x in row) + "\n")
    with open(os.path.join(args.out_dir, "couette-band.csv"), "w") as out:
        out.write("window,band_width,band_width_error,with_band,seeds,error_over,per_seed_or_block\n")
        for row in band_rows:
            out.write(",".join(f"{x:.6g}" if isinstance(x, float) else str(x) for x in row) + "\n")
    with open(os.path.join(args.out_dir, "fig13-tracers.csv"), "w") as out:
        first_spec, first = runs[0]
        count = len(first[0].get("tracers", [])) // 2
        out.write("seed,time,rotations," + ",".join(f"x{k},y{k}" for k in range(count)) + "\n")
        for s in first:
            out.write(f"{first_spec['seed']},{s['time']:.6g},{s['rotations']:.6g}," +
                      ",".join(f"{x:.6g}" for x in s["tracers"]) + "\n")
    for row in band_rows:
        print(f"rotations {row[0]}: band width {row[1]:.2f} +- {row[2]:.2f} small diameters "
              f"({row[4]} seeds, error over {row[5]}; each: {row[6]})")


if __name__ == "__main__":
    main()
