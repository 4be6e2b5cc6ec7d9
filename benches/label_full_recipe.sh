#!/usr/bin/env bash
# Issue #17: the shipped 2arms recipe (benches/train_models.sh) trained with the followable
# labels instead of the per-step ones — same seeds, problems and schedule — then GNN-TE,
# GNN-TE w. BT and hybrid of both models (the new one and the shipped fixtures/models/2arms) on
# the held-out 2arms sets of docs/results.md (200 random, seed 1; 200 hard, seed 2; 1000 samples,
# k = 50; discrete time). Resumable: run it again after an interruption.
#
# Run: benches/label_full_recipe.sh [WORK_DIR]   (prints a table; writes WORK_DIR/compare.md)
set -euo pipefail
work=${1:-target/models-followable}
LABELS=followable SHIP=0 MODELS_WORK="$work" benches/train_models.sh 2arms
bin=target/release/dynaplan
planners=sipp,gnn-te,gnn-te-bt,hybrid
for kind in random hard; do
  if [ $kind = random ]; then seed=1; flag=(); else seed=2; flag=(--hard); fi
  set_file="$work/test-$kind.dps"
  $bin generate --env 2arms --count 200 --seed $seed "${flag[@]}" --time-model discrete --quiet \
    --out "$set_file"
  for model in "$work/2arms" fixtures/models/2arms; do
    name=$([ "$model" = fixtures/models/2arms ] && echo shipped || echo followable)
    RAYON_NUM_THREADS=1 $bin eval --problems "$set_file" --time-model discrete --quiet \
      --planners $planners --model "$model" --json > "$work/eval-$name-$kind.json"
  done
done
python3 - "$work" <<'PY'
import json, sys
work = sys.argv[1]
rows = ["| model | set | planner | success | path time ratio | edge attempts (paper's unit) |",
        "|---|---|---|---|---|---|"]
for name in ("shipped", "followable"):
    for kind in ("random", "hard"):
        r = json.load(open(f"{work}/eval-{name}-{kind}.json"))["planners"]
        for p in ("gnn-te", "gnn-te-bt", "hybrid"):
            g = r[p]
            rows.append(f"| {name} | {kind} | {p} | {100 * g['success_rate']:.1f}% | "
                        f"{100 * g['path_time_ratio']:.1f}% | {g.get('paper_checks', float('nan')):.1f} |")
open(f"{work}/compare.md", "w").write("\n".join(rows) + "\n")
print("\n".join(rows))
PY
