#!/usr/bin/env python3
# The tables of docs/REPRODUCTION.md, "A sheared system held at a uniform temperature",
# from the CSVs scripts/friction-tables.sh wrote, one per cell (half-height L_y = 36.35
# over u; the standard cell L_y = 72.7 at u = 0.0727): per bath T and u, the interior
# bins' steady <dv_y^2> (mean, min, max, spread across the cell), max |v_x/u - y/L_y| with
# the standard error over seeds of that bin, a weighted straight line through the steady
# v_x/u of the interior bins (chi^2 per degree of freedom with the served errors: about 1
# for a profile linear within its errors; the largest residual in errors), the smoothed
# <Delta>_y against the linear profile averaged over t = 0.5-0.85 t_end, and the served
# t_l with its jackknife error. Usage: uniform-temperature-table.py DATA_DIR
import csv, os, sys
from collections import defaultdict

D = sys.argv[1]


def rows(f):
    p = os.path.join(D, f)
    return list(csv.DictReader(open(p))) if os.path.exists(p) else []


def fmt(x, digits=0):
    return "-" if x in (None, "") else ("%.*f" % (digits, float(x)))


def line_fit(y, v, e):
    """Weighted least squares v = a + b y; returns chi^2 / dof and max |residual| / error."""
    w = [1 / s**2 for s in e]
    S, Sy, Sv = sum(w), sum(wi * yi for wi, yi in zip(w, y)), sum(wi * vi for wi, vi in zip(w, v))
    ym, vm = Sy / S, Sv / S
    b = sum(wi * (yi - ym) * (vi - vm) for wi, yi, vi in zip(w, y, v)) / sum(wi * (yi - ym) ** 2 for wi, yi in zip(w, y))
    a = vm - b * ym
    r = [(vi - a - b * yi) / s for yi, vi, s in zip(y, v, e)]
    return sum(x * x for x in r) / (len(r) - 2), max(abs(x) for x in r), b


for tag, title in (("", "half-height cell, L_y = 36.35"), ("_L72.7", "standard cell, L_y = 72.7")):
    out = [f"{title}:", "",
           "| T (bath) | u | seeds | <dv_y^2> interior bins: mean (min - max) | spread | max \\|v_x/u - y/L_y\\| (steady) | line fit: slope, chi^2/dof, max \\|residual\\| / error | <Delta>_y vs linear, t = 0.5-0.85 t_end | t_l (late reference) | resolved |",
           "|---|---|---|---|---|---|---|---|---|---|"]
    found = False
    for T in ("0.003", "0.001", "0.0005", "0"):
        tl = {r["u"]: r for r in rows(f"uniform{tag}_tl_T{T}.csv")}
        prof = defaultdict(list)
        for r in rows(f"uniform{tag}_steady_profiles_T{T}.csv"):
            prof[r["u"]].append(r)
        nl = defaultdict(list)
        for r in rows(f"uniform{tag}_nonlinearity_linear_T{T}.csv"):
            nl[r["u"]].append(r)
        for u in sorted(prof, key=float):
            found = True
            rs = prof[u]
            inner = rs[1:-1]
            d = [float(r["dvy2"]) for r in inner]
            m = sum(d) / len(d)
            devs = [(abs(float(r["v_x_over_u"]) - float(r["y_over_L_y"])), float(r["v_x_over_u_error"] or "nan")) for r in inner]
            dev, dev_error = max(devs)
            y = [float(r["y_over_L_y"]) for r in inner]
            v = [float(r["v_x_over_u"]) for r in inner]
            e = [float(r["v_x_over_u_error"]) for r in inner] if all(r["v_x_over_u_error"] for r in inner) else None
            fit = "-"
            if e:
                chi2, worst, slope = line_fit(y, v, e)
                fit = f"{slope:.3f}, {chi2:.2f}, {worst:.1f}"
            times = [float(r["time"]) for r in nl[u]]
            t_end = max(times) if times else 0
            late = [float(r["smoothed_delta"]) for r in nl[u]
                    if r["smoothed_delta"] and 0.5 * t_end <= float(r["time"]) <= 0.85 * t_end]
            t = tl.get(u, {})
            tlv = fmt(t.get("t_l")) + ((" +- " + fmt(t.get("t_l_error"))) if t.get("t_l_error") else "")
            res = t.get("resolved", "-") + ("" if not t.get("unresolved_reason") else " (" + t["unresolved_reason"].replace(";", ", ") + ")")
            out.append(f"| {'athermal' if T == '0' else T} | {u} | {rs[0]['seeds']} | {m:.2e} ({min(d):.2e} - {max(d):.2e}) | {100 * (max(d) - min(d)) / m:.0f} % | "
                       f"{dev:.3f} +- {dev_error:.3f} | {fit} | {sum(late) / len(late) if late else float('nan'):.3f} | {tlv} | {res} |")
    if found:
        print("\n".join(out) + "\n")
