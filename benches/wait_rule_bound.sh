#!/usr/bin/env bash
# Issue #17: the most any planner can solve under the paper's wait rule (at most one wait in a
# row) on the held-out sets of docs/results.md, beside GNN-TE's success there and the paper's.
# `brute-force-waits` (dynaplan_sipp::WaitLimitedBruteForce) searches every (vertex, step,
# waits in a row) exhaustively, revisits allowed, so what it cannot solve no planner under the
# rule can on that roadmap (the learned planners' dead-end retry grows the roadmap, the one way
# past it).
#
# Run: benches/wait_rule_bound.sh [SETS_DIR] [WORK_DIR]   (after benches/paper_tables.sh)
#   ENVS="kuka7 kuka4" limits the environments; MAX_WAITS=N bounds another rule.
set -euo pipefail
sets=${1:-target/paper-tables}
work=${2:-target/wait-rule-bound}
waits=${MAX_WAITS:-1}
mkdir -p "$work"
cargo build --release -p dynaplan-cli
bin=target/release/dynaplan
envs=${ENVS:-2arms 3arms kuka4 kuka5 kuka7 kuka3arms}
for env in $envs; do
  for s in $env $env-hard; do
    [ -f "$sets/$s.dps" ] || { echo "missing $sets/$s.dps (benches/paper_tables.sh writes it)" >&2; exit 1; }
    RAYON_NUM_THREADS=1 $bin eval --problems "$sets/$s.dps" --time-model discrete --quiet \
      --planners brute-force-waits --max-waits "$waits" --json > "$work/$s.json"
  done
done
python3 - "$sets" "$work" "$waits" $envs <<'PY'
import importlib.util, json, os, sys
sets, work, waits, envs = sys.argv[1], sys.argv[2], sys.argv[3], sys.argv[4:]
spec = importlib.util.spec_from_file_location("results_table", "benches/results_table.py")
table = importlib.util.module_from_spec(spec)
spec.loader.exec_module(table)
print(f"| env | set | most solvable with at most {waits} wait(s) in a row | GNN-TE (ours, docs/results.md) | GNN-TE w. BT (ours) | GNN-TE (paper) |")
print("|---|---|---|---|---|---|")
for env in envs:
    for suffix, name in (("", "random"), ("-hard", "hard")):
        bound = json.load(open(f"{work}/{env}{suffix}.json"))["planners"]["brute-force-waits"]
        ours = {}
        path = f"{sets}/{env}{suffix}.json"
        if os.path.exists(path):
            ours = json.load(open(path))["planners"]
        cell = lambda p: f"{100 * ours[p]['success_rate']:.1f}%" if p in ours else "–"
        paper = table.PAPER_SUCCESS[("gnn-te", suffix)][env]
        print(f"| {env} | {name} | {100 * bound['success_rate']:.1f}% | {cell('gnn-te')} | {cell('gnn-te-bt')} | {paper}% |")
PY
