#!/usr/bin/env bash
# Issue #17's training experiments: GNN-TE and GNN-TE w. BT of several models of one
# environment on the held-out sets of docs/results.md (200 random problems, seed 1; 200 hard,
# seed 2; 1000 samples, k = 50; discrete time; the sets benches/paper_tables.sh draws, drawn
# here if absent), one thread, side by side.
#
# Run: benches/compare_models.sh ENV MODEL [MODEL ...]
#   e.g. benches/compare_models.sh 2arms fixtures/models/2arms target/models-2arms-long/2arms
# (prints a markdown table; writes TABLES/ENV-compare.md, TABLES=target/paper-tables)
set -euo pipefail
env=$1; shift
[ $# -gt 0 ] || { echo "usage: benches/compare_models.sh ENV MODEL [MODEL ...]" >&2; exit 2; }
tables=${TABLES:-target/paper-tables}
mkdir -p "$tables"
cargo build --release -p dynaplan-cli
bin=target/release/dynaplan
for kind in random hard; do
  if [ $kind = random ]; then seed=1; flag=(); suffix=""; else seed=2; flag=(--hard); suffix="-hard"; fi
  $bin generate --env "$env" --count 200 --seed $seed "${flag[@]}" --time-model discrete \
    --quiet --out "$tables/$env$suffix.dps"
done
rows=()
for model in "$@"; do
  for kind in random hard; do
    suffix=$([ $kind = random ] && echo "" || echo "-hard")
    out=$(mktemp)
    RAYON_NUM_THREADS=1 $bin eval --problems "$tables/$env$suffix.dps" --time-model discrete \
      --quiet --planners gnn-te,gnn-te-bt --model "$model" --json > "$out"
    rows+=("$(python3 - "$out" "$model" "$kind" <<'PY'
import json, sys
r = json.load(open(sys.argv[1]))["planners"]
g, b = r["gnn-te"], r["gnn-te-bt"]
pct = lambda x: "–" if x is None else f"{100 * x:.1f}%"
num = lambda x: "–" if x is None else f"{x:.1f}"
print(f"| {sys.argv[2]} | {sys.argv[3]} | {pct(g['success_rate'])} | {pct(g['path_time_ratio'])} | "
      f"{num(g.get('paper_checks'))} | {pct(b['success_rate'])} |")
PY
)")
    rm -f "$out"
  done
done
{
  echo "| model | set | GNN-TE success | path time ratio | paper's unit (GNN-TE, problems both planners solved) | GNN-TE w. BT success |"
  echo "|---|---|---|---|---|---|"
  printf '%s\n' "${rows[@]}"
} | tee "$tables/$env-compare.md"
