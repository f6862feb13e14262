"""Small CSV tables shipped in isph/data (calibration tables): read and write rows."""
from __future__ import annotations

import csv
from pathlib import Path


def read_rows(path, fields, text=(), ints=()):
    """Rows of the CSV at ``path`` as dicts: ``text`` fields kept as strings, ``ints`` as
    int, the other ``fields`` as float; empty cells as None.  No file: no rows."""
    if not Path(path).exists():
        return []
    out = []
    with open(path, newline="") as f:
        for row in csv.DictReader(f):
            r = dict(row)
            for k in fields:
                if k in text:
                    continue
                v = r.get(k, "")
                r[k] = None if v in ("", None) else (int(v) if k in ints else float(v))
            out.append(r)
    return out


def write_rows(path, rows, fields):
    """Write ``rows`` (dicts) with the header ``fields``; floats to 6 significant digits."""
    Path(path).parent.mkdir(parents=True, exist_ok=True)
    with open(path, "w", newline="") as f:
        w = csv.DictWriter(f, fieldnames=fields)
        w.writeheader()
        for r in rows:
            w.writerow({k: ("" if r.get(k) is None else
                            (f"{r[k]:.6g}" if isinstance(r[k], float) else r[k]))
                        for k in fields})
