//! Per-obstacle rules: a robot bolted to its table plans once its base is allowed against it,
//! a margin on one obstacle leaves the others at their own, and collisions say where.

use std::sync::Arc;

use dynaplan_robot::nalgebra::Isometry3;
use dynaplan_robot::{
    Contact, MovingShape, ObstacleId, ShapeGeometry, TimeModel, Touched, UrdfOptions, WorldBuilder,
    load_arm,
};
use dynaplan_scenario::{ArmLibrary, SceneFile, fixtures::fixture};

fn scene(name: &str) -> SceneFile {
    SceneFile::load(&fixture(&format!("scenes/safety/{name}.toml"))).unwrap()
}

fn touches(contacts: &[Contact], link: &str, obstacle: &str) -> bool {
    contacts.iter().any(|c| {
        c.link == link
            && matches!(&c.with, Touched::Obstacle { name, .. } if name.contains(obstacle))
    })
}

#[test]
fn a_flush_mounted_base_is_allowed_against_its_table_and_nothing_else_is() {
    let mut s = scene("flush_mounted");
    let world = s.world.build(&ArmLibrary::new()).unwrap();
    let upright = [0.0, 0.0];
    assert!(world.is_free(&upright, 0).unwrap());
    assert!(world.contacts(&upright, 0).unwrap().is_empty());
    // the arm laid on the table still collides, and the contact says where
    let on_table = [1.5, 1.3];
    assert!(!world.is_free(&on_table, 0).unwrap());
    let contacts = world.contacts(&on_table, 0).unwrap();
    assert!(touches(&contacts, "link2", "`table`"), "{contacts:?}");
    assert!(!touches(&contacts, "base_link", "`table`"), "{contacts:?}");
    // the static world the roadmap is filtered by keeps the allowance
    assert!(world.static_world().unwrap().is_free(&upright, 0).unwrap());
    // without the allowance every configuration collides, at the base
    s.world.allowed_contacts.clear();
    let bolted = s.world.build(&ArmLibrary::new()).unwrap();
    for q in [upright, [1.0, 0.5], [2.0, 2.0]] {
        assert!(!bolted.is_free(&q, 0).unwrap());
        let contacts = bolted.contacts(&q, 0).unwrap();
        assert!(touches(&contacts, "base_link", "`table`"), "{contacts:?}");
    }
}

#[test]
fn an_allowed_contact_names_a_real_link_and_a_static_obstacle() {
    let mut s = scene("flush_mounted");
    s.world.allowed_contacts[0].link = "base_plate".into();
    let e = s.world.build(&ArmLibrary::new()).unwrap_err().to_string();
    assert!(e.contains("`base_plate` is not a link"), "{e}");
    let mut s = scene("flush_mounted");
    s.world.allowed_contacts[0].obstacle = "bench".into();
    let e = s.world.build(&ArmLibrary::new()).unwrap_err().to_string();
    assert!(
        e.contains("no obstacle is called `bench`") && e.contains("`table`"),
        "{e}"
    );
    // a moving obstacle cannot be allowed
    let s = scene("goal_hit_after_arrival");
    let mut spec = s.world.clone();
    spec.allowed_contacts
        .push(dynaplan_scenario::AllowedContactSpec {
            link: "tip".into(),
            obstacle: "ball".into(),
        });
    let e = spec.build(&ArmLibrary::new()).unwrap_err().to_string();
    assert!(e.contains("moves"), "{e}");
}

#[test]
fn a_margin_on_one_obstacle_leaves_the_others_at_their_own() {
    let s = scene("obstacle_margin");
    let world = s.world.build(&ArmLibrary::new()).unwrap();
    // upright, the arm is 3 cm from both: within the forearm's 5 cm, clear of the shelf
    let upright = [0.0, 0.0];
    assert!(!world.is_free(&upright, 0).unwrap());
    let contacts = world.contacts(&upright, 0).unwrap();
    assert!(touches(&contacts, "link1", "`forearm`"), "{contacts:?}");
    assert!(
        !contacts.iter().any(|c| format!("{c}").contains("shelf")),
        "{contacts:?}"
    );
    // a world-wide 4 cm clearance reaches the shelf too (and adds to the forearm's own)
    let mut everywhere = s.world.clone();
    everywhere.clearance = 0.04;
    let world = everywhere.build(&ArmLibrary::new()).unwrap();
    let contacts = world.contacts(&upright, 0).unwrap();
    assert!(touches(&contacts, "link2", "`shelf`"), "{contacts:?}");
    // without its margin the forearm is 3 cm away: free
    let mut none = s.world.clone();
    none.shapes[0].clearance = 0.0;
    assert!(
        none.build(&ArmLibrary::new())
            .unwrap()
            .is_free(&upright, 0)
            .unwrap()
    );
    // a negative margin is refused, naming the obstacle
    let mut bad = s.world.clone();
    bad.shapes[1].clearance = -0.1;
    let e = bad.build(&ArmLibrary::new()).unwrap_err().to_string();
    assert!(e.contains("shelf"), "{e}");
}

#[test]
fn the_continuous_certificate_keeps_each_obstacles_margin_between_the_steps() {
    // a capsule swept along x between steps 0 and 1, passing 3 cm from the upright arm's link 1
    // halfway and a metre away at both steps
    let arm = Arc::new(
        load_arm(
            fixture("robots/planar_2dof/planar_2dof.urdf"),
            &UrdfOptions::default(),
        )
        .unwrap(),
    );
    let at = |x: f64| Isometry3::translation(x, 0.12, 0.6);
    let passer = || {
        MovingShape::through(
            "passer",
            ShapeGeometry::Capsule {
                radius: 0.04,
                half_length: 0.15,
            },
            [(0, at(-1.0)), (1, at(1.0))],
        )
    };
    let world = |margin: f64| {
        WorldBuilder::new(arm.clone())
            .horizon(2)
            .time_model(TimeModel::Continuous)
            .shape(passer())
            .obstacle_clearance(ObstacleId::Shape(0), margin)
            .build()
            .unwrap()
    };
    let upright = [0.0, 0.0];
    for margin in [0.0, 0.05] {
        let w = world(margin);
        assert!(w.is_free(&upright, 0).unwrap() && w.is_free(&upright, 1).unwrap());
        assert_eq!(
            w.is_free_between(&upright, &upright, 0).unwrap(),
            margin == 0.0,
            "margin {margin}"
        );
    }
}

#[test]
fn self_collision_is_on_by_default_where_the_robot_has_an_allow_list() {
    use dynaplan_scenario::{ArmSpec, WorldSpec};
    let spec = |urdf: &str, self_collision: Option<bool>| WorldSpec {
        ego: ArmSpec::new(fixture(urdf)),
        ego_base: Default::default(),
        obstacles: Vec::new(),
        cuboids: Vec::new(),
        shapes: Vec::new(),
        horizon: 2,
        speed: 0.1,
        self_collision,
        allowed_collisions: None,
        time_model: TimeModel::Discrete,
        clearance: 0.0,
        contact_distance: 0.0,
        ignore_static_pairs: false,
        allowed_contacts: Vec::new(),
    };
    let lib = ArmLibrary::new();
    // the Panda has panda.srdf beside its URDF: its allow list, self-collision on
    let panda = "robots/franka_panda/panda.urdf";
    assert!(spec(panda, None).build(&lib).unwrap().self_collision());
    assert!(
        !spec(panda, Some(false))
            .build(&lib)
            .unwrap()
            .self_collision()
    );
    // the planar arm has none: off unless asked for
    let planar = "robots/planar_2dof/planar_2dof.urdf";
    assert!(!spec(planar, None).build(&lib).unwrap().self_collision());
    assert!(
        spec(planar, Some(true))
            .build(&lib)
            .unwrap()
            .self_collision()
    );
}
