#!/usr/bin/env python3
"""The timestep study (docs/REPRODUCTION.md, "Time step"), read from a shearflow server.

Usage: scripts/timestep-study.py URL OUT_DIR [--dt 0.005,0.01,0.02,0.04,0.05]
                                 [--u 0.0727,0.364] [--phi 0.9]

For every dt and u of examples/studies/timestep.json it reads, from the server's
aggregate routes, the steady <sigma_xy>_t (virial and wall stress), the steady profiles
v_x/u, phi, <dv_y^2> and t_l of <Delta(t)>_y, each with its error and seed count, and
compares each dt with the smallest: z = (a - b) / (sqrt(2) err) for the scalars and
chi^2 per bin for the profiles (the central bins, as <Delta>_y uses them), where err is
the standard error pooled over the dt of the study (the root mean square of each dt's
error at that u and bin): the seed-to-seed scatter is the physics', the same at every
dt, and a few seeds estimate it far better pooled than one dt at a time.
A dt agrees when every |z| < 3 and every profile's chi^2 / bins < 2 (p ~ 0.002 for 24
bins): the study makes about 30 comparisons, and at |z| < 2 a dt that has converged
would fail one of them by chance three times in four. The chosen dt is the largest that agrees, and every smaller one agrees too.
Writes OUT_DIR/timestep_scalars.csv and OUT_DIR/timestep_profiles.csv and prints the
table in Markdown. Only the Python standard library.
"""
import argparse
import json
import math
import os
import sys
import urllib.request

POINT = "L_y=72.7&aspect=0.25&sample_interval=20&b_n=0.0375"


def get(url):
    with urllib.request.urlopen(url, timeout=120) as answer:
        return json.load(answer)


def z_score(a, b, error):
    if a is None or b is None or error is None or not error > 0:
        return None
    return (a - b) / (math.sqrt(2.0) * error)


def pooled(errors):
    """Root mean square of the errors that exist (None when none does)."""
    known = [e for e in errors if e is not None]
    return math.sqrt(sum(e * e for e in known) / len(known)) if known else None


def fmt(value, digits=4):
    return "" if value is None else f"{value:.{digits}g}"


def main():
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("url")
    parser.add_argument("out")
    parser.add_argument("--dt", default="0.005,0.01,0.02,0.04,0.05")
    parser.add_argument("--u", default="0.0727,0.364")
    parser.add_argument("--phi", default="0.9")
    args = parser.parse_args()
    dts = sorted(float(x) for x in args.dt.split(","))
    us = [float(x) for x in args.u.split(",")]
    base = f"{args.url.rstrip('/')}/api/v1"
    os.makedirs(args.out, exist_ok=True)

    scalars = {}  # (dt, u) -> dict
    profiles = {}  # (dt, u) -> steady curve
    for dt in dts:
        query = f"phi={args.phi}&dt={dt}&{POINT}"
        stress = get(f"{base}/tables/stress?{query}&vary=u")
        tl = get(f"{base}/tables/tl?{query}&omega=0")
        steady = get(f"{base}/curves/steady_profiles?{query}&vary=u")
        for row in stress["rows"]:
            scalars.setdefault((dt, row["u"]), {}).update(
                seeds=row["seeds"], in_progress=row["in_progress"], stress=row["stress"],
                stress_error=row["stress_error"], wall_stress=row.get("wall_stress"),
                wall_stress_error=row.get("wall_stress_error"))
        for row in tl["rows"]:
            scalars.setdefault((dt, row["u"]), {}).update(
                t_l=row["t_l"], t_l_error=row["t_l_error"], resolved=row.get("resolved"),
                noise_floor=row.get("noise_floor"))
        for curve in steady["curves"]:
            profiles[(dt, curve["u"])] = curve

    reference_dt = dts[0]
    scalar_rows, profile_rows, verdict = [], [], {}
    for u in us:
        ref = scalars.get((reference_dt, u))
        ref_profile = profiles.get((reference_dt, u))
        for dt in dts:
            row = scalars.get((dt, u))
            if row is None or ref is None:
                continue
            z = {key: z_score(row.get(key), ref.get(key),
                              pooled([scalars.get((d, u), {}).get(key + "_error") for d in dts]))
                 for key in ("stress", "wall_stress", "t_l")}
            chi2 = {}
            curve = profiles.get((dt, u))
            if curve is not None and ref_profile is not None:
                for key in ("v_x_over_u", "phi", "dvy2"):
                    a, ea = curve[key], curve[key + "_error"]
                    b = ref_profile[key]
                    terms = []
                    for i in range(1, min(len(a), len(b)) - 1):  # one bin left out at each wall
                        error = pooled([profiles[(d, u)][key + "_error"][i]
                                        for d in dts if (d, u) in profiles
                                        and len(profiles[(d, u)][key + "_error"]) > i])
                        if None in (a[i], b[i]) or error is None or not error > 0:
                            continue
                        terms.append((a[i] - b[i]) ** 2 / (2.0 * error * error))
                    chi2[key] = sum(terms) / len(terms) if terms else None
                    for i in range(len(a)):
                        profile_rows.append([dt, u, key, curve["y_over_L_y"][i], a[i], ea[i]])
            agrees = dt == reference_dt or (
                all(abs(v) < 3 for v in z.values() if v is not None)
                and all(v is not None and v < 2 for v in chi2.values()))
            verdict[(dt, u)] = agrees
            scalar_rows.append([dt, u, row.get("seeds"), row.get("stress"), row.get("stress_error"),
                                z["stress"], row.get("wall_stress"), row.get("wall_stress_error"),
                                z["wall_stress"], row.get("t_l"), row.get("t_l_error"), z["t_l"],
                                chi2.get("v_x_over_u"), chi2.get("phi"), chi2.get("dvy2"),
                                "yes" if agrees else "no"])

    header = ["dt", "u", "seeds", "stress", "stress_error", "stress_z", "wall_stress",
              "wall_stress_error", "wall_stress_z", "t_l", "t_l_error", "t_l_z",
              "v_x_chi2_per_bin", "phi_chi2_per_bin", "dvy2_chi2_per_bin", "agrees"]
    with open(os.path.join(args.out, "timestep_scalars.csv"), "w") as out:
        out.write(",".join(header) + "\n")
        for row in scalar_rows:
            out.write(",".join(fmt(v, 6) if isinstance(v, float) else str(v) for v in row) + "\n")
    with open(os.path.join(args.out, "timestep_profiles.csv"), "w") as out:
        out.write("dt,u,quantity,y_over_L_y,value,error\n")
        for row in profile_rows:
            out.write(",".join(fmt(v, 8) if isinstance(v, float) else str(v) for v in row) + "\n")

    print("in progress: " + (", ".join(f"dt {d:g} u {u:g}" for (d, u), r in sorted(scalars.items())
                                      if r.get("in_progress")) or "none"))
    print("| dt | u | seeds | <sigma_xy>_t (virial) | z | wall stress | z | t_l | z "
          "| chi2/bin v_x, phi, dvy2 | agrees with dt = %g |" % reference_dt)
    print("|---|---|---|---|---|---|---|---|---|---|---|")
    for r in scalar_rows:
        print(f"| {r[0]:g} | {r[1]:g} | {r[2]} | {fmt(r[3])} +- {fmt(r[4], 2)} | {fmt(r[5], 2)} "
              f"| {fmt(r[6])} +- {fmt(r[7], 2)} | {fmt(r[8], 2)} | {fmt(r[9])} +- {fmt(r[10], 2)} "
              f"| {fmt(r[11], 2)} | {fmt(r[12], 2)}, {fmt(r[13], 2)}, {fmt(r[14], 2)} | {r[15]} |")
    chosen = reference_dt
    for dt in dts:
        if all(verdict.get((d, u), False) for d in dts if d <= dt for u in us):
            chosen = dt
    print(f"\nlargest dt that agrees with dt = {reference_dt:g} (and every smaller dt too): {chosen:g}")
    return 0


if __name__ == "__main__":
    sys.exit(main())
