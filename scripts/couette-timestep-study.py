#!/usr/bin/env python3
"""The Couette cell's timestep study (README, "The time step"): compares the outputs of
scripts/couette-profiles.py for runs at several dt with those at the reference dt.

Usage: scripts/couette-timestep-study.py OUT_CSV REF_DT=REF_DIR DT=DIR [DT=DIR ...]

Each DIR holds couette-profiles.py's couette-band.csv and fig14-profiles.csv for the
sweep of one dt (examples/studies/timestep-couette-dt*.json, one sweep per dt). Per
window of rotations: the band width's z = (a - b) / sqrt(err_a^2 + err_b^2), and for the
profiles v_theta / (Omega R_1) and <dv_theta^2> the chi^2 per bin, sum (a - b)^2 /
(err_a^2 + err_b^2) / bins. A dt agrees when |z| < 3 and chi^2 / bin < 2, the planar
studies' criterion. Writes OUT_CSV and prints the table in Markdown. Standard library only.
"""
import csv
import sys

from timestep_verdict import fmt


def read(directory):
    with open(f"{directory}/couette-band.csv") as f:
        band = {row["window"]: row for row in csv.DictReader(f)}
    profiles = {}
    with open(f"{directory}/fig14-profiles.csv") as f:
        for row in csv.DictReader(f):
            profiles.setdefault(row["window"], []).append(row)
    return band, profiles


def chi2_per_bin(rows, ref_rows, key):
    terms = []
    for a, b in zip(rows, ref_rows):
        variance = float(a[key + "_error"]) ** 2 + float(b[key + "_error"]) ** 2
        if variance > 0:
            terms.append((float(a[key]) - float(b[key])) ** 2 / variance)
    return sum(terms) / len(terms) if terms else None


def main():
    if len(sys.argv) < 4:
        sys.exit(__doc__)
    out_csv = sys.argv[1]
    runs = [(float(arg.split("=", 1)[0]), arg.split("=", 1)[1]) for arg in sys.argv[2:]]
    reference_dt, reference_dir = runs[0]
    ref_band, ref_profiles = read(reference_dir)
    table = []
    for dt, directory in runs:
        band, profiles = read(directory)
        for window in sorted(band):
            a, b = band[window], ref_band[window]
            error = (float(a["band_width_error"]) ** 2 + float(b["band_width_error"]) ** 2) ** 0.5
            z = (float(a["band_width"]) - float(b["band_width"])) / error if error else None
            chi2_v = chi2_per_bin(profiles[window], ref_profiles[window], "v_theta_norm")
            chi2_t = chi2_per_bin(profiles[window], ref_profiles[window], "dv_theta2")
            agrees = dt == reference_dt or ((z is None or abs(z) < 3) and chi2_v < 2 and chi2_t < 2)
            table.append((dt, window, a["seeds"], float(a["band_width"]),
                          float(a["band_width_error"]), z, chi2_v, chi2_t, agrees))
    with open(out_csv, "w") as out:
        out.write("dt,window,seeds,band_width,band_width_error,band_width_z,"
                  "v_theta_chi2_per_bin,dv_theta2_chi2_per_bin,agrees\n")
        for dt, window, seeds, width, width_error, z, chi2_v, chi2_t, agrees in table:
            out.write(f"{dt:g},{window},{seeds},{width:.6g},{width_error:.3g},{fmt(z, 3)},"
                      f"{fmt(chi2_v, 3)},{fmt(chi2_t, 3)},{'yes' if agrees else 'no'}\n")
    print(f"| dt | rotations | seeds | band width | z | chi2/bin v_theta, dv_theta2 "
          f"| agrees with dt = {reference_dt:g} |")
    print("|---|---|---|---|---|---|---|")
    for dt, window, seeds, width, width_error, z, chi2_v, chi2_t, agrees in table:
        print(f"| {dt:g} | {window} | {seeds} | {width:.4g} +- {width_error:.2g} | {fmt(z, 2)} "
              f"| {fmt(chi2_v, 2)}, {fmt(chi2_t, 2)} | {'yes' if agrees else 'no'} |")
    return 0


if __name__ == "__main__":
    sys.exit(main())
