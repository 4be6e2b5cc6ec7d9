#!/usr/bin/env python3
"""Prints the median (and its 95% interval) of every criterion benchmark under target/criterion.

Usage: python3 benches/medians.py [GROUP]   (after `cargo bench`)
"""
import json
import pathlib
import sys

root = pathlib.Path(__file__).resolve().parent.parent / "target" / "criterion"
group = sys.argv[1] if len(sys.argv) > 1 else None
for est in sorted(root.glob("**/new/estimates.json")):
    bench = est.parent.parent.relative_to(root)
    if group and not str(bench).startswith(group):
        continue
    m = json.loads(est.read_text())["median"]
    lo, hi = m["confidence_interval"]["lower_bound"], m["confidence_interval"]["upper_bound"]
    print(f"{str(bench):<55} {m['point_estimate']:>12.1f}  [{lo:.1f}, {hi:.1f}]")
