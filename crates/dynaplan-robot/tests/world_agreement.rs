//! `World::agrees_with`: when one world from a step on is another from a step on (shifted in
//! time or not), every query answers alike; anything that differs from then on (a pose, a
//! spread, the horizon, the ego) breaks the agreement.

use std::sync::Arc;

use dynaplan_robot::cspace::straight_line;
use dynaplan_robot::{Arm, ObstacleArm, UrdfOptions, World, WorldBuilder, load_arm};
use dynaplan_scenario::fixtures::fixture;
use nalgebra::{Isometry3, Translation3, UnitQuaternion};

const PLANAR: &str = "robots/planar_2dof/planar_2dof.urdf";

fn planar() -> Arc<Arm> {
    Arc::new(load_arm(fixture(PLANAR), &UrdfOptions::default()).unwrap())
}

/// The obstacle's trajectory: a sweep through the ego's plane over 20 steps, then at rest.
fn sweep() -> Vec<Vec<f64>> {
    let mut t = straight_line(&[0.0, 0.0], &[1.9, 0.78], 20);
    t.resize(30, t.last().unwrap().clone());
    t
}

/// A 2arms-like world: the obstacle arm on `trajectory` over `horizon` steps.
fn world(arm: &Arc<Arm>, trajectory: Vec<Vec<f64>>, horizon: usize) -> World {
    WorldBuilder::new(Arc::clone(arm))
        .ego_base(Isometry3::from_parts(
            Translation3::new(0.0, 0.0, 0.0),
            UnitQuaternion::from_euler_angles(0.0, 0.0, std::f64::consts::FRAC_PI_2),
        ))
        .obstacle(ObstacleArm {
            arm: Arc::clone(arm),
            base: Isometry3::translation(1.2, 0.6, 0.0),
            trajectory,
        })
        .horizon(horizon)
        .build()
        .unwrap()
}

/// The same world one step later: its first pose held one step more, the horizon one longer
/// (a prediction revised one step on that says what the old one said).
fn one_step_later(arm: &Arc<Arm>) -> World {
    let mut t = sweep();
    t.insert(0, t[0].clone());
    world(arm, t, 31)
}

/// Configurations over the ego's range (0 to 3.14 rad a joint), a grid of 9 × 9.
fn grid() -> Vec<Vec<f64>> {
    let steps: Vec<f64> = (0..9).map(|i| 0.39 * i as f64).collect();
    steps
        .iter()
        .flat_map(|&a| steps.iter().map(move |&b| vec![a, b]))
        .collect()
}

#[test]
fn a_world_agrees_with_itself_from_any_step() {
    let arm = planar();
    let w = world(&arm, sweep(), 30);
    for from in [0, 7, 29] {
        assert!(w.agrees_with(from, &w, from));
    }
}

#[test]
fn a_world_shifted_one_step_agrees_shifted_and_answers_alike() {
    let arm = planar();
    let (w, later) = (world(&arm, sweep(), 30), one_step_later(&arm));
    for from in [0, 5, 12] {
        assert!(later.agrees_with(from + 1, &w, from), "from {from}");
        // the premise of reuse: every query at from + 1 + k answers as at from + k
        let mut hits = 0;
        for k in 0..=(30 - from) {
            for q in grid() {
                let (a, b) = (
                    later.is_free(&q, from + 1 + k).unwrap(),
                    w.is_free(&q, from + k).unwrap(),
                );
                assert_eq!(a, b, "q {q:?} at {from} + {k}");
                hits += usize::from(!a);
            }
        }
        assert!(hits > 0, "the sweep reaches some of the grid");
    }
    // unshifted, the worlds differ while the arm moves
    assert!(!later.agrees_with(5, &w, 5));
    // once both are at rest they agree unshifted, but only with as many steps left
    assert!(!later.agrees_with(25, &w, 25));
}

#[test]
fn a_pose_changed_after_the_step_breaks_the_agreement() {
    let arm = planar();
    let w = world(&arm, sweep(), 30);
    let mut t = sweep();
    t[18][0] += 0.05;
    let changed = world(&arm, t, 30);
    assert!(
        changed.agrees_with(19, &w, 19),
        "the change lies before step 19"
    );
    assert!(!changed.agrees_with(18, &w, 18));
    assert!(!changed.agrees_with(3, &w, 3));
}

#[test]
fn a_spread_a_horizon_or_another_ego_breaks_the_agreement() {
    let arm = planar();
    let w = world(&arm, sweep(), 30);
    let spread = w
        .with_predicted_arms(w.obstacles().to_vec(), vec![(0, vec![0.1; 30])], 0.0)
        .unwrap();
    assert!(!spread.agrees_with(4, &w, 4));
    assert!(spread.agrees_with(4, &spread, 4));
    let longer = world(&arm, sweep(), 32);
    assert!(!longer.agrees_with(4, &w, 4));
    let other_ego = world(&planar(), sweep(), 30);
    assert!(
        !other_ego.agrees_with(4, &w, 4),
        "another ego Arc is not known to be the same"
    );
    let margin = w.with_obstacle_arms(w.obstacles().to_vec(), 0.02).unwrap();
    assert!(!margin.agrees_with(4, &w, 4));
}

#[test]
fn worlds_at_rest_agree_at_any_steps_past_their_horizons() {
    let arm = planar();
    let (w, later) = (world(&arm, sweep(), 30), one_step_later(&arm));
    assert!(w.agrees_with(45, &w, 29));
    assert!(later.agrees_with(30, &w, 100));
    assert!(
        !later.agrees_with(29, &w, 100),
        "one step left to move against none"
    );
    let mut t = sweep();
    t[29][1] += 0.05;
    t[28] = t[29].clone();
    let elsewhere = world(&arm, t, 30);
    assert!(
        !elsewhere.agrees_with(40, &w, 40),
        "at rest in another pose"
    );
}
