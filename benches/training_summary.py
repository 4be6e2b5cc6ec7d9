#!/usr/bin/env python3
"""The rows of docs/training.md's "Measured" table from training runs' own logs.

    python3 benches/training_summary.py RUN [RUN ...]     e.g. target/models/kuka7

RUN is a `dynaplan train --out` path: its RUN.log.csv (one line per epoch) and RUN.train.json
(the DAgger rounds). Prints one markdown row per run: epochs, DAgger rounds, decisions at the
end, mined problems, validation success after the first and the last epoch, the training wall
time (epochs and rounds summed, minutes) and the mean epoch (seconds).
"""
import csv
import json
import sys


def row(run):
    with open(f"{run}.log.csv") as f:
        epochs = list(csv.DictReader(f))
    with open(f"{run}.train.json") as f:
        rounds = json.load(f)["rounds"]
    epoch_s = sum(float(e["wall_s"]) for e in epochs)
    total_min = (epoch_s + sum(r["wall_s"] for r in rounds)) / 60
    mined = sum(r["mined"] if isinstance(r["mined"], int) else len(r["mined"]) for r in rounds)
    first, last = (f"{100 * float(epochs[i]['val_success']):.0f}%" for i in (0, -1))
    return (f"| {run} | {len(epochs)} | {len(rounds)} | {epochs[-1]['decisions']} | {mined} | "
            f"{first} → {last} | {total_min:.1f} | {epoch_s / len(epochs):.0f} |")


def main():
    if len(sys.argv) < 2:
        print(__doc__, file=sys.stderr)
        return 2
    print("| model | epochs | DAgger rounds | decisions at the end | mined problems | "
          "validation success after epoch 1 → last | training wall time (min) | mean epoch (s) |")
    print("|---|---|---|---|---|---|---|---|")
    for run in sys.argv[1:]:
        print(row(run))
    return 0


if __name__ == "__main__":
    sys.exit(main())
