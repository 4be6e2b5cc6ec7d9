//! Self-collision allow lists: SRDF in and out, MoveIt-style generation on the Panda, and the
//! compiled pair check against a brute-force test of every pair.

use std::sync::Arc;

use dynaplan_robot::{
    AllowListConfig, AllowedCollisions, DisableReason, RobotError, UrdfOptions, WorldBuilder,
    load_arm,
};
use dynaplan_scenario::fixtures::fixture;

fn panda() -> Arc<dynaplan_robot::Arm> {
    Arc::new(
        load_arm(
            fixture("robots/franka_panda/panda.urdf"),
            &UrdfOptions::default(),
        )
        .unwrap(),
    )
}

fn small() -> AllowListConfig {
    AllowListConfig {
        samples: 2_000,
        seed: 4,
        ..Default::default()
    }
}

#[test]
fn adjacency_passes_through_links_without_shapes() {
    let arm = panda();
    let list = AllowedCollisions::adjacent(&arm);
    // link8 has no collision element: link7 and the hand are adjacent through it
    assert_eq!(
        list.reason("panda_link7", "panda_hand"),
        Some(DisableReason::Adjacent)
    );
    assert!(list.allows("panda_hand", "panda_leftfinger"));
    assert!(list.allows("panda_rightfinger", "panda_hand"));
    assert!(list.allows("panda_link0", "panda_link1"));
    assert!(!list.allows("panda_link0", "panda_link2"));
    // the fingers are siblings, not adjacent
    assert!(!list.allows("panda_leftfinger", "panda_rightfinger"));
    assert_eq!(list.len(), 10);
}

#[test]
fn the_generated_list_is_seeded_and_round_trips_through_srdf() {
    let arm = panda();
    let list = AllowedCollisions::generate(&arm, &small());
    assert_eq!(list, AllowedCollisions::generate(&arm, &small()));
    // the base never reaches the hand's far side pairs, and most far pairs never touch
    assert!(list.iter().any(|(_, _, r)| r == DisableReason::Never));
    assert!(list.len() > AllowedCollisions::adjacent(&arm).len());
    let srdf = list.to_srdf(arm.name());
    assert!(
        srdf.contains(
            r#"<disable_collisions link1="panda_hand" link2="panda_link7" reason="Adjacent"/>"#
        ),
        "{srdf}"
    );
    let back = AllowedCollisions::from_srdf_str(&srdf).unwrap();
    assert_eq!(back, list);
}

#[test]
fn srdf_reading_refuses_what_it_cannot_use() {
    let arm = panda();
    let err = AllowedCollisions::from_srdf_str("<robot><disable_collisions link1=\"a\"/></robot>")
        .unwrap_err();
    assert!(err.to_string().contains("link2"), "{err}");
    assert!(AllowedCollisions::from_srdf_str("<robot><unclosed></robot>").is_err());
    assert!(AllowedCollisions::from_srdf_str("<srdf/>").is_err());
    // other SRDF elements are ignored; a reason MoveIt does not know is the user's
    let list = AllowedCollisions::from_srdf_str(
        r#"<robot name="panda"><group name="arm"><chain base_link="panda_link0" tip_link="panda_hand"/></group>
           <disable_collisions link1="panda_link0" link2="panda_link5" reason="Mine"/></robot>"#,
    )
    .unwrap();
    assert_eq!(
        list.reason("panda_link5", "panda_link0"),
        Some(DisableReason::User)
    );
    // a link the robot does not have is an error when the list meets the robot
    let unknown = AllowedCollisions::from_srdf_str(
        r#"<robot><disable_collisions link1="panda_link0" link2="gripper_palm"/></robot>"#,
    )
    .unwrap();
    let err = WorldBuilder::new(arm)
        .allowed_collisions(unknown)
        .build()
        .unwrap_err();
    assert!(
        matches!(err, RobotError::Spec { .. }) && err.to_string().contains("gripper_palm"),
        "{err}"
    );
    assert!(AllowedCollisions::load_srdf("no/such.srdf").is_err());
}

/// The world's compiled pairs give the answer of testing every pair of shapes
/// ([`dynaplan_robot::Arm::self_contacts`]) less the allowed pairs.
#[test]
fn the_compiled_check_agrees_with_every_pair_tested() {
    use rand::rngs::ChaCha8Rng;
    use rand::{RngExt, SeedableRng};
    let arm = panda();
    let list = AllowedCollisions::generate(&arm, &small());
    let with_list = WorldBuilder::new(arm.clone())
        .allowed_collisions(list.clone())
        .horizon(1)
        .build()
        .unwrap();
    let without = WorldBuilder::new(arm.clone()).horizon(1).build().unwrap();
    let check = with_list.self_collision_check().unwrap();
    assert!(check.link_pairs() > 0 && check.link_pairs() < 66);
    let names = arm.chain().link_names();
    let mut rng = ChaCha8Rng::seed_from_u64(9);
    let (mut hits, mut tried) = (0, 0);
    for _ in 0..400 {
        let q: Vec<f64> = arm
            .chain()
            .dofs()
            .iter()
            .map(|d| rng.random_range(d.lower..=d.upper))
            .collect();
        tried += 1;
        let expected = arm
            .self_contacts(&q)
            .unwrap()
            .iter()
            .any(|&(a, b)| !list.allows(&names[a], &names[b]));
        let got = !with_list.is_free(&q, 0).unwrap();
        assert!(without.is_free(&q, 0).unwrap());
        assert_eq!(got, expected, "at {q:?}");
        hits += got as usize;
    }
    // the random samples do fold the arm into itself now and then
    assert!(hits > 0 && hits < tried, "{hits} of {tried}");
}

#[test]
fn the_shipped_srdf_leaves_twenty_of_the_pandas_pairs_to_check() {
    // the figures docs/benchmarks.md quotes
    let arm = panda();
    let srdf = AllowedCollisions::load_srdf(fixture("robots/franka_panda/panda.srdf")).unwrap();
    assert_eq!(srdf.len(), 35);
    let world = |allowed| {
        WorldBuilder::new(arm.clone())
            .allowed_collisions(allowed)
            .horizon(1)
            .build()
            .unwrap()
    };
    let checked = |w: &dynaplan_robot::World| w.self_collision_check().unwrap().link_pairs();
    assert_eq!(checked(&world(srdf.clone())), 20);
    assert_eq!(
        checked(&world(AllowedCollisions::adjacent_and_default(&arm))),
        42
    );
    // the shipped file is what the command writes today
    let generated = AllowedCollisions::generate(&arm, &AllowListConfig::default());
    assert_eq!(generated, srdf);
}
