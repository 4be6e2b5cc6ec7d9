#!/usr/bin/env python3
"""Counts a crate's public API from its rustdoc pages: the items rustdoc's `all.html` lists
(types, functions, constants, aliases, traits, macros) and the methods and associated items
documented on the crate's own types and traits (trait implementations not counted).

    cargo doc -p dynaplan-robot --no-deps && python3 benches/public_items.py dynaplan_robot
"""
import collections
import pathlib
import re
import sys

crate = sys.argv[1] if len(sys.argv) > 1 else "dynaplan_robot"
root = pathlib.Path(__file__).resolve().parent.parent / "target" / "doc" / crate
listing = (root / "all.html").read_text()
items = re.findall(r'<li><a href="([^"]+\.html)">', listing)
kinds = collections.Counter(pathlib.Path(h).name.split(".")[0] for h in items)
methods = 0
for href in items:
    kind = pathlib.Path(href).name.split(".")[0]
    if kind not in ("struct", "enum", "trait"):
        continue
    page = (root / href).read_text()
    # inherent methods and a trait's own items; sections of trait implementations are skipped
    inherent = page.split('id="trait-implementations"')[0]
    methods += len(set(re.findall(r'id="((?:method|tymethod|associatedconstant)\.[A-Za-z0-9_]+)"', inherent)))
print(f"{crate}: {len(items)} items ({', '.join(f'{n} {k}' for k, n in sorted(kinds.items()))}), {methods} methods and associated items")
