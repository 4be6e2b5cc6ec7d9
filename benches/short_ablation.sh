#!/usr/bin/env bash
# Issue #17: one short training budget, several arms that differ in one switch of `dynaplan
# train`, same seeds, same problems; then GNN-TE of each arm's model on the held-out 2arms sets of
# docs/results.md (200 random, seed 1; 200 hard, seed 2; discrete time).
#
# Run: benches/short_ablation.sh WORK_DIR NAME:"TRAIN ARGS" [NAME:"TRAIN ARGS" ...]
#   e.g. benches/short_ablation.sh target/label-ablation per-step:"--labels per-step" \
#          followable:"--labels followable"
# Resumable (run it again after an interruption); arms finished in WORK_DIR before are reused,
# so arms of the same name must mean the same arguments. Prints one table row per arm and set;
# writes WORK_DIR/ablation-<names>.md.
set -euo pipefail
work=${1:?WORK_DIR}
shift
[ $# -ge 1 ] || { echo "give one or more NAME:\"TRAIN ARGS\" arms" >&2; exit 2; }
env=2arms
mkdir -p "$work"
cargo build --release -p dynaplan-cli
bin="$work/dynaplan.$$"
cp target/release/dynaplan "$bin"
trap 'rm -f "$bin"' EXIT
small=(--vertices 200 --k 20 --time-model discrete --quiet)
gen() { [ -f "$work/$1.dps" ] || $bin generate --env $env "${@:2}" --out "$work/$1.dps"; }
gen train --count 800 --seed 100 "${small[@]}"
gen val --count 50 --seed 200 "${small[@]}"
gen pool --count 100 --seed 300 --hard "${small[@]}"
gen test --count 200 --seed 1 --time-model discrete --quiet
gen test-hard --count 200 --seed 2 --hard --time-model discrete --quiet
schedule=(--epochs 3 --dagger-rounds 2 --round-epochs 1 --mine-per-round 25)
names=()
for arm in "$@"; do
  name=${arm%%:*}
  read -r -a args <<< "${arm#*:}"
  names+=("$name")
  model="$work/$env-$name"
  if [ ! -f "$model.done" ]; then
    resume=()
    [ -f "$model.train.json" ] && resume=(--resume)
    $bin train --env $env --train "$work/train.dps" --val "$work/val.dps" --mine "$work/pool.dps" \
      "${schedule[@]}" "${args[@]}" --seed 0 --out "$model" --quiet "${resume[@]}"
    touch "$model.done"
  fi
  for set in test test-hard; do
    out="$work/$name-$set.json"
    if [ ! -f "$out" ]; then
      RAYON_NUM_THREADS=1 $bin eval --problems "$work/$set.dps" --time-model discrete --quiet \
        --planners sipp,gnn-te --model "$model" --json > "$out.part"
      mv "$out.part" "$out"
    fi
  done
done
python3 - "$work" "${names[@]}" <<'PY'
import json, sys
work, names = sys.argv[1], sys.argv[2:]
rows = ["| arm | set | GNN-TE success | path time ratio | edge attempts (paper's unit) |",
        "|---|---|---|---|---|"]
for name in names:
    for s in ("test", "test-hard"):
        r = json.load(open(f"{work}/{name}-{s}.json"))
        g = r["planners"]["gnn-te"]
        rows.append(f"| {name} | {'hard' if s.endswith('hard') else 'random'} | "
                    f"{100 * g['success_rate']:.1f}% | {100 * g['path_time_ratio']:.1f}% | "
                    f"{g.get('paper_checks', float('nan')):.1f} |")
open(f"{work}/ablation-{'-'.join(names)}.md", "w").write("\n".join(rows) + "\n")
print("\n".join(rows))
PY
