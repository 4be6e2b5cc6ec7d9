//! Growing a problem's roadmap and validating plans made on the grown copy.

use std::sync::Arc;

use dynaplan_core::{
    Plan, PlanViolation, Problem, Roadmap, RoadmapError, RoadmapGrowth, Waypoint, validate_plan,
};
use dynaplan_robot::{UrdfOptions, WorldBuilder, load_arm};
use dynaplan_scenario::fixtures::fixture;

/// Appends `extra` vertices on the line from the goal onwards and connects every pair.
#[derive(Debug)]
struct Line;

impl RoadmapGrowth for Line {
    fn grow(&self, roadmap: &Roadmap, extra: usize, seed: u64) -> Result<Roadmap, RoadmapError> {
        let mut v = roadmap.vertices().to_vec();
        for i in 0..extra {
            v.extend([0.3 + 0.01 * (i as f64 + seed as f64), 0.3]);
        }
        let n = v.len() / 2;
        let all: Vec<Vec<u32>> = (0..n).map(|_| (0..n as u32).collect()).collect();
        Roadmap::new(2, v, &all, roadmap.speed())
    }
}

fn problem() -> Problem {
    let arm = Arc::new(
        load_arm(
            fixture("robots/planar_2dof/planar_2dof.urdf"),
            &UrdfOptions::default(),
        )
        .unwrap(),
    );
    let world = WorldBuilder::new(arm)
        .horizon(10)
        .speed(0.05)
        .build()
        .unwrap();
    // start and goal only, joined by nothing but their self-loops
    let roadmap = Roadmap::new(2, vec![0.2, 0.2, 0.4, 0.2], &[vec![0], vec![1]], 0.05).unwrap();
    Problem::new(Arc::new(roadmap), Arc::new(world), 0, 1, 0).unwrap()
}

#[test]
fn a_problem_without_growth_does_not_grow() {
    assert!(problem().grown(5, 1).is_none());
}

#[test]
fn growth_survives_forks_and_restarts() {
    let p = problem().with_growth(Arc::new(Line));
    assert!(p.fork().grown(3, 0).is_some());
    assert!(p.with_start(1, 2).unwrap().grown(3, 0).is_some());
    let grown = p.grown(3, 0).unwrap().unwrap();
    assert_eq!(grown.roadmap().len(), 5);
    assert_eq!((grown.start(), grown.goal()), (0, 1));
    assert!(Arc::ptr_eq(grown.checker_arc(), p.checker_arc()));
}

#[test]
fn plans_on_the_grown_roadmap_validate_against_the_problem() {
    let p = problem().with_growth(Arc::new(Line));
    let grown = p.grown(3, 0).unwrap().unwrap();
    let steps = grown.roadmap().edge(0, 1).unwrap().steps as usize;
    let waypoints = vec![
        Waypoint { vertex: 0, time: 0 },
        Waypoint {
            vertex: 1,
            time: steps,
        },
    ];
    // the problem's own roadmap has no edge 0 → 1
    assert!(matches!(
        validate_plan(&p, &Plan::new(waypoints.clone())),
        Err(PlanViolation::MissingEdge { .. })
    ));
    let plan = Plan::on_roadmap(waypoints.clone(), grown.roadmap_arc().clone());
    assert_eq!(validate_plan(&p, &plan), Ok(()));
    // a roadmap that does not extend the problem's is refused
    let foreign =
        Roadmap::new(2, vec![0.2, 0.2, 0.5, 0.2], &[vec![0, 1], vec![0, 1]], 0.05).unwrap();
    let plan = Plan::on_roadmap(waypoints, Arc::new(foreign));
    assert_eq!(
        validate_plan(&p, &plan),
        Err(PlanViolation::ForeignRoadmap(1))
    );
}
