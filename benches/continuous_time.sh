#!/usr/bin/env bash
# Measures the continuous time model on the paper-table sets (docs/continuous-time.md).
#
#   benches/continuous_time.sh [SETS_DIR] [OUT_DIR]
#
# SETS_DIR holds the problem sets benches/paper_tables.sh draws (default target/paper-tables:
# 2arms, 2arms-hard, kuka7, kuka7-hard; drawn in the paper's discrete model, so every problem
# is one SIPP solves there). Each set is evaluated twice on one thread, in the discrete and in
# the continuous model, with SIPP, lazy SIPP, GNN-TE and the hybrid, every valid plan checked
# by the independent sampled check at 100 instants per step (the tables' "between" column).
# Writes OUT_DIR/SET.MODEL.json (default target/continuous-time) and prints the tables;
# SETS="2arms kuka7" limits the sets.
set -euo pipefail
sets=${1:-target/paper-tables}
out=${2:-target/continuous-time}
mkdir -p "$out"
cargo build --release -p dynaplan-cli
bin=${DYNAPLAN_BIN:-target/release/dynaplan}
for set in ${SETS:-2arms 2arms-hard kuka7 kuka7-hard}; do
  file="$sets/$set.dps"
  [ -f "$file" ] || { echo "no $file: run benches/paper_tables.sh first" >&2; exit 1; }
  for model in discrete continuous; do
    args=(eval --problems "$file" --planners sipp,lazy-sipp,gnn-te,hybrid --substeps 100
      --time-model "$model" --quiet)
    RAYON_NUM_THREADS=1 $bin "${args[@]}" --json > "$out/$set.$model.json"
    echo "== $set, $model time model"
    python3 - "$out/$set.$model.json" <<'EOF'
import json, sys
r = json.load(open(sys.argv[1]))
print(f"{r['problems']} problems")
print("| planner | success | path time ratio | collide between | interval checks | distance queries | wall ms |")
print("|---|---|---|---|---|---|---|")
for name, s in r["planners"].items():
    f = lambda v, d=1: "–" if v is None else f"{v:.{d}f}"
    print(f"| {name} | {100 * s['success_rate']:.1f}% | {f(s['path_time_ratio'] and 100 * s['path_time_ratio'])}% "
          f"| {s['collide_between']} | {f(s['interval_checks'], 0)} | {f(s['distance_queries'], 0)} | {f(s['wall_ms'], 2)} |")
EOF
  done
done
