#!/usr/bin/env bash
# Issue 35: space-time shortcuts against the roadmap's optimum. Freshly drawn held-out sets
# (random and hard, 2arms and kuka7, seed 2035: no training or test set uses it), planned in
# continuous time by SIPP, sipp+shortcut, the hybrid and hybrid+shortcut, one thread; each plan
# is judged by the validator and by the independent sampled check between the steps
# (--substeps 20). Prints, per set and planner, the mean arrival over SIPP's optimum
# (path_time_ratio), the invalid and the between-steps colliding plans, the mean wall time and
# what the shortcut adds to its planner's.
#
# Run: benches/shortcuts.sh [RANDOM_COUNT [HARD_COUNT [WORK_DIR]]]   (defaults 200, 50)
set -euo pipefail
count=${1:-200} hard=${2:-50} work=${3:-target/shortcuts}
bin=target/release/dynaplan
cargo build --release -p dynaplan-cli --quiet
mkdir -p "$work"
for env in 2arms kuka7; do
  "$bin" generate --env "$env" --count "$count" --seed 2035 --out "$work/$env.dps" --quiet --force
  "$bin" generate --env "$env" --count "$hard" --seed 2035 --hard --out "$work/$env-hard.dps" --quiet --force
done
for set in 2arms 2arms-hard kuka7 kuka7-hard; do
  RAYON_NUM_THREADS=1 "$bin" eval --problems "$work/$set.dps" \
    --planners sipp,sipp+shortcut,hybrid,hybrid+shortcut --time-model continuous \
    --substeps 20 --json --quiet 2>/dev/null |
    python3 -c "
import json, sys
d = json.load(sys.stdin)['planners']
for name, p in d.items():
    base = d.get(name.removesuffix('+shortcut'))
    added = p['wall_ms'] - base['wall_ms'] if name.endswith('+shortcut') else None
    print(f\"$set {name}: arrival/optimum {p['path_time_ratio']:.4f}, success {p['success_rate']:.3f}, \"
          f\"invalid {p['invalid_plans']}, collide between {p['collide_between']}, \"
          f\"wall_ms mean {p['wall_ms']:.2f} median {p['wall_ms_median']:.2f}\"
          + (f', shortcut adds {added:.2f} ms' if added is not None else ''))"
done
