//! The open list shared by the searches: smallest `f` first, then largest `g` (deeper states
//! first, as is usual for A* with many ties), then insertion order, so that runs are
//! deterministic.
//!
//! Costs are whole time steps and `f = g + h` with `h ≥ 0`, so the list is a bucket queue: one
//! bucket per `f`, and in it one first-in-first-out run per `h = f − g` (largest `g` first is
//! smallest `h` first). A push and a pop cost O(1) amortised where a binary heap of the
//! time-expanded searches' hundreds of thousands of entries costs a logarithm of cache misses;
//! with a consistent heuristic the searches pop `f` in non-decreasing order, and a smaller `f`
//! pushed later is still served first (the cursor moves back to it).

/// A run of node indices served first in, first out.
#[derive(Debug, Clone, Default)]
struct Fifo {
    items: Vec<usize>,
    head: usize,
}

impl Fifo {
    fn is_empty(&self) -> bool {
        self.head == self.items.len()
    }
}

/// The entries of one `f`, by `h`.
#[derive(Debug, Clone)]
struct Bucket {
    runs: Vec<Fifo>,
    /// No run below this `h` holds an entry.
    min_h: usize,
    len: usize,
}

impl Default for Bucket {
    fn default() -> Self {
        Bucket {
            runs: Vec::new(),
            min_h: usize::MAX,
            len: 0,
        }
    }
}

/// A priority queue of node indices keyed by `(f, g)`: smallest `f`, then largest `g`, then
/// first pushed.
#[derive(Debug, Clone, Default)]
pub(crate) struct OpenList {
    /// `f` of `buckets[0]`.
    lo: usize,
    /// No bucket below this index holds an entry.
    cursor: usize,
    buckets: Vec<Bucket>,
}

impl OpenList {
    /// Adds `node` reached at cost `g` with heuristic `h` (`f = g + h`).
    pub(crate) fn push(&mut self, g: usize, h: usize, node: usize) {
        let f = g.saturating_add(h);
        if self.buckets.is_empty() {
            self.lo = f;
            self.cursor = 0;
        } else if f < self.lo {
            let shift = self.lo - f;
            self.buckets
                .splice(0..0, std::iter::repeat_with(Bucket::default).take(shift));
            self.lo = f;
            self.cursor += shift;
        }
        let i = f - self.lo;
        if i >= self.buckets.len() {
            self.buckets.resize_with(i + 1, Bucket::default);
        }
        let b = &mut self.buckets[i];
        if h >= b.runs.len() {
            b.runs.resize_with(h + 1, Fifo::default);
        }
        b.runs[h].items.push(node);
        b.min_h = b.min_h.min(h);
        b.len += 1;
        self.cursor = self.cursor.min(i);
    }

    /// Removes and returns the first node in the order above.
    pub(crate) fn pop(&mut self) -> Option<usize> {
        while self.buckets.get(self.cursor)?.len == 0 {
            self.cursor += 1;
        }
        let b = &mut self.buckets[self.cursor];
        while b.runs[b.min_h].is_empty() {
            b.min_h += 1;
        }
        let run = &mut b.runs[b.min_h];
        let node = run.items[run.head];
        run.head += 1;
        if run.is_empty() {
            run.items.clear();
            run.head = 0;
        }
        b.len -= 1;
        if b.len == 0 {
            b.min_h = usize::MAX;
        }
        Some(node)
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

#[cfg(test)]
mod tests {
    use std::cmp::Reverse;
    use std::collections::BinaryHeap;

    use super::OpenList;

    /// A tiny deterministic generator (no dependency for one test).
    fn next(state: &mut u64) -> u64 {
        *state ^= *state << 13;
        *state ^= *state >> 7;
        *state ^= *state << 17;
        *state
    }

    #[test]
    fn pops_in_the_order_of_a_binary_heap_keyed_by_f_then_larger_g_then_first_pushed() {
        for seed in 1..=20u64 {
            let mut rng = seed * 0x9E37_79B9_7F4A_7C15;
            let mut open = OpenList::default();
            let mut heap = BinaryHeap::new();
            let (mut seq, mut base) = (0usize, 30usize);
            for _ in 0..2000 {
                if next(&mut rng).is_multiple_of(3) {
                    let want = heap.pop().map(|Reverse((_, _, _, node))| node);
                    assert_eq!(open.pop(), want, "seed {seed}");
                    // mostly monotone, as A* with a consistent heuristic, sometimes not
                    if !next(&mut rng).is_multiple_of(4) {
                        base += 1;
                    } else {
                        base = base.saturating_sub(5);
                    }
                } else {
                    let g = base + (next(&mut rng) % 8) as usize;
                    let h = (next(&mut rng) % 6) as usize;
                    seq += 1;
                    open.push(g, h, seq);
                    heap.push(Reverse((g + h, Reverse(g), seq, seq)));
                }
            }
            while let Some(Reverse((_, _, _, node))) = heap.pop() {
                assert_eq!(open.pop(), Some(node), "seed {seed}");
            }
            assert_eq!(open.pop(), None);
        }
    }
}
