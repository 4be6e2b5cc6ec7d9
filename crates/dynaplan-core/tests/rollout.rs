//! The rollout's stepping rules and its two backtracking schemes on hand-made roadmaps, with a
//! scripted checker: motions are blocked by (from vertex, to vertex, start step).

use std::collections::BTreeSet;
use std::sync::{Arc, Mutex};

use dynaplan_core::{
    Backtracking, CheckCounts, CollisionChecker, Edge, EdgeRanker, MotionCheck, PlanFailure,
    Problem, Roadmap, RobotError, RolloutConfig, TimeModel, Waypoint, rollout,
};

/// Vertex `i` sits at configuration `[i]`; a motion `a → b` starting at `t` collides when
/// `(a, b, Some(t))` or `(a, b, None)` is blocked (a wait is `a → a`).
#[derive(Debug, Default)]
struct Scripted {
    blocked: BTreeSet<(u32, u32, Option<usize>)>,
    attempts: Mutex<Vec<(u32, u32, usize)>>,
}

impl Scripted {
    fn blocks(&self, a: u32, b: u32, t: usize) -> bool {
        self.attempts.lock().unwrap().push((a, b, t));
        self.blocked.contains(&(a, b, Some(t))) || self.blocked.contains(&(a, b, None))
    }
}

fn vertex(q: &[f64]) -> u32 {
    q[0].round() as u32
}

impl CollisionChecker for Scripted {
    fn dof(&self) -> usize {
        1
    }
    fn horizon(&self) -> usize {
        100
    }
    fn speed(&self) -> f64 {
        100.0 // every edge is one step
    }
    fn validate(&self, _q: &[f64]) -> Result<(), RobotError> {
        Ok(())
    }
    fn is_free(&self, _q: &[f64], _t: usize) -> Result<bool, RobotError> {
        Ok(true)
    }
    fn check_motion(&self, from: &[f64], to: &[f64], t0: usize) -> Result<MotionCheck, RobotError> {
        let collides = self.blocks(vertex(from), vertex(to), t0);
        Ok(MotionCheck {
            steps: 1,
            collision: collides.then_some(1),
            in_interval: false,
        })
    }
    fn check_motion_interior(
        &self,
        from: &[f64],
        to: &[f64],
        t0: usize,
    ) -> Result<MotionCheck, RobotError> {
        self.check_motion(from, to, t0)
    }
    fn check_wait(&self, q: &[f64], from_t: usize, to_t: usize) -> Result<MotionCheck, RobotError> {
        // the rollout checks a one-step wait starting at `from_t - 1`
        let collides = self.blocks(vertex(q), vertex(q), from_t - 1);
        Ok(MotionCheck {
            steps: to_t - from_t,
            collision: collides.then_some(0),
            in_interval: false,
        })
    }
    fn is_free_between(&self, _: &[f64], _: &[f64], _: usize) -> Result<bool, RobotError> {
        Ok(true)
    }
    fn time_model(&self) -> TimeModel {
        TimeModel::Discrete
    }
    fn counts(&self) -> CheckCounts {
        CheckCounts::default()
    }
    fn fork(&self) -> Arc<dyn CollisionChecker> {
        unreachable!("not forked in these tests")
    }
}

/// Ranks by a fixed preference: vertices earlier in the list first, waits last.
struct Preference(Vec<u32>);

impl EdgeRanker for Preference {
    fn rank(&mut self, _p: &Problem, at: Waypoint, edges: &[Edge]) -> Vec<usize> {
        let mut idx: Vec<usize> = (0..edges.len()).collect();
        idx.sort_by_key(|&i| {
            if edges[i].to == at.vertex {
                98
            } else {
                self.0.iter().position(|&v| v == edges[i].to).unwrap_or(99)
            }
        });
        idx
    }
}

/// Every wait blocked, plus `extra`.
fn no_waits(n: u32, extra: &[(u32, u32, Option<usize>)]) -> Arc<Scripted> {
    let mut blocked: BTreeSet<_> = (0..n).map(|v| (v, v, None)).collect();
    blocked.extend(extra.iter().copied());
    Arc::new(Scripted {
        blocked,
        ..Scripted::default()
    })
}

/// A roadmap over vertices `0..n` (start 0, goal 1) with the given undirected edges and every
/// self-loop.
fn problem(n: u32, edges: &[(u32, u32)], checker: Arc<Scripted>) -> Problem {
    let mut adjacency: Vec<Vec<u32>> = (0..n).map(|v| vec![v]).collect();
    for &(a, b) in edges {
        adjacency[a as usize].push(b);
        adjacency[b as usize].push(a);
    }
    let vertices = (0..n).map(f64::from).collect();
    let roadmap = Roadmap::new(1, vertices, &adjacency, 100.0).unwrap();
    Problem::new(Arc::new(roadmap), checker, 0, 1, 0).unwrap()
}

fn config(backtracking: Backtracking) -> RolloutConfig {
    RolloutConfig {
        backtracking,
        max_attempts: 1000,
        max_waits: 1,
    }
}

const STACK: Backtracking = Backtracking::Stack { push: 4 };
const DFS: Backtracking = Backtracking::DepthFirst { top_k: 5 };

fn vertices_of(out: &dynaplan_core::PlannerOutput) -> Vec<u32> {
    out.result.as_ref().unwrap().vertices()
}

#[test]
fn a_dead_end_without_backtracking_is_a_failure() {
    // 0 → 2 → 4 is a dead end; 0 → 3 → 1 reaches the goal
    let p = problem(5, &[(0, 2), (0, 3), (2, 4), (3, 1)], no_waits(5, &[]));
    let order = || Preference(vec![1, 2, 3, 4]);
    let out = rollout(&p, &mut order(), config(Backtracking::None));
    assert_eq!(
        out.result.unwrap_err(),
        PlanFailure::DeadEnd { vertex: 4, time: 2 }
    );
    // both kinds of backtracking return to 0 and take 3
    for b in [STACK, DFS] {
        let out = rollout(&p, &mut order(), config(b));
        assert_eq!(vertices_of(&out), vec![0, 3, 1], "{b:?}");
        let plan = out.result.unwrap();
        assert_eq!(plan.arrival_time(), Some(2));
    }
}

#[test]
fn the_stack_resumes_where_its_entry_was_pushed() {
    // 0's candidates: 3 (blocked at step 0), 2 (taken: 5 and the wait are pushed), 5. 2 → 4
    // waits and dead-ends; the pops return to 2 (nothing left there) and to 0 at step 0, which
    // is ranked again: 3 is tried again (blocked), 2 is visited, 5 leads to the goal
    let checker = Arc::new(Scripted {
        blocked: BTreeSet::from([(0, 3, Some(0))]),
        ..Scripted::default()
    });
    let p = problem(
        6,
        &[(0, 2), (0, 3), (0, 5), (2, 4), (5, 1)],
        checker.clone(),
    );
    let out = rollout(&p, &mut Preference(vec![1, 3, 2, 5, 4]), config(STACK));
    assert_eq!(vertices_of(&out), vec![0, 5, 1]);
    let tries = checker.attempts.lock().unwrap();
    assert_eq!(
        tries.iter().filter(|&&a| a == (0, 3, 0)).count(),
        2,
        "{tries:?}"
    );
    // the path was cut back to 0: the plan holds no trace of the branch through 2
    assert_eq!(out.result.unwrap().arrival_time(), Some(2));
}

#[test]
fn the_stack_does_not_restore_the_wait_flag() {
    // 0 → 1 is blocked at step 0 only. 0 → 2 is taken (the self-loop at 0 is pushed), 2 waits
    // one step, then 2 is a dead end. The stack pops back to 0 at step 0 with the wait flag of
    // the dead end still set: no wait at 0, 0 → 1 blocked, an empty stack: failure. Depth-first
    // backtracking returns to 0 with 0's own state, waits there, then reaches the goal.
    let checker = Arc::new(Scripted {
        blocked: BTreeSet::from([(0, 1, Some(0)), (2, 2, Some(2))]),
        ..Scripted::default()
    });
    let p = problem(3, &[(0, 1), (0, 2)], checker);
    let order = || Preference(vec![1, 2]);
    let stack = rollout(&p, &mut order(), config(STACK));
    assert!(
        matches!(
            stack.result,
            Err(PlanFailure::DeadEnd { vertex: 0, time: 0 })
        ),
        "{:?}",
        stack.result
    );
    let dfs = rollout(&p, &mut order(), config(DFS));
    let plan = dfs.result.unwrap();
    assert_eq!(
        plan.waypoints,
        vec![
            Waypoint { vertex: 0, time: 0 },
            Waypoint { vertex: 0, time: 1 },
            Waypoint { vertex: 1, time: 2 },
        ]
    );
}

#[test]
fn an_empty_stack_at_a_dead_end_is_a_failure() {
    // 0 → 2 → 3 dead-ends; the one entry (0's wait, pushed unchecked) is blocked when popped
    let p = problem(4, &[(0, 2), (2, 3)], no_waits(4, &[]));
    let out = rollout(&p, &mut Preference(vec![2, 3]), config(STACK));
    assert_eq!(
        out.result.unwrap_err(),
        PlanFailure::DeadEnd { vertex: 0, time: 0 }
    );
}

#[test]
fn the_stack_pushes_at_most_push_candidates() {
    // 0 has candidates 2, 3, 4, 5, 6, 7 (in that order); 2 dead-ends, 3-6 are blocked, 7 leads
    // to the goal. With push = 4 the entries after taking 2 are four copies of (0, step 0); each
    // pop re-ranks 0 at step 0, where only 7 is free and unvisited: one pop is enough.
    let blocked: Vec<_> = (3..=6).map(|v| (0, v, None)).collect();
    let checker = no_waits(8, &blocked);
    let p = problem(
        8,
        &[(0, 2), (0, 3), (0, 4), (0, 5), (0, 6), (0, 7), (7, 1)],
        checker,
    );
    let out = rollout(
        &p,
        &mut Preference(vec![1, 2, 3, 4, 5, 6, 7]),
        config(Backtracking::Stack { push: 4 }),
    );
    assert_eq!(vertices_of(&out), vec![0, 7, 1]);
    // with push = 0 nothing is pushed: the dead end at 2 is final
    let out = rollout(
        &p,
        &mut Preference(vec![1, 2, 3, 4, 5, 6, 7]),
        config(Backtracking::Stack { push: 0 }),
    );
    assert!(out.result.is_err());
}

/// The only edge out of the start, 0 → 1, is blocked for its first three steps: the paper's rule
/// (one wait in a row) dead-ends after one wait; three waits in a row reach the goal at step 4,
/// by every kind of search; without waits the search ends at the start.
#[test]
fn max_waits_bounds_the_waits_in_a_row() {
    let blocked = BTreeSet::from([(0, 1, Some(0)), (0, 1, Some(1)), (0, 1, Some(2))]);
    let checker = || {
        Arc::new(Scripted {
            blocked: blocked.clone(),
            ..Scripted::default()
        })
    };
    let waits = |b, max_waits| RolloutConfig {
        max_waits,
        ..config(b)
    };
    for b in [Backtracking::None, STACK, DFS] {
        let p = problem(2, &[(0, 1)], checker());
        let one = rollout(&p, &mut Preference(vec![1]), waits(b, 1));
        assert!(one.result.is_err(), "{b:?}: {:?}", one.result);
        let three = rollout(&p, &mut Preference(vec![1]), waits(b, 3));
        let plan = three.result.expect("three waits suffice");
        let steps: Vec<(u32, usize)> = plan.waypoints.iter().map(|w| (w.vertex, w.time)).collect();
        assert_eq!(steps, vec![(0, 0), (0, 1), (0, 2), (0, 3), (1, 4)], "{b:?}");
        let two = rollout(&p, &mut Preference(vec![1]), waits(b, 2));
        assert!(two.result.is_err(), "{b:?}: two waits are one too few");
        let none = rollout(&p, &mut Preference(vec![1]), waits(b, 0));
        assert!(
            matches!(
                none.result,
                Err(PlanFailure::DeadEnd { vertex: 0, time: 0 } | PlanFailure::NoPath)
            ),
            "{b:?}: {:?}",
            none.result
        );
    }
}
