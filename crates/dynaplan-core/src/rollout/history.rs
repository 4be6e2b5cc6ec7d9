//! The authors' backtracking (`explore_backtrack` in their `eval.py`), rule for rule: the
//! paper's "w. BT".
//!
//! One global *history* of untried edges `(vertex, candidate, step)` is kept. At a vertex the
//! remaining edges (self-loop included, none into a vertex already left) are ranked and tried
//! best first; when one is free, the next `push` candidates after it in rank order go onto the
//! history unchecked, so that its top is the last of them. At a dead end the top entry is popped
//! and **discarded**; then the history itself is tried entry by entry from the top, each as the
//! single edge it names, leaving at the step it names. The first free entry is taken and the top
//! `push` entries are popped and pushed back, which reverses their order; an empty history at a
//! dead end is a failure. What the reference's code does and a cleaner search would not:
//!
//! * a vertex is never ranked again, nor are its other edges tried again;
//! * an entry is tried even when it leads into a vertex already left;
//! * the previous vertex is the one the last step left (a wait included), never restored on a
//!   pop, and a candidate equal to it is skipped: the only bound on waits, which forbids a wait
//!   right after a wait (there is no wait counter);
//! * the plan is read back from the last predecessor recorded for each (vertex, step).
//!
//! Ours, outside the paper's goal test: an arrival at the goal that
//! [`GoalTest::HoldUntilRest`](crate::GoalTest::HoldUntilRest) refuses is a vertex like any
//! other, and edges back into the goal stay candidates after it is left.
//!
//! [`RolloutConfig::max_waits`] other than the paper's 1 is ours: after a wait the previous
//! vertex becomes the one waited at only once `max_waits` waits in a row have been taken (0: no
//! wait is ever taken); with 1 that is the reference's rule exactly.

use rustc_hash::FxHashMap;

use crate::plan::{Plan, PlanFailure, Waypoint};
use crate::planner::PlannerOutput;
use crate::problem::Problem;
use crate::roadmap::Edge;

use super::{EdgeRanker, RolloutConfig, begin, fail, ranked, try_edge};

/// One untried edge of the history: `edge` out of `from`, leaving at step `time`.
#[derive(Debug, Clone, Copy)]
struct Entry {
    from: u32,
    edge: Edge,
    time: usize,
}

impl Entry {
    fn at(&self) -> Waypoint {
        Waypoint {
            vertex: self.from,
            time: self.time,
        }
    }
}

/// The state the stepping rules read, none of it restored on a pop.
struct Rules {
    /// The vertex the last step left (a wait included, once `max_waits` waits in a row).
    prev: Option<u32>,
    /// Waits taken in a row by the last steps.
    waits: usize,
    max_waits: usize,
}

impl Rules {
    /// Whether `entry` is skipped without a check.
    fn skips(&self, entry: &Entry) -> bool {
        Some(entry.edge.to) == self.prev || (entry.edge.to == entry.from && self.max_waits == 0)
    }

    /// Records the step `entry` as taken.
    fn take(&mut self, entry: &Entry) {
        if entry.edge.to == entry.from {
            self.waits += 1;
            if self.waits >= self.max_waits {
                self.prev = Some(entry.from);
            }
        } else {
            self.waits = 0;
            self.prev = Some(entry.from);
        }
    }
}

/// Counts and limits of one rollout.
struct Spent {
    attempts: u64,
    clock: crate::TerminationClock,
    expanded: u64,
}

/// Pops entries off `stack` until one is free (`Ok(Some)`) or none is left (`Ok(None)`); `at`
/// follows the entries popped, as the reference's current vertex and step do.
fn first_free(
    problem: &Problem,
    stack: &mut Vec<Entry>,
    rules: &Rules,
    at: &mut Waypoint,
    spent: &mut Spent,
) -> Result<Option<Entry>, PlannerOutput> {
    while let Some(entry) = stack.pop() {
        *at = entry.at();
        if rules.skips(&entry) {
            continue;
        }
        if let Some(stop) = spent.clock.reached(spent.attempts, spent.expanded) {
            return Err(fail(stop, spent.expanded));
        }
        spent.attempts += 1;
        match try_edge(problem, *at, entry.edge) {
            Ok(true) => return Ok(Some(entry)),
            Ok(false) => {}
            Err(e) => return Err(fail(PlanFailure::Invalid(e.to_string()), spent.expanded)),
        }
    }
    Ok(None)
}

/// The path to `end` read back through the last predecessor recorded for each state.
fn read_back(parent: &FxHashMap<Waypoint, Waypoint>, start: Waypoint, end: Waypoint) -> Plan {
    let mut path = vec![end];
    let mut w = end;
    while w != start {
        // every state but the start was reached by a recorded step, from an earlier step
        w = parent[&w];
        path.push(w);
    }
    path.reverse();
    Plan::new(path)
}

/// The reference's backtracking, `push` entries after each edge taken (the paper's top-5:
/// `push = 4`).
pub(super) fn history_rollout(
    problem: &Problem,
    ranker: &mut dyn EdgeRanker,
    push: usize,
    config: RolloutConfig,
    goal: crate::GoalWindow,
) -> PlannerOutput {
    let start = match begin(problem) {
        Ok((start, _)) => start,
        Err(out) => return out,
    };
    let mut spent = Spent {
        attempts: 0,
        clock: config.until.start(),
        expanded: 0,
    };
    if start.vertex == problem.goal() && goal.accepts(start.time) {
        return PlannerOutput {
            result: Ok(Plan::new(vec![start])),
            expanded_states: 0,
        };
    }
    let roadmap = problem.roadmap();
    // vertices left by a move: no edge into them is a candidate again
    let mut left = vec![false; roadmap.len()];
    let mut parent: FxHashMap<Waypoint, Waypoint> = FxHashMap::default();
    let mut history: Vec<Entry> = Vec::new();
    let mut rules = Rules {
        prev: None,
        waits: 0,
        max_waits: config.max_waits,
    };
    let mut at = start;
    // after a dead end the history is tried instead of `at`'s ranked edges
    let mut backtracking = false;
    loop {
        let mut ranked_here = Vec::new();
        let found = if backtracking {
            first_free(problem, &mut history, &rules, &mut at, &mut spent)
        } else {
            let remaining: Vec<Edge> = roadmap
                .neighbors(at.vertex)
                .iter()
                .copied()
                .filter(|e| !left[e.to as usize] || e.to == problem.goal())
                .collect();
            spent.expanded += 1;
            // best last, so that popping tries the best first
            ranked_here = ranked(problem, ranker, at, remaining)
                .into_iter()
                .rev()
                .map(|edge| Entry {
                    from: at.vertex,
                    edge,
                    time: at.time,
                })
                .collect();
            first_free(problem, &mut ranked_here, &rules, &mut at, &mut spent)
        };
        let entry = match found {
            Err(out) => return out,
            Ok(Some(entry)) => entry,
            Ok(None) => {
                // a dead end: the top entry is popped and never tried
                match history.pop() {
                    Some(discarded) => {
                        at = discarded.at();
                        backtracking = true;
                        continue;
                    }
                    None => {
                        return fail(
                            PlanFailure::DeadEnd {
                                vertex: at.vertex,
                                time: at.time,
                            },
                            spent.expanded,
                        );
                    }
                }
            }
        };
        // the next `push` untried entries of the stack just tried go onto the history (from
        // the history itself: its top `push` entries, reversed)
        let source = if backtracking {
            &mut history
        } else {
            &mut ranked_here
        };
        let kept: Vec<Entry> = (0..push).map_while(|_| source.pop()).collect();
        history.extend(kept);
        backtracking = false;
        rules.take(&entry);
        if entry.edge.to != entry.from {
            left[entry.from as usize] = true;
        }
        let next = Waypoint {
            vertex: entry.edge.to,
            time: entry.time + entry.edge.steps as usize,
        };
        parent.insert(next, entry.at());
        at = next;
        if next.vertex == problem.goal() && goal.accepts(next.time) {
            return PlannerOutput {
                result: Ok(read_back(&parent, start, next)),
                expanded_states: spent.expanded,
            };
        }
    }
}
