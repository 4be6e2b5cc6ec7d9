#!/usr/bin/env bash
# Issue #17, item 3: the train/test shift. The shipped models train on 200-sample roadmaps with
# k = 20 and are tested on 1000 samples with k = 50. This evaluates the shipped 2arms model on
# held-out sets drawn the same way as docs/results.md's (200 random, seed 1; 200 hard, seed 2;
# discrete time) at both sizes.
#
# Run: benches/size_shift.sh [WORK_DIR]   (prints a table; writes WORK_DIR/size_shift.md)
set -euo pipefail
work=${1:-target/size-shift}
env=${ENV_NAME:-2arms}
mkdir -p "$work"
cargo build --release -p dynaplan-cli
bin=target/release/dynaplan
for size in "200 20" "1000 50"; do
  set -- $size
  for kind in random hard; do
    if [ $kind = random ]; then seed=1; flag=(); else seed=2; flag=(--hard); fi
    f="$work/$env-$1-$kind.dps"
    $bin generate --env $env --count 200 --seed $seed "${flag[@]}" --vertices $1 --k $2 \
      --time-model discrete --quiet --out "$f"
    RAYON_NUM_THREADS=1 $bin eval --problems "$f" --time-model discrete --quiet \
      --planners sipp,gnn-te --json > "$work/$env-$1-$kind.json"
  done
done
python3 - "$work" "$env" <<'PY'
import json, sys
work, env = sys.argv[1], sys.argv[2]
rows = ["| roadmap | set | GNN-TE success | path time ratio | edge attempts (paper's unit) |",
        "|---|---|---|---|---|"]
for size, k in (("200", 20), ("1000", 50)):
    for kind in ("random", "hard"):
        g = json.load(open(f"{work}/{env}-{size}-{kind}.json"))["planners"]["gnn-te"]
        rows.append(f"| {size} samples, k = {k} | {kind} | {100 * g['success_rate']:.1f}% | "
                    f"{100 * g['path_time_ratio']:.1f}% | {g.get('paper_checks', float('nan')):.1f} |")
open(f"{work}/size_shift.md", "w").write("\n".join(rows) + "\n")
print("\n".join(rows))
PY
