//! The roadmap builder for any robot: seeded, inside the limits, filtered against the static
//! geometry and self-collision when asked, start and goal at vertices 0 and 1, bad input refused.

use std::sync::Arc;

use dynaplan_roadmap::{Connection, RoadmapBuildError, RoadmapBuilder};
use dynaplan_robot::nalgebra::Isometry3;
use dynaplan_robot::{
    Cuboid, MovingShape, ShapeGeometry, UrdfOptions, World, WorldBuilder, load_arm,
};
use dynaplan_scenario::fixtures::fixture;

fn panda_world(self_collision: bool) -> World {
    let arm = Arc::new(
        load_arm(
            fixture("robots/franka_panda/panda.urdf"),
            &UrdfOptions {
                planning_joints: Some((1..=7).map(|i| format!("panda_joint{i}")).collect()),
                ..Default::default()
            },
        )
        .unwrap(),
    );
    WorldBuilder::new(arm)
        .cuboid(Cuboid::axis_aligned([0.5, 0.0, 0.2], [0.15, 0.3, 0.2]))
        .shape(MovingShape::fixed(
            "ball",
            ShapeGeometry::Sphere { radius: 0.15 },
            Isometry3::translation(-0.4, 0.3, 0.5),
        ))
        .self_collision(self_collision)
        .build()
        .unwrap()
}

const START: [f64; 7] = [0.0, -0.5, 0.0, -2.0, 0.0, 1.6, 0.8];
const GOAL: [f64; 7] = [1.5, 0.3, 0.0, -1.5, 0.0, 1.8, 0.8];

#[test]
fn samples_are_seeded_inside_the_limits_and_free_of_static_geometry_when_asked() {
    let world = panda_world(true);
    let builder = RoadmapBuilder {
        samples: 150,
        connection: Connection::Knn { k: 8 },
        reject_static: true,
        seed: 11,
    };
    let roadmap = builder.build(&world, &START, &GOAL).unwrap();
    assert_eq!(roadmap, builder.build(&world, &START, &GOAL).unwrap());
    assert_eq!(roadmap.len(), 152);
    assert_eq!(roadmap.vertex(0), START);
    assert_eq!(roadmap.vertex(1), GOAL);
    let statics = world.static_world().unwrap();
    for v in 0..roadmap.len() as u32 {
        world.validate(roadmap.vertex(v)).unwrap();
        assert!(statics.is_free(roadmap.vertex(v), 0).unwrap(), "vertex {v}");
    }
    // without the filter some samples do touch the box, the ball or the arm itself
    let unfiltered = RoadmapBuilder {
        reject_static: false,
        ..builder.clone()
    }
    .build(&world, &START, &GOAL)
    .unwrap();
    let touching = (2..unfiltered.len() as u32)
        .filter(|&v| !statics.is_free(unfiltered.vertex(v), 0).unwrap())
        .count();
    assert!(touching > 0);
    // another seed, another roadmap; r-disc edges too
    let other = RoadmapBuilder {
        seed: 12,
        ..builder.clone()
    };
    assert_ne!(other.build(&world, &START, &GOAL).unwrap(), roadmap);
    let disc = RoadmapBuilder {
        connection: Connection::RDisc { radius: 1.5 },
        ..builder
    };
    assert!(disc.build(&world, &START, &GOAL).unwrap().edge_count() > 0);
}

#[test]
fn bad_starts_and_goals_are_refused() {
    let world = panda_world(false);
    let builder = RoadmapBuilder {
        samples: 10,
        reject_static: true,
        ..Default::default()
    };
    let mut outside = START;
    outside[3] = 1.0; // joint 4 lies in [−3.1416, 0]
    let err = builder.build(&world, &outside, &GOAL).unwrap_err();
    assert!(
        matches!(err, RoadmapBuildError::Configuration { which: "start", .. }),
        "{err}"
    );
    assert!(err.to_string().contains("panda_joint4"), "{err}");
    assert!(builder.build(&world, &START, &[0.0; 6]).is_err());
    // straight up with the elbow folded into the box
    let into_box = [0.0, 1.2, 0.0, -0.3, 0.0, 1.6, 0.8];
    let err = builder.build(&world, &START, &into_box).unwrap_err();
    // the error says where: which links touch which obstacle
    assert!(
        matches!(&err, RoadmapBuildError::Blocked { which: "goal", contacts }
            if contacts.contains("touches")),
        "{err}"
    );
    let zero_k = RoadmapBuilder {
        connection: Connection::Knn { k: 0 },
        ..builder
    };
    assert!(matches!(
        zero_k.build(&world, &START, &GOAL),
        Err(RoadmapBuildError::Connection(_))
    ));
}
