#!/usr/bin/env python3
# The table of docs/REPRODUCTION.md, "Dynamic friction (b_t)", from the CSVs
# scripts/friction-tables.sh wrote: per b_t, the served t_l against the late reference and
# against the linear profile (jackknife errors, noise floor, reference drift, whether
# resolved, t_end_needed), and read off the served smoothed <Delta(t)>_y against the linear
# profile: the first time it is below the threshold, and its largest value after that
# (how far the ensemble profile wanders back); then the levels 0.2, 0.1, 0.05 of the
# smoothed curve (late reference) crossed by b_t = 0 and b_t = b_n. Usage: friction-table.py DATA_DIR
import csv, os, sys

D = sys.argv[1]
THRESHOLD = 0.05


def rows(f):
    p = os.path.join(D, f)
    return list(csv.DictReader(open(p))) if os.path.exists(p) else []


def fmt(x, digits=0):
    return "-" if x in (None, "") else ("%.*f" % (digits, float(x)))


def tl_cell(r):
    if not r:
        return "-"
    v = fmt(r.get("t_l")) if r.get("t_l") else "not reached"
    return v + (" +- " + fmt(r["t_l_error"]) if r.get("t_l_error") else "")


def checks(r):
    if not r:
        return "-"
    why = r.get("unresolved_reason") or ""
    need = f", t_end needed {fmt(r['t_end_needed'])}" if r.get("t_end_needed") else ""
    return f"{r['resolved']}" + (f" ({why.replace(';', ', ')}{need})" if why else "") + \
        f"; floor {fmt(r['noise_floor'], 3)}, drift {fmt(r['reference_drift'], 3)}"


print("| b_t | x_gamma_t = b_t / b_n | seeds | t_end | t_l, late reference | checks | t_l, linear reference | checks | first below 0.05 (linear ref.) | largest after it |")
print("|---|---|---|---|---|---|---|---|---|---|")
for b in ("0", "0.00452", "0.0452"):
    late = rows(f"friction_tl_bt{b}.csv")
    lin = rows(f"friction_tl_linear_bt{b}.csv")
    curve = rows(f"friction_nonlinearity_linear_bt{b}.csv")
    if not late:
        continue
    r, rl = late[0], (lin[0] if lin else None)
    t = [float(c["time"]) for c in curve]
    d = [float(c["smoothed_delta"]) for c in curve]
    first = next((i for i, x in enumerate(d) if x < THRESHOLD), None)
    after = max(d[first:]) if first is not None else None
    print(f"| {b} | {float(b) / 0.00452:.0f} | {r['seeds']}{' (in progress)' if r['in_progress'] == 'true' else ''} | "
          f"{fmt(t[-1] + (t[1] - t[0]) / 2 if len(t) > 1 else None)} | {tl_cell(r)} | {checks(r)} | {tl_cell(rl)} | {checks(rl)} | "
          f"{fmt(t[first]) if first is not None else 'not yet'} | {f'{after:.3f}' if after is not None else '-'} |")

# The level crossings of the served smoothed <Delta(t)>_y (late reference) of b_t = 0 and
# b_t = b_n: the first time below each level, and their ratio.
curves = {}
for b in ("0", "0.00452"):
    c = rows(f"friction_nonlinearity_bt{b}.csv")
    curves[b] = ([float(r["time"]) for r in c], [float(r["smoothed_delta"]) for r in c])
if all(curves[b][0] for b in curves):
    print("\n| <Delta>_y falls below | b_t = 0 | b_t = b_n | ratio |\n|---|---|---|---|")
    for level in (0.2, 0.1, 0.05):
        first = {b: next((t for t, x in zip(*curves[b]) if x < level), None) for b in curves}
        ratio = f"{first['0.00452'] / first['0']:.2f}" if first["0"] and first["0.00452"] else "-"
        print(f"| {level} | {fmt(first['0'])} | {fmt(first['0.00452'])} | {ratio} |")
