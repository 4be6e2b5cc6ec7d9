#!/usr/bin/env bash
# Issue #17, items 1-2: the same training with the shipped per-step labels and with the
# followable labels (only the expert steps the learned planner's rules allow, the loss masked to
# the slots they allow), same seeds, same problems, same budget; then GNN-TE of each model on the
# held-out 2arms sets of docs/results.md (200 random, seed 1; 200 hard, seed 2; discrete time).
#
# Run: benches/label_ablation.sh [WORK_DIR]   (resumable: run it again after an interruption)
# Prints one table row per scheme and set; writes WORK_DIR/ablation.md.
set -euo pipefail
work=${1:-target/label-ablation}
env=2arms
mkdir -p "$work"
cargo build --release -p dynaplan-cli
bin="$work/dynaplan.$$"
cp target/release/dynaplan "$bin"
trap 'rm -f "$bin"' EXIT
small=(--vertices 200 --k 20 --time-model discrete --quiet)
$bin generate --env $env --count 800 --seed 100 "${small[@]}" --out "$work/train.dps"
$bin generate --env $env --count 50 --seed 200 "${small[@]}" --out "$work/val.dps"
$bin generate --env $env --count 100 --seed 300 --hard "${small[@]}" --out "$work/pool.dps"
$bin generate --env $env --count 200 --seed 1 --time-model discrete --quiet --out "$work/test.dps"
$bin generate --env $env --count 200 --seed 2 --hard --time-model discrete --quiet --out "$work/test-hard.dps"
schedule=(--epochs 3 --dagger-rounds 2 --round-epochs 1 --mine-per-round 25)
for labels in per-step followable; do
  model="$work/$env-$labels"
  if [ ! -f "$model.done" ]; then
    resume=()
    [ -f "$model.train.json" ] && resume=(--resume)
    $bin train --env $env --train "$work/train.dps" --val "$work/val.dps" --mine "$work/pool.dps" \
      "${schedule[@]}" --labels "$labels" --seed 0 --out "$model" --quiet "${resume[@]}"
    touch "$model.done"
  fi
  for set in test test-hard; do
    RAYON_NUM_THREADS=1 $bin eval --problems "$work/$set.dps" --time-model discrete --quiet \
      --planners sipp,gnn-te --model "$model" --json > "$work/$labels-$set.json"
  done
done
python3 - "$work" <<'PY'
import json, sys
work = sys.argv[1]
rows = ["| labels | set | GNN-TE success | path time ratio | edge attempts (paper's unit) |",
        "|---|---|---|---|---|"]
for labels in ("per-step", "followable"):
    for s in ("test", "test-hard"):
        r = json.load(open(f"{work}/{labels}-{s}.json"))
        g = r["planners"]["gnn-te"]
        rows.append(f"| {labels} | {'hard' if s.endswith('hard') else 'random'} | "
                    f"{100 * g['success_rate']:.1f}% | {100 * g['path_time_ratio']:.1f}% | "
                    f"{g.get('paper_checks', float('nan')):.1f} |")
open(f"{work}/ablation.md", "w").write("\n".join(rows) + "\n")
print("\n".join(rows))
PY
