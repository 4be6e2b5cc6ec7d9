//! The open list shared by the searches: smallest `f` first, then largest `g` (deeper states
//! first, as is usual for A* with many ties), then insertion order, so that runs are
//! deterministic.

use std::cmp::Ordering;
use std::collections::BinaryHeap;

#[derive(Debug, PartialEq, Eq)]
struct Entry {
    f: usize,
    g: usize,
    seq: u64,
    node: usize,
}

impl Ord for Entry {
    fn cmp(&self, o: &Self) -> Ordering {
        o.f.cmp(&self.f)
            .then(self.g.cmp(&o.g))
            .then(o.seq.cmp(&self.seq))
    }
}

impl PartialOrd for Entry {
    fn partial_cmp(&self, o: &Self) -> Option<Ordering> {
        Some(self.cmp(o))
    }
}

/// A priority queue of node indices keyed by `(f, g)`.
#[derive(Debug, Default)]
pub(crate) struct OpenList {
    heap: BinaryHeap<Entry>,
    seq: u64,
}

impl OpenList {
    pub(crate) fn push(&mut self, f: usize, g: usize, node: usize) {
        self.seq += 1;
        self.heap.push(Entry {
            f,
            g,
            seq: self.seq,
            node,
        });
    }

    pub(crate) fn pop(&mut self) -> Option<usize> {
        self.heap.pop().map(|e| e.node)
    }
}

/// Static graph distance to the goal in steps, as an integer heuristic (`None`: unreachable).
pub(crate) fn step_heuristic(roadmap: &dynaplan_core::Roadmap, goal: u32) -> Vec<Option<usize>> {
    roadmap
        .distances_to(goal, dynaplan_core::EdgeMetric::Steps)
        .into_iter()
        .map(|d| d.is_finite().then_some(d as usize))
        .collect()
}

/// What a search returns: a plan or a failure with the states it expanded, or an error of the
/// world (a configuration it rejects).
pub(crate) type SearchResult = Result<
    (Result<dynaplan_core::Plan, dynaplan_core::PlanFailure>, u64),
    dynaplan_core::RobotError,
>;

/// A search's result as a planner's output (a world error becomes `PlanFailure::Invalid`).
pub(crate) fn into_output(result: SearchResult) -> dynaplan_core::PlannerOutput {
    match result {
        Ok((result, expanded_states)) => dynaplan_core::PlannerOutput {
            result,
            expanded_states,
        },
        Err(e) => dynaplan_core::PlannerOutput {
            result: Err(dynaplan_core::PlanFailure::Invalid(e.to_string())),
            expanded_states: 0,
        },
    }
}
