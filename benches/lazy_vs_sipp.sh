#!/usr/bin/env bash
# Issue #18: lazy SIPP against SIPP on the held-out sets of docs/results.md (2arms and kuka7,
# random and hard), in the paper's discrete time model and in the continuous one, one thread,
# one run. Prints per set: mean and median wall time of each, mean collision checks, lazy SIPP's
# mean expanded states, and how many arrival times differ (must be none: both are optimal).
#
# Run: benches/lazy_vs_sipp.sh [SETS_DIR] [WORK_DIR]
#   SETS_DIR holds ENV.dps and ENV-hard.dps as benches/paper_tables.sh writes them
#   (default target/paper-tables; missing sets are generated there as that script would).
set -euo pipefail
sets=${1:-target/paper-tables}
work=${2:-target/lazy-vs-sipp}
mkdir -p "$sets" "$work"
cargo build --release -p dynaplan-cli
bin=${DYNAPLAN_BIN:-target/release/dynaplan}
for env in ${ENVS:-2arms kuka7}; do
  [ -f "$sets/$env.dps" ] || $bin generate --env $env --count 200 --seed 1 --time-model discrete \
    --quiet --out "$sets/$env.dps"
  [ -f "$sets/$env-hard.dps" ] || $bin generate --env $env --count 200 --seed 2 --hard \
    --time-model discrete --quiet --out "$sets/$env-hard.dps"
  for s in $env $env-hard; do
    for tm in discrete continuous; do
      RAYON_NUM_THREADS=1 $bin eval --problems "$sets/$s.dps" --time-model $tm --quiet \
        --planners sipp,lazy-sipp --runs "$work/$s.$tm.runs.json" --json > "$work/$s.$tm.json"
    done
  done
done
python3 - "$work" ${ENVS:-2arms kuka7} <<'PY'
import json, statistics, sys
work, envs = sys.argv[1], sys.argv[2:]
print("| set | time model | SIPP mean | SIPP median | lazy SIPP mean | lazy SIPP median | lazy / SIPP (mean) | checks SIPP | checks lazy | lazy SIPP's states | arrivals differing |")
print("|---|---|---|---|---|---|---|---|---|---|---|")
for env in envs:
    for s in (env, env + "-hard"):
        for tm in ("discrete", "continuous"):
            r = json.load(open(f"{work}/{s}.{tm}.runs.json"))
            i, j = r["planners"].index("sipp"), r["planners"].index("lazy-sipp")
            a, b = r["runs"][i], r["runs"][j]
            wall = lambda runs: [x["stats"]["wall_ms"] for x in runs]
            checks = lambda runs: statistics.mean(x["stats"]["collision_checks"] for x in runs)
            differ = sum(1 for x, y in zip(a, b) if (x["success"], x.get("duration")) != (y["success"], y.get("duration")))
            ma, mb = statistics.mean(wall(a)), statistics.mean(wall(b))
            print(f"| {'hard ' if s.endswith('hard') else ''}{env} | {tm} | {ma:.2f} ms | {statistics.median(wall(a)):.2f} ms | "
                  f"{mb:.2f} ms | {statistics.median(wall(b)):.2f} ms | {mb / ma:.2f} | {checks(a):,.0f} | {checks(b):,.0f} | "
                  f"{statistics.mean(x['stats']['expanded_states'] for x in b):,.0f} | {differ} of {len(a)} |")
PY
