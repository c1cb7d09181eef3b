#!/usr/bin/env python3
"""The cost in CPU-hours of the paper's sweeps, from the sweep files and a measured rate.

    scripts/paper-cost.py --bench BENCH.json [BENCH2.json ...] [--seeds 50] [--] [SWEEP.json ...]

Expands each sweep file (default: every examples/paper/*.json) as the service does:
the grid's cartesian product over the base spec (of each grid, when "grid" is a list),
times the seeds. A job's cost is
particles x (t_end / dt) particle-steps, with particles from the spec as the engine
prepares it (phi in the L_x by L_y + 2 w box, w = 2.8, walls counted, even count).
A job that differs from one of an earlier file only in t_end continues it (as
planar-shear-small-u.json extends planar-shear.json), so it costs only its extra
steps. CPU-hours = particle-steps / rate / 3600, with the rates of `shearflow bench
--json` (cpu_particle_steps_per_second and lammps_cpu_particle_steps_per_second)
of the bench most like the job: each BENCH.json records its spec, and a job is priced
by the bench with the same observation_interval (0.2 unless a spec says otherwise; a
run observed every 0.2 spends a fifth of its time on the observables) that shares most
of what sets the cost of a step (the time step, then geometry, protocol, mode, a
vibrated wall, friction, a bulk thermostat; then the cell's size), the rate per
particle-step of a small cell or of a thermostat being up to three times the standard
one's. A Couette job has the
particles of its bench. LAMMPS is priced by the most alike bench that ran it (it
cannot run the vibrated wall, stress mode, glass, shear waves or the Couette cell with
the bench's input). Each file's row names the benches that priced it.
A job with end_at = decided (the yield runs) ends once its outcome is decided, at a time
no file states: it costs --decided-share times its t_end steps (default 1, its bound;
scripts/yield-run-end.py DB measures the share on yield runs that went to t_end).
"""
import argparse
import glob
import itertools
import json
import math
import os
import sys

# core/spec.hpp defaults and constants.
DEFAULTS = {"u": 0.0, "b_n": 0.0375, "omega": 0.0, "vibrated_wall": "none", "amplitude": 0.2,
            "mode": "velocity", "stress": 0.0, "L_y": 72.7, "aspect": 0.25, "dt": 0.01,
            "sample_interval": 10.0, "bin_height": 2.8, "protocol": "shear", "observation_interval": 0.2}
WALL_THICKNESS = 2.8
SMALL, LARGE = 1.0, 1.4


def particle_count(phi, box_x, height):
    """core/packing.cpp particle_count: N/2 small and N/2 large disks at area fraction phi."""
    mean_disk_area = 0.25 * math.pi * 0.5 * (SMALL * SMALL + LARGE * LARGE)
    pairs = round(0.5 * phi * box_x * height / mean_disk_area)
    return 2 * max(1, int(pairs))


def particles(spec):
    box_x = spec["aspect"] * spec["L_y"]
    return particle_count(spec["phi"], box_x, spec["L_y"] + 2 * WALL_THICKNESS)


def grids(sweep):
    """The sweep's grid objects: "grid" is one, or a list of them (their union)."""
    grid = sweep.get("grid", {})
    return grid if isinstance(grid, list) else [grid]


def expand(sweep, seeds):
    """The sweep's jobs: base plus each point of each grid, for seeds 1..seeds."""
    base = dict(DEFAULTS)
    base.update(sweep["base"])
    for seed in range(1, seeds + 1):
        for grid in grids(sweep):
            keys = sorted(grid)
            for values in itertools.product(*(grid[k] for k in keys)):
                spec = dict(base)
                spec.update(zip(keys, values))
                spec["seed"] = seed
                yield spec


def hours(particle_steps, per_second):
    return particle_steps / per_second / 3600.0 if per_second else float("nan")


def main():
    parser = argparse.ArgumentParser(description=__doc__.split("\n")[0])
    parser.add_argument("sweeps", nargs="*", help="sweep files (default: examples/paper/*.json)")
    parser.add_argument("--bench", required=True, action="extend", nargs="+",
                        help="JSON outputs of shearflow bench --json (any number)")
    parser.add_argument("--seeds", type=int, default=50, help="seeds per grid point (default 50)")
    parser.add_argument("--decided-share", type=float, default=1.0,
                        help="share of t_end that an end_at = decided job runs (default 1)")
    args = parser.parse_args()
    root = os.path.dirname(os.path.dirname(os.path.abspath(__file__)))
    files = args.sweeps or sorted(glob.glob(os.path.join(root, "examples", "paper", "*.json")))
    # planar-shear.json before the file that extends it.
    files.sort(key=lambda f: (os.path.basename(f) != "planar-shear.json", f))
    benches = []  # (name, bench JSON, its spec with the defaults)
    for bench_path in args.bench:
        with open(bench_path) as f:
            bench = json.load(f)
        spec = dict(DEFAULTS)
        spec.update(bench.get("spec", {"observation_interval": bench.get("observation_interval",
                                                                       DEFAULTS["observation_interval"])}))
        benches.append((os.path.basename(bench_path), bench, spec))

    def likeness(job, bench_spec):
        """How much of what sets a step's cost the two specs share: the time step first (a
        step at a larger dt moves the disks further, so more of its steps rebuild the
        neighbour list), then the kind of system, the cell's size last."""
        kinds = [lambda s: s.get("geometry", "planar"), lambda s: s["protocol"], lambda s: s["mode"],
                 lambda s: s["vibrated_wall"] != "none", lambda s: s.get("b_t", 0) > 0,
                 lambda s: s.get("bulk_temperature", 0) > 0]
        score = 100 * (job["dt"] == bench_spec["dt"])
        score += 10 * sum(kind(job) == kind(bench_spec) for kind in kinds)
        return score + (job["L_y"] == bench_spec["L_y"]) + (job["aspect"] == bench_spec["aspect"])

    def bench_for(job):
        """The bench most like the job among those observing as often as it does."""
        same_interval = [b for b in benches
                         if b[2]["observation_interval"] == job["observation_interval"]]
        if not same_interval:
            sys.exit(f"paper-cost: no --bench observes every {job['observation_interval']:g} (as a "
                     f"job of {path} does); give one whose spec has that observation_interval")
        return max(same_interval, key=lambda b: likeness(job, b[2]))

    def lammps_bench_for(job):
        """The bench most like the job that ran LAMMPS (which does not observe), or None."""
        ran = [b for b in benches if b[1].get("lammps_cpu_particle_steps_per_second")]
        return max(ran, key=lambda b: likeness(job, b[2])) if ran else None

    reached = {}  # trajectory (spec without t_end) -> t_end already paid for
    rows = []
    for path in files:
        with open(path) as f:
            sweep = json.load(f)
        jobs, steps, hours_ours, hours_lammps, used = 0, 0.0, 0.0, 0.0, set()
        for spec in expand(sweep, args.seeds):
            key = json.dumps({k: v for k, v in spec.items() if k != "t_end"}, sort_keys=True)
            paid = reached.get(key, 0.0)
            reached[key] = max(paid, spec["t_end"])
            jobs += 1
            share = args.decided_share if spec.get("end_at") == "decided" else 1.0
            name, bench, _ = bench_for(spec)
            used.add(name)
            couette = spec.get("geometry") == "couette"
            if couette and bench.get("spec", {}).get("geometry") != "couette":
                sys.exit(f"paper-cost: {path} has Couette jobs: give a --bench of the Couette cell "
                         "(its particle count prices them)")
            count = bench["particles"] if couette else particles(spec)
            job_steps = share * count * max(0.0, spec["t_end"] - paid) / spec["dt"]
            steps += job_steps
            hours_ours += hours(job_steps, bench["cpu_particle_steps_per_second"])
            peer = lammps_bench_for(spec)
            hours_lammps += hours(job_steps, peer[1]["lammps_cpu_particle_steps_per_second"]
                                  if peer else None)
        rows.append((os.path.basename(path), jobs, steps, hours_ours, hours_lammps, sorted(used)))

    if args.decided_share != 1.0:
        print(f"end_at = decided jobs priced at {args.decided_share:g} of their t_end")
    print("rates (particle-steps per CPU-second):")
    for name, bench, spec in benches:
        lammps_rate = bench.get("lammps_cpu_particle_steps_per_second")
        print(f"  {name}: {bench.get('particles')} particles, dt {bench.get('dt')}, observed every "
              f"{spec['observation_interval']:g}: shearflow {bench['cpu_particle_steps_per_second']:.3g}, "
              f"LAMMPS {'-' if lammps_rate is None else format(lammps_rate, '.3g')}")
    print(f"{'sweep':38} {'jobs':>5} {'particle-steps':>15} {'shearflow CPU-h':>16} "
          f"{'LAMMPS CPU-h':>13}  priced by")
    total = [0, 0.0, 0.0, 0.0]
    for name, jobs, steps, ours, lammps, used in rows:
        total = [total[0] + jobs, total[1] + steps, total[2] + ours, total[3] + lammps]
        print(f"{name:38} {jobs:5d} {steps:15.3e} {ours:16.2f} {lammps:13.2f}  {', '.join(used)}")
    print(f"{'all':38} {total[0]:5d} {total[1]:15.3e} {total[2]:16.2f} {total[3]:13.2f}")


if __name__ == "__main__":
    sys.exit(main())
