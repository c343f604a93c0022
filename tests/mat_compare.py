#!/usr/bin/env python3
"""mat_compare.py CSV MAT -- run by tests/system/test_mat.c: reads the MAT
file with scipy.io.loadmat and compares it with the CSV it was written
from: every value of every column (numbers as Python's float() reads the
CSV text, NaN equal to NaN; text columns as strings), the 'columns' list,
the 'units' list (as mat_io.h derives them from the suffixes), 'source'.
Exit 0 when all agree, 1 with the first difference on stdout."""
import math
import sys

import scipy.io

UNITS = [("_mps", "m/s"), ("_Aps", "A/s"), ("_kJ", "kJ"), ("_kg", "kg"), ("_Ohm", "Ohm"),
         ("_frac", "1"), ("_pct", "%"), ("_Ah", "Ah"), ("_s", "s"), ("_A", "A"), ("_V", "V"),
         ("_W", "W"), ("_J", "J"), ("_g", "g"), ("_m", "m"), ("_K", "K")]


def unit_of(col):
    for suffix, unit in UNITS:
        if len(col) > len(suffix) and col.endswith(suffix):
            return unit
    return "1" if col.split(".")[-1].startswith("soc") else ""


def mat_name(s):
    out = "" if s[:1].isalpha() else "x"
    out += "".join(c if c.isalnum() or c == "_" else "_" for c in s)
    return out[:63]


def text(v):
    """A MAT string as Python text (an empty char array reads back empty)."""
    return "" if getattr(v, "size", 1) == 0 else str(v)


def as_list(v):
    if isinstance(v, str):
        return [v]
    try:
        return list(v)
    except TypeError:
        return [v]


def main():
    csv_path, mat_path = sys.argv[1], sys.argv[2]
    with open(csv_path) as f:
        lines = f.read().splitlines()
    header = lines[0].split(",")
    rows = [l.split(",") for l in lines[1:]]
    m = scipy.io.loadmat(mat_path, squeeze_me=True, struct_as_record=False, chars_as_strings=True)
    cols = [text(c) for c in as_list(m["columns"])]
    if cols != header:
        print("columns: %s (expected %s)" % (cols[:5], header[:5]))
        return 1
    units = [text(u) for u in as_list(m["units"])]
    want_units = [unit_of(c) for c in header]
    if units != want_units:
        bad = [(c, u, w) for c, u, w in zip(header, units, want_units) if u != w]
        print("units: %s" % bad[:3])
        return 1
    if not str(m["source"]).endswith(csv_path.rsplit("/", 1)[-1]):
        print("source: %s" % m["source"])
        return 1
    checked = 0
    for j, col in enumerate(header):
        if "." in col:
            top, field = col.split(".", 1)
            var = getattr(m[mat_name(top)], mat_name(field))
        else:
            var = m[mat_name(col)]
        values = as_list(var)
        if len(values) != len(rows):
            print("%s: %d values (expected %d)" % (col, len(values), len(rows)))
            return 1
        texts = [r[j] for r in rows]
        try:
            numbers = [float(t) for t in texts]
        except ValueError:
            numbers = None
        for i, v in enumerate(values):
            if numbers is None:
                ok = text(v) == texts[i]
            else:
                w = numbers[i]
                ok = (math.isnan(w) and math.isnan(float(v))) or float(v) == w
            if not ok:
                print("%s row %d: %r (expected %r)" % (col, i + 1, v, texts[i]))
                return 1
            checked += 1
    print("%s: %d values in %d columns equal" % (mat_path, checked, len(header)))
    return 0


if __name__ == "__main__":
    sys.exit(main())
