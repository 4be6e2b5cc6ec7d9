//! The goal's basin at rest: the roadmap vertices from which the goal can be reached once the
//! obstacles rest, and what it says of the states before.
//!
//! From the step the world rests on (`T − 1`) nothing moves, so a search state `(v, t)` with
//! `t ≥ T − 1` can reach the goal exactly when `v` is joined to it by motions free in the world
//! at rest: when `v` is in the basin. A plan's first state at or after `T − 1` is therefore in
//! the basin (or the plan reached the goal, which is in it, before), so a state `(v, t)` before
//! rest has a way to the goal only if the robot can be at the basin, or at a vertex with an edge
//! into it, by `T − 1`: `t + d(v) ≤ T − 1`, `d` the roadmap's distance in steps to those vertices,
//! obstacles ignored. The basin is found by a backward search from the goal over the roadmap's
//! edges into the vertices already in it, one motion check at a time ([`GoalBasin::advance`]),
//! so that a search pays for it as it goes: where the basin is small (an obstacle resting around
//! the goal) it is complete long before the forward search would have closed every state it can
//! reach, and from then on the forward search drops every state that cannot reach it — a search
//! with no plan ends when the states that can are spent, instead of after exploring the whole
//! roadmap over time. The pruning is exact: a state dropped has no way to the goal.

use std::collections::VecDeque;

use dynaplan_core::{EdgeMetric, Roadmap};

/// The basin of the goal at rest, found a motion check at a time (module docs).
#[derive(Debug, Clone)]
pub(crate) struct GoalBasin {
    /// Whether each vertex is known to reach the goal at rest.
    inside: Vec<bool>,
    /// How many vertices are inside.
    len: usize,
    /// Vertices of the basin whose edges in are still to be tried.
    queue: VecDeque<u32>,
    /// The vertex whose edges in are being tried, and the next of them.
    current: Option<(u32, usize)>,
    /// The edges into each vertex (their sources), where the roadmap is not symmetric (made
    /// when the search first needs them).
    into: Option<Vec<Vec<u32>>>,
    /// Whether every edge into the basin has been tried: the basin is known.
    complete: bool,
    /// Once complete: the steps from each vertex to the basin or a vertex with an edge into it
    /// (obstacles ignored; `None`: none reachable).
    to_basin: Vec<Option<usize>>,
}

impl GoalBasin {
    /// The basin of `goal` on `roadmap` before any check: the goal alone, to be grown.
    pub(crate) fn new(roadmap: &Roadmap, goal: u32) -> GoalBasin {
        let mut inside = vec![false; roadmap.len()];
        inside[goal as usize] = true;
        GoalBasin {
            inside,
            len: 1,
            queue: VecDeque::from([goal]),
            current: None,
            into: None,
            complete: false,
            to_basin: Vec::new(),
        }
    }

    /// How many vertices are known to be inside (the goal included).
    pub(crate) fn len(&self) -> usize {
        self.len
    }

    /// Whether the basin is known: every vertex outside it is out of the goal's reach at rest.
    pub(crate) fn is_complete(&self) -> bool {
        self.complete
    }

    /// Whether the state `(v, t)` is known to have no way to the goal, the world resting from
    /// step `last` (module docs; `false` until the basin is complete).
    pub(crate) fn excludes(&self, v: u32, t: usize, last: usize) -> bool {
        self.complete
            && if t >= last {
                !self.inside[v as usize]
            } else {
                self.to_basin[v as usize].is_none_or(|d| t + d > last)
            }
    }

    /// Grows the basin by one motion check: the next untried edge `u → v` into a vertex `v`
    /// of the basin from a vertex `u` outside it, asked with `free(u, v)` (whether `u`'s pose
    /// and the motion to `v` are free at rest); `u` joins the basin where it is. Edges from
    /// vertices already inside are passed over without a check; the basin is complete when
    /// none is left.
    pub(crate) fn advance<E>(
        &mut self,
        roadmap: &Roadmap,
        mut free: impl FnMut(u32, u32) -> Result<bool, E>,
    ) -> Result<(), E> {
        while !self.complete {
            let (v, next) = match self.current {
                Some(c) => c,
                None => match self.queue.pop_front() {
                    Some(v) => (v, 0),
                    None => {
                        self.complete(roadmap);
                        return Ok(());
                    }
                },
            };
            let Some(u) = self.source(roadmap, v, next) else {
                self.current = None;
                continue;
            };
            self.current = Some((v, next + 1));
            if u == v || self.inside[u as usize] {
                continue;
            }
            if free(u, v)? {
                self.inside[u as usize] = true;
                self.len += 1;
                self.queue.push_back(u);
            }
            return Ok(());
        }
        Ok(())
    }

    /// Marks the basin known and measures the steps to it ([`GoalBasin::excludes`]).
    fn complete(&mut self, roadmap: &Roadmap) {
        self.complete = true;
        let inside: Vec<u32> = (0..roadmap.len() as u32)
            .filter(|&v| self.inside[v as usize])
            .collect();
        let mut near = Vec::new();
        for v in inside {
            near.push(v);
            let mut i = 0;
            while let Some(u) = self.source(roadmap, v, i) {
                near.push(u);
                i += 1;
            }
        }
        self.to_basin = roadmap
            .distances_to_any(&near, EdgeMetric::Steps)
            .into_iter()
            .map(|d| d.is_finite().then_some(d as usize))
            .collect();
    }

    /// The source of the `i`-th edge into `v`, if there is one.
    fn source(&mut self, roadmap: &Roadmap, v: u32, i: usize) -> Option<u32> {
        if roadmap.is_symmetric() {
            return roadmap.neighbors(v).get(i).map(|e| e.to);
        }
        let into = self.into.get_or_insert_with(|| {
            let mut into = vec![Vec::new(); roadmap.len()];
            for u in 0..roadmap.len() as u32 {
                for e in roadmap.neighbors(u) {
                    into[e.to as usize].push(u);
                }
            }
            into
        });
        into[v as usize].get(i).copied()
    }
}
