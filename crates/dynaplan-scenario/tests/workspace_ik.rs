//! The reference's iiwa generator (workspace-ik): the arms meet by construction, trajectories and
//! start–goal pairs have the preset's lengths, roadmap samples are rejected as the reference
//! rejects them, the dead-end growth keeps the roadmap, and the uniform generator stays
//! reachable.

use std::sync::Arc;

use dynaplan_core::RoadmapGrowth;
use dynaplan_core::cspace::distance;
use dynaplan_roadmap::{Connection, UniformGrowth};
use dynaplan_robot::{ObstacleArm, WorldBuilder};
use dynaplan_scenario::{
    ArmLibrary, EnvPreset, Environment, GeneratorConfig, Instance, ProblemDistribution,
    ProblemGenerator, ProblemSetError, ProblemSpec, TrajectoryShape, Verdict,
};

fn library() -> Arc<ArmLibrary> {
    Arc::new(ArmLibrary::new())
}

fn generator(env: &str, config: GeneratorConfig) -> ProblemGenerator {
    let lib = library();
    ProblemGenerator::new(Environment::load(env, &lib).unwrap(), config, lib).unwrap()
}

fn small() -> GeneratorConfig {
    GeneratorConfig {
        samples: 80,
        connection: Connection::Knn { k: 10 },
        ..GeneratorConfig::default()
    }
}

fn keep_all(_: &Instance) -> Verdict {
    Verdict::Keep { sipp_arrival: None }
}

fn draws(g: &ProblemGenerator, n: u64) -> Vec<(ProblemSpec, Instance)> {
    (0..n)
        .map(|seed| g.generate_one(seed, &keep_all).unwrap())
        .collect()
}

/// Distance between the ego's last link at its start and obstacle 0's at its source.
fn reach_gap(i: &Instance) -> f64 {
    let w = &i.world;
    let ego = w.ego();
    let start = i.problem.roadmap().vertex(i.problem.start());
    let a = ego.forward_kinematics(start, w.ego_base()).unwrap()[7]
        .translation
        .vector;
    let o = &w.obstacles()[0];
    let b = o.arm.forward_kinematics(&o.trajectory[0], &o.base).unwrap()[7]
        .translation
        .vector;
    (a - b).norm()
}

fn median(mut xs: Vec<f64>) -> f64 {
    xs.sort_by(f64::total_cmp);
    xs[xs.len() / 2]
}

#[test]
fn the_iiwa_presets_couple_the_arms_in_the_workspace() {
    let g = generator("kuka7", small());
    assert_eq!(g.distribution().name(), "workspace-ik");
    let coupled = draws(&g, 12);
    // the ego reaches for the point the obstacle reaches for
    let gap = median(coupled.iter().map(|(_, i)| reach_gap(i)).collect());
    // the uniform generator places the arms independently
    let uniform = generator(
        "kuka7",
        GeneratorConfig {
            distribution: Some(ProblemDistribution::Uniform),
            ..small()
        },
    );
    let apart = median(
        draws(&uniform, 12)
            .iter()
            .map(|(_, i)| reach_gap(i))
            .collect(),
    );
    assert!(
        gap < 0.35 && apart > 2.0 * gap,
        "coupled {gap} m, uniform {apart} m"
    );
}

#[test]
fn lengths_are_the_presets() {
    let g = generator("kuka7", small());
    let preset = g.env().preset().clone();
    for (spec, i) in draws(&g, 6) {
        let w = &i.world;
        let traj = &w.obstacles()[0].trajectory;
        assert_eq!(traj.len(), preset.horizon);
        let length = distance(&traj[0], &traj[traj.len() - 1]);
        assert!((length - preset.trajectory_length).abs() < 1e-9, "{length}");
        let (s, goal) = (&spec.roadmap.vertices[0], &spec.roadmap.vertices[1]);
        assert!((distance(s, goal) - preset.start_goal_distance).abs() < 1e-9);
        // the start is free at step 0, the goal at the end
        assert!(w.is_free(s, 0).unwrap());
        assert!(w.is_free(goal, preset.horizon - 1).unwrap());
    }
}

#[test]
fn roadmap_samples_avoid_the_cuboids_and_the_final_obstacle_poses() {
    let g = generator("kuka7", small());
    for (spec, i) in draws(&g, 4) {
        let w = &i.world;
        let mut b = WorldBuilder::new(w.ego().clone())
            .ego_base(*w.ego_base())
            .horizon(1);
        for c in w.cuboids() {
            b = b.cuboid(c.clone());
        }
        for o in w.obstacles() {
            b = b.obstacle(ObstacleArm {
                arm: o.arm.clone(),
                base: o.base,
                trajectory: vec![o.trajectory.last().unwrap().clone()],
            });
        }
        let filter = b.build().unwrap();
        let sample_box = spec.roadmap.sample_box.clone().unwrap();
        for q in &spec.roadmap.vertices[2..] {
            assert!(filter.is_free(q, 0).unwrap());
            // samples in [0, pi] on every joint (the reference's box)
            for (v, [lo, hi]) in q.iter().zip(&sample_box) {
                assert!(*lo >= 0.0 && *hi <= std::f64::consts::PI && lo <= v && v <= hi);
            }
        }
    }
}

#[test]
fn the_same_seed_draws_the_same_problem() {
    let a = draws(&generator("kuka7", small()), 3);
    let b = draws(&generator("kuka7", small()), 3);
    for ((x, _), (y, _)) in a.iter().zip(&b) {
        assert_eq!(x, y);
    }
    assert_ne!(a[0].0, a[1].0);
}

#[test]
fn three_arm_and_frozen_presets_draw_too() {
    for env in ["kuka3arms", "kuka4", "kuka5"] {
        let g = generator(env, small());
        let (spec, i) = g.generate_one(1, &keep_all).unwrap();
        assert_eq!(spec.roadmap.vertices[0].len(), g.env().dof(), "{env}");
        assert!(reach_gap(&i) < 0.6, "{env}: {}", reach_gap(&i));
    }
}

#[test]
fn unusable_settings_are_errors() {
    let lib = library();
    // waypoint trajectories belong to the uniform generator
    let env = Environment::load("kuka7", &lib).unwrap();
    let err = ProblemGenerator::new(
        env,
        GeneratorConfig {
            trajectory: TrajectoryShape::Waypoints { segments: 3 },
            ..small()
        },
        lib.clone(),
    )
    .unwrap_err();
    assert!(matches!(err, ProblemSetError::Generation(_)), "{err}");
    // a link the arm does not have
    let mut preset: EnvPreset =
        EnvPreset::load(&dynaplan_scenario::preset::preset_path("kuka7").unwrap()).unwrap();
    let ProblemDistribution::WorkspaceIk(params) = &mut preset.problems else {
        panic!("kuka7 draws by workspace-ik");
    };
    params.link = "no_such_link".into();
    let env = Environment::from_preset(preset, &lib).unwrap();
    let err = ProblemGenerator::new(env, small(), lib).unwrap_err();
    assert!(err.to_string().contains("no_such_link"), "{err}");
}

#[test]
fn growth_keeps_the_roadmap_and_adds_samples_in_the_box() {
    let g = generator("kuka7", small());
    let (_, i) = g.generate_one(2, &keep_all).unwrap();
    let p = &i.problem;
    let grown = p.grown(200, 9).unwrap().unwrap();
    let (old, new) = (p.roadmap(), grown.roadmap());
    assert_eq!(new.len(), old.len() + 200);
    for v in 0..old.len() as u32 {
        assert_eq!(new.vertex(v), old.vertex(v));
    }
    // the same seed grows the same roadmap; another seed another
    let again = p.grown(200, 9).unwrap().unwrap();
    assert_eq!(again.roadmap().vertices(), new.vertices());
    assert_ne!(
        p.grown(200, 10).unwrap().unwrap().roadmap().vertices(),
        new.vertices()
    );
    // the new samples lie in the roadmap's box, every vertex has its k = 10 neighbours
    for v in old.len() as u32..new.len() as u32 {
        assert!(
            new.vertex(v)
                .iter()
                .all(|x| (0.0..=std::f64::consts::PI).contains(x))
        );
    }
    assert!(new.is_symmetric());
    assert!((0..new.len() as u32).all(|v| new.neighbors(v).len() >= 10));
    // same checker: the grown problem's checks add to the same counters
    assert!(Arc::ptr_eq(grown.checker_arc(), p.checker_arc()));
    // a growth for another dimension is refused
    let wrong = UniformGrowth {
        samples: dynaplan_roadmap::JointBox::new(vec![0.0; 2], vec![1.0; 2]),
        connection: Connection::Knn { k: 5 },
    };
    assert!(wrong.grow(old, 5, 1).is_err());
}
