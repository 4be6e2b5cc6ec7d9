#!/usr/bin/env bash
# Issue #18: the speed/quality frontier of GNN-TE's Stage 1 encode on the held-out 2arms sets of
# docs/results.md (200 random, seed 1; 200 hard, seed 2; discrete time). Per choice of model,
# message-passing loops and focus (the part of the roadmap encoded): the encode's mean time over
# the random set (examples/encode_frontier.rs, fused engine, one thread) and GNN-TE's success,
# path time ratio and mean wall time per plan on both sets (`dynaplan eval`, one thread).
#
# Run: benches/encode_frontier.sh [SETS_DIR] [WORK_DIR]
#   ROWS (one choice per line, "MODEL LOOPS STRETCH [whole]", STRETCH "-" for the whole roadmap;
#   "whole" encodes the whole roadmap up front even where the network could encode each vertex
#   when first read) overrides the default grid over: the shipped network (late edge attention,
#   one loop) by the short recipe, fixtures/models/2arms-full (the shipped 2arms model of
#   2026-12-20, the one the frontier was measured with); the fast model the hybrid loads (no node messages: on demand and whole); the full
#   network shipped until 2026-12-20 (put in place by `mkdir -p target/models-full && for x in
#   json bpk; do git show 7da39a3:crates/dynaplan-robot/fixtures/models/2arms.$x >
#   target/models-full/2arms.$x; done`); target/models-late/2arms (SHIP=0
#   MODELS_WORK=target/models-late LOOPS="--loops 2 --max-loops 4" benches/train_models.sh
#   2arms: the shipped recipe, encoding with two loops by default); target/models-late24/2arms
#   (MODELS_WORK=target/models-late24 TRAIN_ARGS="--width 24", the rest as the shipped model's);
#   fixtures/models/2arms-fast (no node messages: FAST=1 benches/train_models.sh 2arms). Rows of
#   a missing model are skipped.
set -euo pipefail
sets=${1:-target/paper-tables}
work=${2:-target/encode-frontier}
mkdir -p "$work"
cargo build --release -p dynaplan-cli
cargo build --release --features gnn --example encode_frontier
bin=target/release/dynaplan
default_rows="fixtures/models/2arms-full 1 -
fixtures/models/2arms-full 1 1.5
fixtures/models/2arms-full 2 -
target/models-full/2arms 5 -
target/models-full/2arms 5 1.5
target/models-full/2arms 2 -
target/models-late/2arms 1 -
target/models-late/2arms 2 -
target/models-late24/2arms 1 -
fixtures/models/2arms-fast 0 - whole
fixtures/models/2arms-fast 0 -"
rows=${ROWS:-$default_rows}
for s in 2arms 2arms-hard; do
  [ -f "$sets/$s.dps" ] || { echo "missing $sets/$s.dps (benches/paper_tables.sh writes it)" >&2; exit 1; }
done
i=0
while read -r model loops stretch mode; do
  [ -n "$model" ] || continue
  [ -f "$model.json" ] || { echo "skipping $model: no $model.json" >&2; continue; }
  i=$((i + 1))
  focus=() stretch_arg=() whole=()
  if [ "$stretch" != - ]; then focus=(--focus "$stretch"); stretch_arg=("$stretch"); fi
  if [ "${mode:-}" = whole ]; then whole=(--whole-encode); fi
  WHOLE=$([ "${mode:-}" = whole ] && echo 1 || echo 0) \
    target/release/examples/encode_frontier "$sets/2arms.dps" "$model.json" "$loops" "${stretch_arg[@]}" \
    > "$work/row$i.encode.json"
  for s in 2arms 2arms-hard; do
    RAYON_NUM_THREADS=1 $bin eval --problems "$sets/$s.dps" --planners gnn-te --model "$model" \
      --loops "$loops" "${focus[@]}" "${whole[@]}" --quiet --json > "$work/row$i.$s.json"
  done
  echo "$model $loops $stretch" > "$work/row$i.choice"
done <<< "$rows"
python3 - "$work" "$i" <<'PY'
import json, sys
work, n = sys.argv[1], int(sys.argv[2])
print("| model | width, blocks | loops | focus | vertices, edges encoded | encode (mean) | success random | success hard | path time ratio random | GNN-TE wall random | GNN-TE wall hard |")
print("|---|---|---|---|---|---|---|---|---|---|---|")
for i in range(1, n + 1):
    model, loops, stretch = open(f"{work}/row{i}.choice").read().split()
    e = json.load(open(f"{work}/row{i}.encode.json"))
    r = json.load(open(f"{work}/row{i}.2arms.json"))["planners"]["gnn-te"]
    h = json.load(open(f"{work}/row{i}.2arms-hard.json"))["planners"]["gnn-te"]
    late = ", late edge attention" if e.get("late_edge_attention") else ""
    part = ("on demand" if e.get("on_demand") else "whole") if stretch == "-" else stretch
    print(f"| {model} | {e['width']}, {e['attention_blocks']}{late} | {loops} | {part} | "
          f"{e['vertices_mean']:.0f}, {e['edges_mean']:,.0f} | {e['encode_ms_mean']:.2f} ms | "
          f"{100 * r['success_rate']:.1f}% | {100 * h['success_rate']:.1f}% | {100 * r['path_time_ratio']:.1f}% | "
          f"{r['wall_ms']:.2f} ms | {h['wall_ms']:.2f} ms |")
PY
