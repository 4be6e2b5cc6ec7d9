//! The plan validator catches every kind of broken plan.

use dynaplan_core::{Plan, PlanViolation, Problem, Waypoint, run_planner, validate_plan};
use dynaplan_sipp::Sipp;

fn solved() -> (Problem, Plan) {
    let generator = dynaplan_testkit::generator("2arms", 200, 20);
    for seed in 0.. {
        let instance = dynaplan_testkit::any_problem(&generator, seed);
        if let Ok(plan) = run_planner(&Sipp, &instance.problem).result
            && plan.waypoints.len() >= 3
        {
            return (instance.problem, plan);
        }
    }
    unreachable!()
}

#[test]
fn a_sipp_plan_is_valid_and_each_corruption_is_caught() {
    let (problem, plan) = solved();
    assert_eq!(validate_plan(&problem, &plan), Ok(()));

    assert_eq!(
        validate_plan(&problem, &Plan::default()),
        Err(PlanViolation::Empty)
    );

    let mut late = plan.clone();
    late.waypoints.iter_mut().for_each(|w| w.time += 1);
    assert!(matches!(
        validate_plan(&problem, &late),
        Err(PlanViolation::WrongStart(_))
    ));

    let mut short = plan.clone();
    short.waypoints.pop();
    assert!(matches!(
        validate_plan(&problem, &short),
        Err(PlanViolation::WrongGoal(_))
    ));

    let mut fast = plan.clone();
    let n = fast.waypoints.len();
    fast.waypoints[n - 1].time -= 1;
    assert!(matches!(
        validate_plan(&problem, &fast),
        Err(PlanViolation::WrongDuration { .. })
    ));

    let mut unknown = plan.clone();
    unknown.waypoints[1].vertex = problem.roadmap().len() as u32 + 5;
    assert!(matches!(
        validate_plan(&problem, &unknown),
        Err(PlanViolation::UnknownVertex { .. })
    ));

    // a jump between two vertices that share no edge
    let r = problem.roadmap();
    let a = plan.waypoints[0];
    let far = (0..r.len() as u32)
        .find(|&v| r.edge(a.vertex, v).is_none())
        .expect("k-NN roadmap is not complete");
    let jump = Plan::new(vec![
        a,
        Waypoint {
            vertex: far,
            time: a.time + 3,
        },
    ]);
    let p2 = Problem::new(
        r.clone().into(),
        problem.checker_arc().clone(),
        a.vertex,
        far,
        a.time,
    )
    .unwrap();
    assert!(matches!(
        validate_plan(&p2, &jump),
        Err(PlanViolation::MissingEdge { .. })
    ));

    // a wait that goes nowhere in time
    let mut stall = plan.clone();
    let w0 = stall.waypoints[0];
    stall.waypoints.insert(1, w0);
    assert!(matches!(
        validate_plan(&problem, &stall),
        Err(PlanViolation::WrongDuration { .. })
    ));
}

/// A vertex and step where the ego collides, and a vertex and step free just before a
/// collision, in `problem`.
fn collision_points(problem: &Problem) -> Option<((u32, usize), (u32, usize))> {
    let r = problem.roadmap();
    let checker = problem.checker();
    let mut colliding = None;
    let mut blocked_wait = None;
    for v in 0..r.len() as u32 {
        for t in 0..problem.horizon() - 1 {
            let now = checker.is_free(r.vertex(v), t).unwrap();
            let next = checker.is_free(r.vertex(v), t + 1).unwrap();
            if !now && colliding.is_none() {
                colliding = Some((v, t));
            }
            if now && !next && blocked_wait.is_none() {
                blocked_wait = Some((v, t));
            }
        }
        if let (Some(c), Some(b)) = (colliding, blocked_wait) {
            return Some((c, b));
        }
    }
    None
}

#[test]
fn collisions_at_the_start_and_during_a_wait_are_caught() {
    let generator = dynaplan_testkit::generator("2arms", 200, 20);
    let (problem, ((v, t), (wv, wt))) = (0..)
        .find_map(|seed| {
            let p = dynaplan_testkit::any_problem(&generator, seed).problem;
            collision_points(&p).map(|c| (p, c))
        })
        .expect("some obstacle sweeps the roadmap");
    let at = |v, t| {
        Problem::new(
            problem.roadmap_arc().clone(),
            problem.checker_arc().clone(),
            v,
            v,
            t,
        )
        .unwrap()
    };
    let found = validate_plan(&at(v, t), &Plan::new(vec![Waypoint { vertex: v, time: t }]));
    assert!(
        matches!(&found, Err(PlanViolation::Collision { index: 0, time, contacts })
            if *time == t && !contacts.is_empty()),
        "{found:?}"
    );
    let wait = Plan::new(vec![
        Waypoint {
            vertex: wv,
            time: wt,
        },
        Waypoint {
            vertex: wv,
            time: wt + 2,
        },
    ]);
    // in continuous time the obstacle may already be caught on its way in, between wt and wt + 1
    let found = validate_plan(&at(wv, wt), &wait);
    assert!(
        matches!(&found, Err(PlanViolation::Collision { index: 1, time, .. }) if *time == wt + 1)
            || found == Err(PlanViolation::CollisionBetween { index: 1, time: wt }),
        "{found:?}"
    );
}
