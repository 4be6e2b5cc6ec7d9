//! The rollout's stepping rules and its two backtracking schemes on hand-made roadmaps, with a
//! scripted checker: motions are blocked by (from vertex, to vertex, start step). Each rule of
//! the reference's backtracking (`dynaplan_core::rollout::history`) has a test that fails when
//! that rule is changed.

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
        until: dynaplan_core::Termination::after_attempts(1000),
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

/// Ranks by one list per vertex: `orders[v]` names the targets tried from `v`, best first (`v`
/// itself: the wait); targets it leaves out are not tried (nor pushed).
struct PerVertex(Vec<Vec<u32>>);

impl EdgeRanker for PerVertex {
    fn rank(&mut self, _p: &Problem, at: Waypoint, edges: &[Edge]) -> Vec<usize> {
        self.0[at.vertex as usize]
            .iter()
            .filter_map(|&to| edges.iter().position(|e| e.to == to))
            .collect()
    }
}

/// A checker that blocks `blocked` (and nothing else), for the stack's tests.
fn blocking(blocked: &[(u32, u32, Option<usize>)]) -> Arc<Scripted> {
    Arc::new(Scripted {
        blocked: blocked.iter().copied().collect(),
        ..Scripted::default()
    })
}

/// The motions `checker` was asked about, in order, as (from, to, step).
fn tried(checker: &Scripted) -> Vec<(u32, u32, usize)> {
    checker.attempts.lock().unwrap().clone()
}

fn steps_of(out: &dynaplan_core::PlannerOutput) -> Vec<(u32, usize)> {
    let plan = out.result.as_ref().expect("a plan");
    plan.waypoints.iter().map(|w| (w.vertex, w.time)).collect()
}

#[test]
fn the_stack_discards_its_top_entry_at_a_dead_end() {
    // 0 ranks 2..6; 2 is taken and 3, 4, 5, 6 are pushed (6 on top). 2 is a dead end: 6 is
    // popped and discarded although it leads to the goal; 5 is tried next and leads there too
    let checker = blocking(&[]);
    let p = problem(
        7,
        &[(0, 2), (0, 3), (0, 4), (0, 5), (0, 6), (5, 1), (6, 1)],
        checker.clone(),
    );
    let mut order = PerVertex(vec![
        vec![2, 3, 4, 5, 6],
        vec![],
        vec![],
        vec![],
        vec![],
        vec![1],
        vec![1],
    ]);
    let out = rollout(&p, &mut order, config(STACK));
    assert_eq!(vertices_of(&out), vec![0, 5, 1]);
    assert_eq!(tried(&checker), vec![(0, 2, 0), (0, 5, 0), (5, 1, 1)]);
}

#[test]
fn the_stack_tries_single_edges_and_never_ranks_a_vertex_again() {
    // 0 ranks 3 (blocked at step 0), 2 (taken), 6, 4, 5, its wait: those four are pushed. 2 → 7
    // is a dead end (2's wait pushed and discarded). The entries are then tried as the single
    // edges they name: 0's wait (blocked), 0 → 5 (taken: 4 and 6 go back reversed), a dead end
    // at 5 discards 6, 0 → 4 reaches the goal. 0 → 3 is never tried again, as a re-ranking of
    // 0 would
    let checker = blocking(&[(0, 3, Some(0)), (0, 0, None), (7, 7, None), (5, 5, None)]);
    let p = problem(
        8,
        &[
            (0, 2),
            (0, 3),
            (0, 4),
            (0, 5),
            (0, 6),
            (2, 7),
            (4, 1),
            (3, 1),
        ],
        checker.clone(),
    );
    let mut order = PerVertex(vec![
        vec![3, 2, 6, 4, 5, 0],
        vec![],
        vec![7, 2],
        vec![1],
        vec![1],
        vec![5],
        vec![],
        vec![7],
    ]);
    let out = rollout(&p, &mut order, config(STACK));
    assert_eq!(vertices_of(&out), vec![0, 4, 1]);
    assert_eq!(
        tried(&checker),
        vec![
            (0, 3, 0),
            (0, 2, 0),
            (2, 7, 1),
            (7, 7, 2),
            (0, 0, 0),
            (0, 5, 0),
            (5, 5, 1),
            (0, 4, 0),
            (4, 1, 1),
        ]
    );
}

#[test]
fn the_stack_keeps_the_stale_previous_vertex() {
    // 0 → 2 (3 and 4 pushed), 2 → 1 blocked at step 1, 2 → 5 taken (2's wait and 6 pushed), 5
    // a dead end: 6 is discarded; 2's wait is skipped because the previous vertex is still 2
    // (the step 2 → 5 left it; it is not restored to 0), so 0 → 4 → 1 is taken. Restoring it
    // would wait at 2 and go 2 → 1 at step 2.
    let checker = blocking(&[(2, 1, Some(1)), (5, 5, None), (0, 3, None), (2, 6, None)]);
    let p = problem(
        7,
        &[(0, 2), (0, 3), (0, 4), (2, 5), (2, 6), (2, 1), (4, 1)],
        checker.clone(),
    );
    let mut order = PerVertex(vec![
        vec![2, 3, 4],
        vec![],
        vec![1, 5, 2, 6],
        vec![],
        vec![1],
        vec![5],
        vec![],
    ]);
    let out = rollout(&p, &mut order, config(STACK));
    assert_eq!(steps_of(&out), vec![(0, 0), (4, 1), (1, 2)]);
    assert_eq!(
        tried(&checker),
        vec![
            (0, 2, 0),
            (2, 1, 1),
            (2, 5, 1),
            (5, 5, 2),
            (0, 4, 0),
            (4, 1, 1)
        ]
    );
}

#[test]
fn the_stack_tries_entries_into_vertices_already_left() {
    // 0 → 2 (3 and 9 pushed), 2 → 3, 3 → 1 blocked at step 2, 3 → 5 → 8, a dead end: 9 is
    // discarded, and the entry 0 → 3 is tried although 3 was left: it is free, and 3 → 1 at
    // step 1 reaches the goal. Filtering the entries by the vertices left would fail here.
    let checker = blocking(&[(3, 1, Some(2))]);
    let p = problem(
        10,
        &[(0, 2), (0, 3), (0, 9), (2, 3), (3, 1), (3, 5), (5, 8)],
        checker.clone(),
    );
    let mut orders = vec![vec![]; 10];
    orders[0] = vec![2, 3, 9];
    orders[2] = vec![3];
    orders[3] = vec![1, 5];
    orders[5] = vec![8];
    let out = rollout(&p, &mut PerVertex(orders), config(STACK));
    assert_eq!(steps_of(&out), vec![(0, 0), (3, 1), (1, 2)]);
    assert_eq!(
        tried(&checker),
        vec![
            (0, 2, 0),
            (2, 3, 1),
            (3, 1, 2),
            (3, 5, 2),
            (5, 8, 3),
            (0, 3, 0),
            (3, 1, 1)
        ]
    );
}

#[test]
fn the_stack_reverses_its_top_entries_after_an_entry_is_taken() {
    // 0 → 2 pushes 3, 4, 5, 6; the dead end at 2 discards 6; 5 is taken from the history and
    // the top two entries go back reversed (3 on top); the dead end at 5 discards 3, and 4
    // leads to the goal. Without the reversal 4 would be discarded and 3 taken.
    let checker = blocking(&[]);
    let p = problem(
        8,
        &[
            (0, 2),
            (0, 3),
            (0, 4),
            (0, 5),
            (0, 6),
            (0, 7),
            (3, 1),
            (4, 1),
        ],
        checker.clone(),
    );
    let mut orders = vec![vec![]; 8];
    orders[0] = vec![2, 3, 4, 5, 6, 7];
    orders[3] = vec![1];
    orders[4] = vec![1];
    let out = rollout(&p, &mut PerVertex(orders), config(STACK));
    assert_eq!(vertices_of(&out), vec![0, 4, 1]);
    assert_eq!(
        tried(&checker),
        vec![(0, 2, 0), (0, 5, 0), (0, 4, 0), (4, 1, 1)]
    );
}

#[test]
fn the_stack_has_no_wait_counter() {
    // 0 → 2 pushes 4, 5, 0's wait, 6; 2 waits (2 → 7 pushed) and dead-ends at step 2 (its wait
    // skipped after a wait, 2 → 7 blocked). 2 → 7 is discarded, 6 is blocked, and 0's wait is
    // taken right after the wait at 2: only the previous-vertex rule bounds waits, and it
    // names 2. From 0 at step 1, 0 → 2 is blocked and 0 → 4 → 1 reaches the goal. A wait
    // counter (not restored on the pop) would refuse that wait and go 0 → 4 at step 0.
    let checker = blocking(&[(2, 7, Some(2)), (0, 5, None), (0, 6, None), (0, 2, Some(1))]);
    let p = problem(
        8,
        &[(0, 2), (0, 4), (0, 5), (0, 6), (2, 7), (4, 1)],
        checker.clone(),
    );
    let mut orders = vec![vec![]; 8];
    orders[0] = vec![2, 4, 5, 0, 6];
    orders[2] = vec![2, 7];
    orders[4] = vec![1];
    let out = rollout(&p, &mut PerVertex(orders), config(STACK));
    assert_eq!(steps_of(&out), vec![(0, 0), (0, 1), (4, 2), (1, 3)]);
    assert_eq!(
        tried(&checker),
        vec![
            (0, 2, 0),
            (2, 2, 1),
            (2, 7, 2),
            (0, 6, 0),
            (0, 0, 0),
            (0, 2, 1),
            (0, 4, 1),
            (4, 1, 2),
        ]
    );
}

#[test]
fn the_stack_discards_its_only_entry() {
    // 0 → 1 is blocked at step 0 only. 0 → 2 is taken (the self-loop at 0 is pushed), 2 waits
    // one step, then 2 is a dead end. The one entry is the top one, discarded: failure at 0,
    // step 0. Depth-first backtracking returns to 0 with 0's own state, waits there, then
    // reaches the goal.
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
    // 0 → 2 → 3 dead-ends; of the two entries (0's and 2's waits) the top one is discarded and
    // the other is blocked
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
    // to the goal. With push = 4 the entries after taking 2 are 3-6, 6 is discarded, 3-5 are
    // blocked: a failure, 7 never tried. With push = 6, 7 and 0's wait are pushed too; the wait
    // is discarded and 7 leads to the goal.
    let blocked: Vec<_> = (3..=6).map(|v| (0, v, None)).collect();
    let p = |checker| {
        problem(
            8,
            &[(0, 2), (0, 3), (0, 4), (0, 5), (0, 6), (0, 7), (7, 1)],
            checker,
        )
    };
    let order = || Preference(vec![1, 2, 3, 4, 5, 6, 7]);
    let checker = no_waits(8, &blocked);
    let out = rollout(&p(checker.clone()), &mut order(), config(STACK));
    assert!(out.result.is_err());
    assert!(tried(&checker).iter().all(|&(_, to, _)| to != 7));
    let out = rollout(
        &p(no_waits(8, &blocked)),
        &mut order(),
        config(Backtracking::Stack { push: 6 }),
    );
    assert_eq!(vertices_of(&out), vec![0, 7, 1]);
}

/// Backtracking begins as the rollout without it: wherever that succeeds, the reference's
/// stack and the depth-first search return the same plan (random roadmaps and blocked motions).
#[test]
fn backtracking_only_adds_successes() {
    use rand::rngs::ChaCha8Rng;
    use rand::{RngExt, SeedableRng};
    let mut rng = ChaCha8Rng::seed_from_u64(7);
    let (mut same, mut more) = (0, 0);
    for _ in 0..400 {
        let n = rng.random_range(4..12u32);
        let mut edges = Vec::new();
        for a in 0..n {
            for b in a + 1..n {
                if rng.random_bool(0.3) {
                    edges.push((a, b));
                }
            }
        }
        let blocked: Vec<_> = (0..rng.random_range(0..20))
            .map(|_| {
                let (a, b) = (rng.random_range(0..n), rng.random_range(0..n));
                let t = rng.random_bool(0.5).then(|| rng.random_range(0..6usize));
                (a, b, t)
            })
            .collect();
        let preference: Vec<u32> = {
            let mut v: Vec<u32> = (1..n).collect();
            v.sort_by_cached_key(|_| rng.random_range(0..1000u32));
            v
        };
        let run = |b| {
            let p = problem(n, &edges, blocking(&blocked));
            rollout(&p, &mut Preference(preference.clone()), config(b))
        };
        let plain = run(Backtracking::None);
        let (stack, dfs) = (run(STACK), run(DFS));
        if plain.result.is_ok() {
            same += 1;
            assert_eq!(stack.result, plain.result, "{edges:?} {blocked:?}");
            assert_eq!(dfs.result, plain.result, "{edges:?} {blocked:?}");
        } else if stack.result.is_ok() {
            more += 1;
        }
    }
    assert!(
        same > 50 && more > 5,
        "{same} plain successes, {more} by the stack alone"
    );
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
