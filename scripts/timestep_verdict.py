"""What the timestep-study scripts share (scripts/timestep-study.py,
scripts/yield-timestep-study.py, scripts/couette-timestep-study.py): reading the server,
printing numbers and CSV rows, comparing each dt with the reference, and the verdict.
Standard library only."""
import json
import urllib.request


def get(url):
    with urllib.request.urlopen(url, timeout=300) as answer:
        return json.load(answer)


def fmt(value, digits=4):
    return "" if value is None else f"{value:.{digits}g}"


def largest_agreeing_dt(verdict, dts, cases):
    """The largest dt at which every case agrees with the reference, as does every
    smaller dt; verdict maps (dt, case) to True when that row agrees."""
    chosen = dts[0]
    for dt in dts:
        if all(verdict.get((d, case), False) for d in dts if d <= dt for case in cases):
            chosen = dt
    return chosen


def find_sweep(api, sweep_id, name_prefix):
    """The sweep `sweep_id`, or else the first whose name starts with `name_prefix`."""
    sweeps = get(f"{api}/sweeps")["sweeps"]
    return next(s for s in sweeps if (s.get("id") == sweep_id if sweep_id
                                      else s["name"].startswith(name_prefix)))


def against_reference(table, dts, cases):
    """(case, dt, row, reference row) for each case and dt that has both, case by case;
    table maps (dt, case) to a row and the reference is the smallest dt's row."""
    for case in cases:
        reference = table.get((dts[0], case))
        for dt in dts:
            row = table.get((dt, case))
            if row is not None and reference is not None:
                yield case, dt, row, reference


def csv_row(values, agrees):
    """One CSV line: floats to 7 digits, None empty, then yes or no."""
    cells = (fmt(v, 7) if isinstance(v, float) else ("" if v is None else str(v)) for v in values)
    return ",".join(cells) + f",{'yes' if agrees else 'no'}\n"
