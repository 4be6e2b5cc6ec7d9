//! The focused encode (issue 18): an input showing part of the roadmap keeps its edges straight,
//! a focused planner's plans are valid plans of the whole problem, and bad settings are errors.

mod common;

use common::problem;
use dynaplan_core::{EdgeMetric, run_planner, validate_plan};
use dynaplan_gnn::{ComputeBackend, Focus, GnnTePlanner, GraphInput, GraphInputError};

#[test]
fn an_input_of_every_vertex_is_the_whole_input() {
    let p = problem("2arms", 60, 8, 3);
    let whole = GraphInput::from_problem(&p).unwrap();
    let all = GraphInput::from_problem_within(&p, &vec![true; p.roadmap().len()]).unwrap();
    assert!(all.subset.is_some());
    assert_eq!(
        GraphInput {
            subset: None,
            ..all
        },
        whole
    );
}

#[test]
fn a_subset_input_shows_exactly_the_edges_between_kept_vertices() {
    let p = problem("2arms", 80, 10, 4);
    let r = p.roadmap();
    let keep: Vec<bool> = (0..r.len() as u32)
        .map(|v| v == p.goal() || v % 3 != 0)
        .collect();
    let input = GraphInput::from_problem_within(&p, &keep).unwrap();
    assert_eq!(input.vertices, keep.iter().filter(|k| **k).count());
    let mut shown = 0;
    for v in 0..r.len() as u32 {
        let Some(row) = input.row_of(v) else {
            assert!(!keep[v as usize]);
            assert!(
                r.neighbors(v)
                    .iter()
                    .all(|e| input.slot_of(v, e.to).is_none())
            );
            continue;
        };
        assert_eq!(input.subset.as_ref().unwrap().ids[row], v);
        for e in r.neighbors(v) {
            match input.slot_of(v, e.to) {
                Some(slot) => {
                    shown += 1;
                    assert!(keep[e.to as usize]);
                    let to_row = input.neighbors[row * input.slots + slot];
                    assert_eq!(Some(to_row as usize), input.row_of(e.to));
                    // the edge's features are this edge's: [q_to − q_from, q_to, q_from]
                    let f = input.slot_edges[row * input.slots + slot] as usize;
                    let d = input.dof;
                    let feat = &input.edge_features[f * 3 * d..(f + 1) * 3 * d];
                    assert_eq!(feat[d], r.vertex(e.to)[0] as f32);
                    assert_eq!(feat[2 * d], r.vertex(v)[0] as f32);
                }
                None => assert!(!keep[e.to as usize], "edge {v}→{} lost", e.to),
            }
        }
    }
    assert_eq!(shown, input.edges);
    // the goal must be kept, and there is one entry per vertex
    let mut no_goal = keep.clone();
    no_goal[p.goal() as usize] = false;
    assert!(matches!(
        GraphInput::from_problem_within(&p, &no_goal),
        Err(GraphInputError::BadSubset { .. })
    ));
    assert!(GraphInput::from_problem_within(&p, &keep[1..]).is_err());
}

#[test]
fn the_focus_keeps_the_static_shortest_paths_and_shrinks_with_the_stretch() {
    let p = problem("2arms", 120, 12, 5);
    let r = p.roadmap();
    let to_goal = r.distances_to(p.goal(), EdgeMetric::Steps);
    let tight = Focus::new(1.0).unwrap().keep(&p);
    let loose = Focus::new(1.5).unwrap().keep(&p);
    // the start, the goal and a static shortest path's every vertex lie in the tightest focus
    let mut v = p.start();
    while v != p.goal() {
        assert!(tight[v as usize], "vertex {v} of a shortest path left out");
        v = r
            .neighbors(v)
            .iter()
            .filter(|e| e.to != v)
            .find(|e| (to_goal[e.to as usize] + e.steps as f64 - to_goal[v as usize]).abs() < 1e-9)
            .unwrap()
            .to;
    }
    assert!(tight[p.goal() as usize]);
    let count = |k: &[bool]| k.iter().filter(|x| **x).count();
    assert!(count(&tight) <= count(&loose) && count(&loose) < r.len());
    assert!(tight.iter().zip(&loose).all(|(t, l)| !t || *l));
    for bad in [0.5, f64::NAN, f64::INFINITY] {
        assert!(Focus::new(bad).is_err());
    }
}

#[test]
fn a_focused_planner_with_fewer_loops_makes_valid_plans_of_the_whole_problem() {
    // the shipped model: fixed weights (an untrained one is drawn anew each run)
    let (model, manifest) = dynaplan_gnn::load_checkpoint(
        &dynaplan_scenario::fixtures::fixture("models/2arms.json"),
        Some("2arms"),
        &ComputeBackend::Flex.device(),
    )
    .unwrap();
    let config = manifest.config;
    let planner = GnnTePlanner::fused(&model, config.clone())
        .with_depth_first(5)
        .with_loops(2)
        .unwrap()
        .with_focus(Focus::new(1.3).unwrap());
    assert_eq!(planner.config().loops, 2);
    let mut planned = 0;
    for seed in 0..6 {
        let p = problem("2arms", 80, 10, 60 + seed);
        if let Ok(plan) = run_planner(&planner, &p).result {
            validate_plan(&p, &plan).unwrap();
            planned += 1;
        }
    }
    // all six on the day this was written; depth-first search inside the focus rarely fails
    assert!(planned >= 4, "{planned} plans of six problems");
    // loops beyond the configuration's limit are refused (zero is a network without node
    // messages)
    assert!(
        GnnTePlanner::fused(&model, config.clone())
            .with_loops(1001)
            .is_err()
    );
    assert!(
        GnnTePlanner::fused(&model, config.clone())
            .with_loops(0)
            .is_ok()
    );
}
