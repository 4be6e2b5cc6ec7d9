//! Plans as trajectories in seconds: one sample per step, positions along the edges, velocities
//! within the URDF limits at the derived step, limits checked, CSV and JSON out.

use std::sync::Arc;

use dynaplan_core::{
    JointTrajectory, Plan, Problem, Roadmap, TrajectoryError, Waypoint, min_step_seconds,
};
use dynaplan_robot::chain::Dof;
use dynaplan_robot::{UrdfOptions, WorldBuilder, load_arm};
use dynaplan_scenario::fixtures::fixture;

/// A problem of the planar arm in an empty world, and the arm's joints.
fn problem() -> (Problem, Vec<Dof>) {
    let arm = Arc::new(
        load_arm(
            fixture("robots/planar_2dof/planar_2dof.urdf"),
            &UrdfOptions::default(),
        )
        .unwrap(),
    );
    let dofs = arm.chain().dofs().to_vec();
    let world = WorldBuilder::new(arm).horizon(60).build().unwrap();
    let vertices = vec![0.0, 0.0, 1.0, 0.5, 2.0, 0.5];
    let edges = [vec![0, 1], vec![0, 1, 2], vec![1, 2]];
    let roadmap = Roadmap::new(2, vertices, &edges, world.speed()).unwrap();
    let problem = Problem::in_world(Arc::new(roadmap), Arc::new(world), 0, 2, 3).unwrap();
    (problem, dofs)
}

fn at(vertex: u32, time: usize) -> Waypoint {
    Waypoint { vertex, time }
}

#[test]
fn a_plan_becomes_one_sample_per_step_within_the_velocity_limits() {
    let (p, world_dofs) = problem();
    let r = p.roadmap();
    let (e01, e12) = (
        r.edge(0, 1).unwrap().steps as usize,
        r.edge(1, 2).unwrap().steps as usize,
    );
    // leave at step 3, wait 4 steps at vertex 1, go on to the goal
    let plan = Plan::new(vec![
        at(0, 3),
        at(1, 3 + e01),
        at(1, 7 + e01),
        at(2, 7 + e01 + e12),
    ]);
    let traj = JointTrajectory::from_plan(&plan, r, &world_dofs, None).unwrap();
    // the planar arm's joints are limited to 1 rad/s: a step of speed / 1 seconds
    assert_eq!(
        traj.step_seconds,
        min_step_seconds(r.speed(), &[Some(1.0), Some(1.0)]).unwrap()
    );
    assert!((traj.step_seconds - 1.0 / 19.0).abs() < 1e-15);
    assert_eq!(traj.samples.len(), plan.duration() + 1);
    assert_eq!(traj.samples[0].step, 3);
    assert_eq!(traj.samples[0].positions, [0.0, 0.0]);
    assert_eq!(traj.samples[e01].positions, [1.0, 0.5]);
    let last = traj.samples.last().unwrap();
    assert_eq!(last.positions, [2.0, 0.5]);
    assert_eq!(last.velocities, [0.0, 0.0]);
    assert!((traj.duration() - plan.duration() as f64 * traj.step_seconds).abs() < 1e-12);
    // waiting is standing still
    assert_eq!(traj.samples[e01 + 1].velocities, [0.0, 0.0]);
    // positions follow velocities, and every velocity is within the limit
    for w in traj.samples.windows(2) {
        for j in 0..2 {
            let moved = w[0].positions[j] + w[0].velocities[j] * traj.step_seconds;
            assert!((moved - w[1].positions[j]).abs() < 1e-12);
            assert!(w[0].velocities[j].abs() <= 1.0 + 1e-12);
        }
    }
    traj.check_limits(&world_dofs).unwrap();
    // a step too short for the limits is caught
    let hurried = JointTrajectory::from_plan(&plan, r, &world_dofs, Some(0.01)).unwrap();
    assert!(matches!(
        hurried.check_limits(&world_dofs),
        Err(TrajectoryError::Velocity { .. })
    ));
    // CSV: a header and one row per sample
    let csv = traj.to_csv();
    let mut lines = csv.lines();
    assert_eq!(
        lines.next().unwrap(),
        "step,time,joint1,joint2,joint1_velocity,joint2_velocity"
    );
    assert_eq!(lines.count(), traj.samples.len());
    // JSON round trip
    let json = serde_json::to_string(&traj).unwrap();
    assert_eq!(
        serde_json::from_str::<JointTrajectory>(&json).unwrap(),
        traj
    );
}

#[test]
fn plans_that_cannot_be_followed_are_errors() {
    let (p, dofs) = problem();
    let r = p.roadmap();
    let dofs = &dofs[..];
    let jump = Plan::new(vec![at(0, 0), at(2, 5)]);
    assert!(matches!(
        JointTrajectory::from_plan(&jump, r, dofs, None),
        Err(TrajectoryError::Plan(_))
    ));
    assert!(JointTrajectory::from_plan(&Plan::new(vec![]), r, dofs, None).is_err());
    assert!(JointTrajectory::from_plan(&Plan::new(vec![at(9, 0)]), r, dofs, None).is_err());
    assert!(matches!(
        JointTrajectory::from_plan(&Plan::new(vec![at(0, 0)]), r, dofs, Some(-1.0)),
        Err(TrajectoryError::StepSeconds(_))
    ));
    assert!(JointTrajectory::from_plan(&Plan::new(vec![at(0, 0)]), r, &dofs[..1], None).is_err());
    assert_eq!(
        min_step_seconds(0.1, &[None, None]),
        Err(TrajectoryError::NoVelocityLimits)
    );
}
