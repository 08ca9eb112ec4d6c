#!/usr/bin/env python3
"""Compares two run folders CSV by CSV: for every numeric column, the largest difference
relative to the column's largest magnitude in the first run. Prints one line per file
(its worst column) and, for body.csv, the force columns; exit status 1 if any file differs
by more than --tolerance (relative), 0 otherwise.

    tools/compare-runs.py BASE_DIR NEW_DIR [--tolerance 1e-9]
"""
import csv
import math
import pathlib
import sys


def read(path):
    with open(path, newline="") as f:
        rows = [r for r in csv.reader(f) if r and not r[0].startswith("#")]
    return rows[0], rows[1:]


def column_diffs(a_path, b_path):
    ha, ra = read(a_path)
    hb, rb = read(b_path)
    if ha != hb or len(ra) != len(rb):
        return None
    cols = {}
    for c, name in enumerate(ha):
        try:
            cols[name] = ([float(r[c]) for r in ra], [float(r[c]) for r in rb])
        except ValueError:
            continue
    out = {}
    for name, (xa, xb) in cols.items():
        # A vector component is compared at the scale of the vector: its x and z
        # columns share the larger magnitude (a symmetric body's fx is round-off of fz).
        partner = name.replace("x", "\0").replace("z", "x").replace("\0", "z")
        family = [xa] + ([cols[partner][0]] if partner in cols and partner != name else [])
        scale = max((abs(x) for col in family for x in col if math.isfinite(x)), default=0.0)
        d = max((abs(x - y) for x, y in zip(xa, xb) if math.isfinite(x)), default=0.0)
        out[name] = d / scale if scale > 0 else d
    return out


def main():
    args = sys.argv[1:]
    tol = 1e-9
    if "--tolerance" in args:
        i = args.index("--tolerance")
        tol = float(args[i + 1])
        del args[i : i + 2]
    base, new = map(pathlib.Path, args)
    worst_all = 0.0
    for a in sorted(base.rglob("*.csv")):
        b = new / a.relative_to(base)
        if not b.exists():
            print(f"{a.relative_to(base)}: missing in {new}")
            worst_all = math.inf
            continue
        d = column_diffs(a, b)
        if d is None:
            print(f"{a.relative_to(base)}: different header or row count")
            worst_all = math.inf
            continue
        name, worst = max(d.items(), key=lambda kv: kv[1], default=("-", 0.0))
        worst_all = max(worst_all, worst)
        line = f"{a.relative_to(base)}: worst relative difference {worst:.2e} ({name})"
        if a.name == "body.csv":
            forces = {k: v for k, v in d.items() if k.startswith("f")}
            line += "; " + ", ".join(f"{k} {v:.2e}" for k, v in forces.items())
        print(line)
    print(f"worst over all files: {worst_all:.2e} (tolerance {tol:.0e})")
    sys.exit(0 if worst_all <= tol else 1)


main()
