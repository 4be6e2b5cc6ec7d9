//! An obstacle arm known only to within a spread (`WorldBuilder::obstacle_spread`,
//! `World::with_predicted_arms`): a prediction as a set. The world with a spread must call a
//! configuration occupied wherever some configuration of the box around the predicted one
//! touches it (sound), agree with the exact world where the spread is zero, and refuse a
//! spread that is not a non-negative number, or of an arm it does not have.

use dynaplan_robot::{ObstacleArm, World};
use rand::rngs::ChaCha8Rng;
use rand::{RngExt, SeedableRng};

mod common;
use common::{preset_world, random_configuration};

/// `world`'s obstacle arm 0 with `spread`, its other arms as they are.
fn spread_world(world: &World, spread: Vec<f64>) -> World {
    world
        .with_predicted_arms(world.obstacles().to_vec(), vec![(0, spread)], 0.0)
        .unwrap()
}

#[test]
fn a_spread_keeps_clear_of_every_configuration_of_its_box() {
    for (env, u) in [("2arms", 0.08), ("kuka7", 0.03)] {
        let world = preset_world(env, 3);
        let mut rng = ChaCha8Rng::seed_from_u64(36);
        let steps = world.horizon();
        // zero at step 0, growing by `u` a step
        let spread: Vec<f64> = (0..steps).map(|t| u * t as f64).collect();
        let wide = spread_world(&world, spread.clone());
        let o = &world.obstacles()[0];
        let limits: Vec<(f64, f64)> = o
            .arm
            .chain()
            .dofs()
            .iter()
            .map(|d| (d.lower, d.upper))
            .collect();
        let (mut caught, mut blocked_more) = (0, 0);
        for _ in 0..300 {
            let q = random_configuration(&world, &mut rng);
            let t = rng.random_range(0..4usize);
            let exact = world.is_free(&q, t).unwrap();
            if t == 0 {
                assert_eq!(
                    exact,
                    wide.is_free(&q, 0).unwrap(),
                    "{env}: a zero spread changes nothing"
                );
            }
            if !wide.is_free(&q, t).unwrap() && exact {
                blocked_more += 1;
            }
            // configurations of the box: any that touches the ego must be seen by the spread
            let centre = &o.trajectory[t.min(o.trajectory.len() - 1)];
            for _ in 0..8 {
                let deviated: Vec<f64> = centre
                    .iter()
                    .zip(&limits)
                    .map(|(c, (lo, hi))| {
                        (c + spread[t] * rng.random_range(-1.0..=1.0)).clamp(*lo, *hi)
                    })
                    .collect();
                let mut arms = world.obstacles().to_vec();
                arms[0] = ObstacleArm {
                    trajectory: vec![deviated],
                    ..arms[0].clone()
                };
                let one = world.with_obstacle_arms(arms, 0.0).unwrap();
                if !one.is_free(&q, 0).unwrap() {
                    caught += 1;
                    assert!(
                        !wide.is_free(&q, t).unwrap(),
                        "{env}: a configuration of the box at step {t} touches the ego at {q:?}, \
                         the spread world calls it free"
                    );
                }
            }
        }
        assert!(caught > 0, "{env}: the test touched nothing");
        assert!(
            blocked_more > 0,
            "{env}: the spread kept no extra clearance"
        );
    }
}

#[test]
fn a_spread_widens_the_continuous_certificate_too() {
    let world = preset_world("2arms", 5);
    let steps = world.horizon();
    let spread: Vec<f64> = (0..steps).map(|t| 0.1 * t as f64).collect();
    let wide = spread_world(&world, spread);
    let mut rng = ChaCha8Rng::seed_from_u64(7);
    let mut stricter = 0;
    for _ in 0..300 {
        let q = random_configuration(&world, &mut rng);
        let t = rng.random_range(0..5usize);
        let (exact, spread) = (
            world.is_free_between(&q, &q, t).unwrap(),
            wide.is_free_between(&q, &q, t).unwrap(),
        );
        assert!(
            exact || !spread,
            "the spread certified a wait the exact world rejects"
        );
        stricter += usize::from(exact && !spread);
    }
    assert!(stricter > 0);
}

#[test]
fn a_spread_that_is_not_a_non_negative_number_is_refused() {
    let world = preset_world("2arms", 1);
    for (spread, says) in [
        (vec![0.0, f64::NAN], "step 1"),
        (vec![-0.1], "step 0"),
        (vec![0.0, f64::INFINITY], "step 1"),
    ] {
        let e = world
            .with_predicted_arms(world.obstacles().to_vec(), vec![(0, spread)], 0.0)
            .unwrap_err()
            .to_string();
        assert!(
            e.contains("spread of obstacle arm 0") && e.contains(says),
            "{e}"
        );
    }
    let e = world
        .with_predicted_arms(world.obstacles().to_vec(), vec![(3, vec![0.1])], 0.0)
        .unwrap_err()
        .to_string();
    assert!(e.contains("spread of obstacle arm 3"), "{e}");
}
