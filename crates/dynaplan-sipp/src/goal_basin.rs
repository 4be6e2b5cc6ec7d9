//! The goal's basin at rest: the roadmap vertices from which the goal can be reached once the
//! obstacles rest, their steps to it, and what that says of the states before.
//!
//! From the step the world rests on (`T − 1`) nothing moves, so a search state `(v, t)` with
//! `t ≥ T − 1` can reach the goal exactly when `v` is joined to it by motions free in the world
//! at rest: when `v` is in the basin. A plan's first state at or after `T − 1` is therefore in
//! the basin (or the plan reached the goal, which is in it, before), so a state `(v, t)` before
//! rest has a way to the goal only if the robot can be at the basin, or at a vertex with an edge
//! into it, by `T − 1`: `t + d(v) ≤ T − 1`, `d` the roadmap's distance in steps to those vertices,
//! obstacles ignored.
//!
//! The basin is found by a backward search from the goal over the roadmap's edges into the
//! vertices already in it, one motion check at a time ([`GoalBasin::advance`]), so that a
//! search pays for it as it goes. The search is Dijkstra's, lazily checked: the edges into the
//! basin wait in order of the steps they would give their source, and an edge is checked when
//! its turn comes, so each vertex joins with its exact steps to the goal at rest, and every
//! vertex not yet in the basin is at least as far as the next edge waiting
//! ([`GoalBasin::steps_at_rest`]). That is a lower bound on the cost of any state at rest
//! sharper than the roadmap's distance where an obstacle resting between the robot and the goal
//! makes the way round long, and exact once the vertex is in.
//!
//! Where the basin is small (an obstacle resting around the goal) it is complete long before the
//! forward search would have closed every state it can reach, and from then on the forward
//! search drops every state that cannot reach it — a search with no plan ends when the states
//! that can are spent, instead of after exploring the whole roadmap over time. The pruning is
//! exact: a state dropped has no way to the goal.

use std::collections::VecDeque;

use dynaplan_core::{EdgeMetric, Roadmap};

/// The basin of the goal at rest, found a motion check at a time (module docs).
#[derive(Debug, Clone)]
pub(crate) struct GoalBasin {
    /// Each vertex's steps to the goal at rest, once it is in the basin.
    steps: Vec<Option<u32>>,
    /// The vertex each vertex of the basin goes on to, by the edge checked free (the goal: itself).
    next: Vec<u32>,
    /// How many vertices are inside.
    len: usize,
    /// The edges `u → v` into the basin still to be tried, by the steps they would give `u`
    /// (index: steps − `radius`), first in first out within one.
    waiting: VecDeque<VecDeque<(u32, u32)>>,
    /// The steps of `waiting[0]`: no vertex outside the basin is nearer the goal at rest.
    radius: usize,
    /// The edges into each vertex (their sources and steps), where the roadmap is not symmetric
    /// (made when the search first needs them).
    into: Option<Vec<Vec<(u32, u32)>>>,
    /// Whether every edge into the basin has been tried: the basin is known.
    complete: bool,
    /// Once complete: the steps from each vertex to the basin or a vertex with an edge into it
    /// (obstacles ignored; `None`: none reachable).
    to_basin: Vec<Option<usize>>,
}

impl GoalBasin {
    /// The basin of `goal` on `roadmap` before any check: the goal alone, to be grown.
    pub(crate) fn new(roadmap: &Roadmap, goal: u32) -> GoalBasin {
        let mut basin = GoalBasin {
            steps: vec![None; roadmap.len()],
            next: vec![u32::MAX; roadmap.len()],
            len: 0,
            waiting: VecDeque::new(),
            radius: 0,
            into: None,
            complete: false,
            to_basin: Vec::new(),
        };
        basin.join(roadmap, goal, goal, 0);
        basin
    }

    /// How many vertices are known to be inside (the goal included).
    pub(crate) fn len(&self) -> usize {
        self.len
    }

    /// Whether the basin is known: every vertex outside it is out of the goal's reach at rest.
    pub(crate) fn is_complete(&self) -> bool {
        self.complete
    }

    /// A lower bound on the steps from `v` to the goal in the world at rest: exact once `v` is
    /// in the basin, else the steps of the next edge waiting (module docs).
    pub(crate) fn steps_at_rest(&self, v: u32) -> usize {
        match self.steps[v as usize] {
            Some(d) => d as usize,
            None => self.radius,
        }
    }

    /// Whether the motion `u → v` is one the basin found free at rest (the way `u` joined it).
    pub(crate) fn joined_by(&self, u: u32, v: u32) -> bool {
        u != v && self.next[u as usize] == v
    }

    /// Whether the state `(v, t)` is known to have no way to the goal, the world resting from
    /// step `last` (module docs; `false` until the basin is complete).
    pub(crate) fn excludes(&self, v: u32, t: usize, last: usize) -> bool {
        self.complete
            && if t >= last {
                self.steps[v as usize].is_none()
            } else {
                self.to_basin[v as usize].is_none_or(|d| t + d > last)
            }
    }

    /// Grows the basin by one motion check: the next edge waiting `u → v` into a vertex `v` of
    /// the basin from a vertex `u` outside it, asked with `free(u, v)` (whether `u`'s pose and
    /// the motion to `v` are free at rest); `u` joins the basin where it is. Edges from
    /// vertices already inside are passed over without a check; the basin is complete when
    /// none is left.
    pub(crate) fn advance<E>(
        &mut self,
        roadmap: &Roadmap,
        mut free: impl FnMut(u32, u32) -> Result<bool, E>,
    ) -> Result<(), E> {
        while !self.complete {
            let Some((u, v)) = self.pop() else {
                self.complete(roadmap);
                return Ok(());
            };
            if self.steps[u as usize].is_some() {
                continue;
            }
            if free(u, v)? {
                let d = self.radius;
                self.join(roadmap, u, v, d);
            }
            return Ok(());
        }
        Ok(())
    }

    /// The next edge waiting, `radius` moved to its steps; `None` where none is left.
    fn pop(&mut self) -> Option<(u32, u32)> {
        loop {
            let first = self.waiting.front_mut()?;
            if let Some(edge) = first.pop_front() {
                return Some(edge);
            }
            self.waiting.pop_front();
            self.radius += 1;
        }
    }

    /// Puts `u` in the basin `d` steps from the goal, going on to `v`, and queues the edges into
    /// it from outside.
    fn join(&mut self, roadmap: &Roadmap, u: u32, v: u32, d: usize) {
        self.steps[u as usize] = Some(d as u32);
        self.next[u as usize] = v;
        self.len += 1;
        let mut i = 0;
        while let Some((w, s)) = self.source(roadmap, u, i) {
            i += 1;
            if w == u || self.steps[w as usize].is_some() {
                continue;
            }
            // d ≥ radius: u joins at the radius (or is the goal, at 0)
            let slot = d + s as usize - self.radius;
            if slot >= self.waiting.len() {
                self.waiting.resize_with(slot + 1, VecDeque::new);
            }
            self.waiting[slot].push_back((w, u));
        }
    }

    /// Marks the basin known and measures the steps to it ([`GoalBasin::excludes`]).
    fn complete(&mut self, roadmap: &Roadmap) {
        self.complete = true;
        let inside: Vec<u32> = (0..roadmap.len() as u32)
            .filter(|&v| self.steps[v as usize].is_some())
            .collect();
        let mut near = Vec::new();
        for v in inside {
            near.push(v);
            let mut i = 0;
            while let Some((u, _)) = self.source(roadmap, v, i) {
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

    /// The source and steps of the `i`-th edge into `v`, if there is one.
    fn source(&mut self, roadmap: &Roadmap, v: u32, i: usize) -> Option<(u32, u32)> {
        if roadmap.is_symmetric() {
            return roadmap.neighbors(v).get(i).map(|e| (e.to, e.steps));
        }
        let into = self.into.get_or_insert_with(|| {
            let mut into = vec![Vec::new(); roadmap.len()];
            for u in 0..roadmap.len() as u32 {
                for e in roadmap.neighbors(u) {
                    into[e.to as usize].push((u, e.steps));
                }
            }
            into
        });
        into[v as usize].get(i).copied()
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    /// Each vertex's steps to the goal over the motions free at rest (`None`: none), by a plain
    /// Dijkstra that checks every edge it looks at, asked as the basin asks (`free`).
    fn reference(
        roadmap: &Roadmap,
        goal: u32,
        free: &dyn Fn(u32, u32) -> bool,
    ) -> Vec<Option<u32>> {
        let mut steps = vec![None; roadmap.len()];
        let mut heap = std::collections::BinaryHeap::new();
        heap.push(std::cmp::Reverse((0u32, goal)));
        while let Some(std::cmp::Reverse((d, v))) = heap.pop() {
            if steps[v as usize].is_some() {
                continue;
            }
            steps[v as usize] = Some(d);
            for u in 0..roadmap.len() as u32 {
                for e in roadmap.neighbors(u) {
                    if e.to == v && u != v && steps[u as usize].is_none() && free(u, v) {
                        heap.push(std::cmp::Reverse((d + e.steps, u)));
                    }
                }
            }
        }
        steps
    }

    #[test]
    fn the_basin_knows_each_vertex_s_steps_to_the_goal_at_rest_and_bounds_the_others() {
        let generator =
            dynaplan_testkit::generator_in("2arms", 120, 8, dynaplan_core::TimeModel::Continuous);
        let mut bounded = 0;
        for seed in 0..6 {
            let problem = dynaplan_testkit::any_problem(&generator, seed).problem;
            let (roadmap, checker) = (problem.roadmap(), problem.checker());
            let rest = problem.horizon() - 1;
            let free = |u: u32, v: u32| {
                checker.is_free(roadmap.vertex(u), rest).unwrap()
                    && checker
                        .check_motion_interior(roadmap.vertex(v), roadmap.vertex(u), rest)
                        .unwrap()
                        .is_free()
            };
            let want = reference(roadmap, problem.goal(), &free);
            let mut basin = GoalBasin::new(roadmap, problem.goal());
            while !basin.is_complete() {
                basin
                    .advance(roadmap, |u, v| Ok::<bool, ()>(free(u, v)))
                    .unwrap();
                // every vertex not yet in is at least as far as the bound says
                for v in 0..roadmap.len() as u32 {
                    let bound = basin.steps_at_rest(v);
                    if let Some(d) = want[v as usize] {
                        assert!(bound <= d as usize, "seed {seed} vertex {v}");
                    }
                    bounded += usize::from(basin.steps[v as usize].is_none() && bound > 0);
                }
            }
            assert_eq!(basin.steps, want, "seed {seed}");
            assert_eq!(basin.len(), want.iter().flatten().count(), "seed {seed}");
            for u in 0..roadmap.len() as u32 {
                if let Some(d) = basin.steps[u as usize]
                    && u != problem.goal()
                {
                    let v = basin.next[u as usize];
                    assert!(
                        basin.joined_by(u, v) && free(u, v),
                        "seed {seed} vertex {u}"
                    );
                    assert_eq!(basin.steps[v as usize].map(|e| e < d), Some(true));
                }
            }
        }
        assert!(
            bounded > 0,
            "no vertex outside the basin was ever bounded above 0"
        );
    }
}
