#!/usr/bin/env bash
# Issue #17: what the learned planner's "at most one wait in a row" rule costs. Evaluates GNN-TE
# (greedy and with the reference's backtracking) and Dijkstra-H on an environment's held-out
# sets (docs/results.md: 200 random, seed 1; 200 hard, seed 2; discrete time; one thread) under
# the paper's rule (--max-waits 1) and with up to MAX_WAITS one-step waits in a row, and prints
# one markdown row per planner, set and rule.
#
#   benches/wait_rule.sh ENV [MODEL] [SETS_DIR]     # MODEL: default the shipped fixtures/models/ENV
#   MAX_WAITS=40 (default; the horizon T) sets the relaxed rule.
set -euo pipefail
env=${1:?usage: benches/wait_rule.sh ENV [MODEL] [SETS_DIR]}
model=${2:-fixtures/models/$env}
sets=${3:-target/paper-tables}
relaxed=${MAX_WAITS:-40}
work=${WORK:-target/wait-rule}
mkdir -p "$work"
cargo build --release -p dynaplan-cli
bin=target/release/dynaplan
for kind in random hard; do
  if [ "$kind" = random ]; then seed=1 flag=() suffix=""; else seed=2 flag=(--hard) suffix="-hard"; fi
  set_file="$sets/$env$suffix.dps"
  $bin generate --env "$env" --count 200 --seed $seed "${flag[@]}" --time-model discrete \
    --out "$set_file" --quiet
  for waits in 1 "$relaxed"; do
    RAYON_NUM_THREADS=1 $bin eval --problems "$set_file" --time-model discrete --quiet \
      --planners gnn-te,gnn-te-bt,dijkstra-h --model "$model" --max-waits "$waits" --json \
      > "$work/$env$suffix-w$waits.json"
  done
done
python3 - "$work" "$env" "$relaxed" <<'PY'
import json, sys
work, env, relaxed = sys.argv[1], sys.argv[2], sys.argv[3]
def pct(x):
    return "–" if x is None else f"{100 * x:.1f}%"
print("| env | set | waits in a row | planner | success | path time ratio | mean wall ms (own successes) |")
print("|---|---|---|---|---|---|---|")
for suffix, kind in (("", "random"), ("-hard", "hard")):
    for waits in ("1", relaxed):
        report = json.load(open(f"{work}/{env}{suffix}-w{waits}.json"))["planners"]
        for name, r in report.items():
            wall = "–" if r["wall_ms_own"] is None else f"{r['wall_ms_own']:.2f}"
            print(f"| {env} | {kind} | {waits} | {name} | {pct(r['success_rate'])} | "
                  f"{pct(r['path_time_ratio'])} | {wall} |")
PY
