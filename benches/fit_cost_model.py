#!/usr/bin/env python3
"""Fits the encode figures of `CostModel::default()` to the frontier table of docs/benchmarks.md.

    python3 benches/fit_cost_model.py [docs/benchmarks.md]

Reads every row of the table under "The encode's frontier" (model, width and blocks, loops,
vertices and edges encoded, measured encode), computes for each the multiply-adds of the fused
Stage 1 (the formula of `dynaplan_gnn::encode_multiply_adds`), its attending rows times blocks
and its edges, and solves the least-squares line

    encode_us = multiply_adds / rate + row_blocks * row_block_us + edges * edge_us

with no figure negative (a time per unit of work is not), then prints the three figures and
each row's prediction against its measurement. Plain Python: no NumPy needed.
"""

import re
import sys

HORIZON = 40  # the presets' T


def rows_of(path):
    """(late, width, blocks, loops, vertices, edges, encode_ms) for each frontier row."""
    rows = []
    for line in open(path, encoding="utf-8"):
        cells = [c.strip().strip("*") for c in line.strip().strip("|").split("|")]
        net = re.fullmatch(r"(\d+), (\d+)(, late edge attention)?", cells[1]) if len(cells) >= 6 else None
        if not net:
            continue
        m = re.fullmatch(r"([\d,]+), ([\d,]+)", cells[4])
        ms = re.fullmatch(r"([\d.]+) ms", cells[5])
        if not (m and ms and cells[2].isdigit()) or cells[3] == "on demand":
            continue  # an encode on demand has its own figure (`on_demand_encode_us`)
        width, blocks = int(net.group(1)), int(net.group(2))
        late = bool(net.group(3)) or cells[0].startswith("late edge attention")
        vertices, edges = (int(x.replace(",", "")) for x in m.groups())
        rows.append((late, width, blocks, int(cells[2]), vertices, edges, float(ms.group(1))))
    return rows


def terms(late, c, blocks, loops, v, e):
    """The three predictors of a row: multiply-adds, row-blocks, edges."""
    t = HORIZON
    block = c * (2 * c + t) + t * c + 2 * c * c
    row_blocks = (v if late else v + e) * blocks
    stored = 0 if late and loops <= 1 else 1
    per_edge = (2 * loops + max(loops - 1, 0) + stored) * c * c
    macs = row_blocks * block + e * per_edge + loops * v * 2 * (c * 2 * c)
    return [float(macs), float(row_blocks), float(e)]


def solve(a, b):
    """Solves the square system a x = b by Gaussian elimination with pivoting."""
    n = len(b)
    m = [row[:] + [b[i]] for i, row in enumerate(a)]
    for i in range(n):
        p = max(range(i, n), key=lambda r: abs(m[r][i]))
        m[i], m[p] = m[p], m[i]
        for r in range(n):
            if r != i:
                f = m[r][i] / m[i][i]
                m[r] = [x - f * y for x, y in zip(m[r], m[i])]
    return [m[i][n] / m[i][i] for i in range(n)]


def least_squares(x, y, cols):
    """Least-squares coefficients of the columns `cols` (the others zero)."""
    # column scaling keeps the normal equations well conditioned
    scale = [max(abs(row[j]) for row in x) or 1.0 for j in cols]
    xs = [[row[j] / sc for j, sc in zip(cols, scale)] for row in x]
    m = len(cols)
    ata = [[sum(r[i] * r[j] for r in xs) for j in range(m)] for i in range(m)]
    aty = [sum(r[i] * yi for r, yi in zip(xs, y)) for i in range(m)]
    coef = [0.0] * len(x[0])
    for j, c, sc in zip(cols, solve(ata, aty), scale):
        coef[j] = c / sc
    return coef


def nonnegative_fit(x, y):
    """The least-squares fit with no negative figure (a time per unit of work is not negative):
    the best over every subset of the three columns whose own fit is non-negative."""
    best, best_err = None, float("inf")
    n = len(x[0])
    for mask in range(1, 1 << n):
        cols = [j for j in range(n) if mask >> j & 1]
        coef = least_squares(x, y, cols)
        if any(c < 0 for c in coef):
            continue
        err = sum((sum(c * v for c, v in zip(coef, xi)) - yi) ** 2 for xi, yi in zip(x, y))
        if err < best_err:
            best, best_err = coef, err
    return best


def main():
    path = sys.argv[1] if len(sys.argv) > 1 else "docs/benchmarks.md"
    rows = rows_of(path)
    if len(rows) < 3:
        sys.exit(f"{path}: found {len(rows)} frontier rows, need at least 3")
    x = [terms(*r[:6]) for r in rows]
    y = [r[6] * 1000.0 for r in rows]  # µs
    coef = nonnegative_fit(x, y)
    print(f"{len(rows)} rows of {path}")
    print(f"encode_multiply_adds_per_us = {1.0 / coef[0]:,.0f}")
    print(f"row_block_us = {coef[1]:.4f}")
    print(f"edge_us = {coef[2]:.4f}")
    worst = 0.0
    for r, xi, yi in zip(rows, x, y):
        pred = sum(c * v for c, v in zip(coef, xi))
        worst = max(worst, abs(pred - yi) / yi)
        kind = "late" if r[0] else "full"
        print(f"  {kind} w{r[1]} b{r[2]} l{r[3]} {r[4]}/{r[5]}: measured {yi / 1000:.2f} ms, predicted {pred / 1000:.2f} ms")
    print(f"largest relative error {worst:.0%}")


if __name__ == "__main__":
    main()
