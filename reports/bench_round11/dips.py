#!/usr/bin/env python3
"""The largest dip of the deviator below its running maximum before the peak (from 20 % of the
peak on, %) of every run folder NAME/o/curve.csv under OUT (the folders
`reports/bench_round10/accurate_run.py` writes, but its packing runs `pack_*`, which stop at
1e-4 strain), so that a post-peak stop can be set above it.

Usage: python3 reports/bench_round11/dips.py OUT
"""
import csv, glob, os, sys


def dip(path):
    rows = csv.DictReader(line for line in open(path) if not line.startswith("#"))
    q = [float(r["deviator_stress_Pa"]) for r in rows]
    peak = max(range(len(q)), key=q.__getitem__)
    top, worst = 0.0, 0.0
    for x in q[:peak]:
        top = max(top, x)
        if top > 0.2 * q[peak]:
            worst = max(worst, (top - x) / top)
    return 100 * worst


for path in sorted(glob.glob(f"{sys.argv[1]}/*/o/curve.csv")):
    if path.split(os.sep)[-3].startswith("pack_"):
        continue
    print(f"{path.split(os.sep)[-3]}: {dip(path):.2f} %")
