//! A contact distance between convex hulls means that distance: a pair the world calls within
//! its clearance is no farther apart than the clearance (and a pair it calls clear is no
//! nearer), near the boundary where it matters, on the iiwa's hulls.

use std::sync::Arc;

use dynaplan_robot::cspace::straight_line;
use dynaplan_robot::nalgebra::Isometry3;
use dynaplan_robot::{ObstacleArm, UrdfOptions, World, WorldBuilder, load_arm};
use dynaplan_scenario::fixtures::fixture;
use rand::rngs::ChaCha8Rng;
use rand::{RngExt, SeedableRng};

const CLEARANCE: f64 = 0.004;

fn iiwa_world() -> World {
    let arm = Arc::new(
        load_arm(
            fixture("robots/kuka_iiwa/model.urdf"),
            &UrdfOptions::default(),
        )
        .unwrap(),
    );
    let a = [0.3, 0.8, 0.0, -1.2, 0.0, 0.9, 0.0];
    let b = [-0.6, 0.4, 0.5, -1.6, 0.3, 1.2, 0.4];
    WorldBuilder::new(Arc::clone(&arm))
        .obstacle(ObstacleArm {
            arm,
            base: Isometry3::translation(0.5, 0.1, 0.0),
            trajectory: straight_line(&a, &b, 10),
        })
        .horizon(10)
        .self_collision(false)
        .clearance(CLEARANCE)
        .build()
        .unwrap()
}

/// Regression: parry's closest-points query, asked whether two hulls lie within a margin,
/// answers "within" when its GJK stalls at a distance beyond the margin (seen 5.7 mm apart
/// under a 4.1 mm margin on SIPP's checks of kuka7), so pairs millimetres beyond the contact
/// distance counted as contacts.
#[test]
fn regression_hulls_beyond_the_contact_distance_are_not_called_within_it() {
    let world = iiwa_world();
    let chain = world.ego().chain();
    let (lo, hi) = (chain.lower_limits(), chain.upper_limits());
    let mut rng = ChaCha8Rng::seed_from_u64(7);
    let random = |rng: &mut ChaCha8Rng| -> Vec<f64> {
        lo.iter()
            .zip(&hi)
            .map(|(a, b)| a + (b - a) * rng.random::<f64>())
            .collect()
    };
    let (mut boundary, mut wrong) = (0, Vec::new());
    for _ in 0..1500 {
        let t = rng.random_range(0..10);
        let (qa, qb) = (random(&mut rng), random(&mut rng));
        if world.is_free(&qa, t).unwrap() == world.is_free(&qb, t).unwrap() {
            continue;
        }
        // bisect to the boundary between free and not, and look at the last few points
        let (mut free, mut hit) = if world.is_free(&qa, t).unwrap() {
            (qa, qb)
        } else {
            (qb, qa)
        };
        for _ in 0..18 {
            let mid: Vec<f64> = free.iter().zip(&hit).map(|(a, b)| (a + b) / 2.0).collect();
            let d = world.clearance(&mid, t).unwrap();
            let is_free = world.is_free(&mid, t).unwrap();
            if !is_free && d > CLEARANCE + 2e-4 || is_free && d < CLEARANCE - 2e-4 {
                wrong.push((is_free, d));
            }
            if is_free {
                free = mid;
            } else {
                hit = mid;
            }
        }
        boundary += 1;
    }
    assert!(boundary > 100, "only {boundary} boundaries crossed");
    assert!(
        wrong.is_empty(),
        "{} of {} boundary points answered against the distance, e.g. {:?}",
        wrong.len(),
        boundary * 18,
        &wrong[..wrong.len().min(5)]
    );
}
