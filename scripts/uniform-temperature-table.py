#!/usr/bin/env python3
# The table of docs/REPRODUCTION.md, "A sheared system held at a uniform temperature",
# from the CSVs scripts/friction-tables.sh wrote: per bath T and u, the interior bins' steady
# <dv_y^2> (mean, min, max, spread), max |v_x/u - y/L_y|, the smoothed <Delta>_y against the
# linear profile averaged over t = 6000-10200, and the served t_l. Usage: uniform-temperature-table.py DATA_DIR
import csv, os, sys
from collections import defaultdict
D = sys.argv[1]
def rows(f):
    p = os.path.join(D, f)
    return list(csv.DictReader(open(p))) if os.path.exists(p) else []
def fmt(x, digits=0):
    return "-" if x in (None, "") else ("%.*f" % (digits, float(x)))
out = ["| T (bath) | u | seeds | <dv_y^2> interior bins: mean (min - max) | spread | max \\|v_x/u - y/L_y\\| (steady) | <Delta>_y vs linear, t = 6000-10200 | t_l (late reference) | resolved |",
       "|---|---|---|---|---|---|---|---|---|"]
for T in ("0.003", "0.001", "0"):
    tl = {r["u"]: r for r in rows(f"uniform_tl_T{T}.csv")}
    prof = defaultdict(list)
    for r in rows(f"uniform_steady_profiles_T{T}.csv"): prof[r["u"]].append(r)
    nl = defaultdict(list)
    for r in rows(f"uniform_nonlinearity_linear_T{T}.csv"): nl[r["u"]].append(r)
    for u in sorted(prof, key=float):
        rs = prof[u]; inner = rs[1:-1]
        d = [float(r["dvy2"]) for r in inner]; m = sum(d)/len(d)
        dev = max(abs(float(r["v_x_over_u"]) - float(r["y_over_L_y"])) for r in inner)
        late = [float(r["smoothed_delta"]) for r in nl[u] if r["smoothed_delta"] and 6000 <= float(r["time"]) <= 10200]
        t = tl.get(u, {})
        tlv = fmt(t.get("t_l")) + ((" +- " + fmt(t.get("t_l_error"))) if t.get("t_l_error") else "")
        res = t.get("resolved", "-") + ("" if not t.get("unresolved_reason") else " (" + t["unresolved_reason"].replace(";", ", ") + ")")
        out.append(f"| {'athermal' if T == '0' else T} | {u} | {rs[0]['seeds']} | {m:.2e} ({min(d):.2e} - {max(d):.2e}) | {100*(max(d)-min(d))/m:.0f} % | {dev:.3f} | {sum(late)/len(late) if late else float('nan'):.3f} | {tlv} | {res} |")
print("\n".join(out))
