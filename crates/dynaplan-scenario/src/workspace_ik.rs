//! The reference's iiwa problems: start, goal and obstacle trajectories coupled in the workspace
//! by inverse kinematics so that the arms meet (`shared/reference/reference-facts.md`, "iiwa
//! problem generation"; the parameters are [`WorkspaceIk`]'s).
//!
//! 1. The obstacle's *source* target lies between the two bases, at one of four heights; every
//!    obstacle arm reaches for it by IK from its zero configuration.
//! 2. The ego starts by IK near the same point (up to `start_tries` random offsets), free of the
//!    obstacles at their sources.
//! 3. Each obstacle sweeps vertically: IK towards a point straight above or below its link, plus
//!    per-joint noise, gives a joint-space direction; the trajectory is the preset's length along
//!    it, sampled into `T` poses.
//! 4. The ego's goal likewise (up to `goal_tries` offsets that accumulate), free of the
//!    obstacles' last poses.
//!
//! The inverse kinematics is pybullet's as the reference calls it ([`GeneratorIk::Pybullet`],
//! the default: 20 fixed-damping steps that often stop short of the target, no joint limits) or
//! converged solutions inside the limits ([`GeneratorIk::WithinLimits`]). The seeds are the
//! arms' joint states in the reference: zeros for the sources and the first start, the previous
//! try's solution for later starts, the source or the start itself for the sweep directions.
//! Every configuration drawn must lie inside the arm's limits: one that does not fails its try
//! (or the draw), as any failing step does in the reference. The paper's presets load the iiwa
//! with `ignore_limits` (revolute joints over `[−2π, 2π]`), since the reference's problems leave
//! the iiwa's limits.

use crate::preset::{Environment, GeneratorIk, WorkspaceIk};
use crate::scene::straight_line;
use dynaplan_robot::{Arm, IkConfig, IkMethod, World, solve_position};
use nalgebra::{Isometry3, Point3};
use rand::RngExt;
use rand::rngs::ChaCha8Rng;

use crate::error::{ProblemSetError, Result};
use dynaplan_roadmap::sampling::JointBox;

/// What one draw placed: obstacle bases and trajectories, the ego's start and goal.
pub(crate) struct CoupledDraw {
    /// Obstacle base poses.
    pub bases: Vec<Isometry3<f64>>,
    /// Obstacle trajectories (`T` poses each).
    pub trajectories: Vec<Vec<Vec<f64>>>,
    /// The ego's start.
    pub start: Vec<f64>,
    /// The ego's goal.
    pub goal: Vec<f64>,
}

/// The IK link of every arm of `env` (ego first), or an error naming the arm without it.
pub(crate) fn ik_links(env: &Environment, params: &WorkspaceIk) -> Result<Vec<usize>> {
    std::iter::once(env.ego())
        .chain(env.obstacle_arms())
        .map(|arm| {
            arm.chain().link_index(&params.link).ok_or_else(|| {
                ProblemSetError::Generation(format!(
                    "the workspace-ik generator places link `{}`, which arm `{}` does not have (links: {})",
                    params.link,
                    arm.name(),
                    arm.chain().link_names().join(", ")
                ))
            })
        })
        .collect()
}

fn uniform(rng: &mut ChaCha8Rng, lo: f64, hi: f64) -> f64 {
    lo + (hi - lo) * rng.random::<f64>()
}

fn link_position(arm: &Arm, base: &Isometry3<f64>, q: &[f64], link: usize) -> Result<Point3<f64>> {
    Ok(Point3::from(
        arm.forward_kinematics(q, base)?[link].translation.vector,
    ))
}

/// IK from `seed` towards `target`, best effort (the reference accepts whatever its IK returns).
fn reach(
    arm: &Arm,
    base: &Isometry3<f64>,
    link: usize,
    target: &Point3<f64>,
    seed: &[f64],
    ik: GeneratorIk,
) -> Result<Vec<f64>> {
    let config = match ik {
        GeneratorIk::Pybullet => IkMethod::pybullet(),
        GeneratorIk::WithinLimits => IkConfig::default(),
    };
    Ok(solve_position(arm.chain(), base, link, target, seed, &config)?.q)
}

/// `from + length · (towards − from) / ‖towards − from‖`, or `None` when the direction is
/// undefined or the end leaves `limits`.
fn along(from: &[f64], towards: &[f64], length: f64, limits: &JointBox) -> Option<Vec<f64>> {
    let d: Vec<f64> = towards.iter().zip(from).map(|(a, b)| a - b).collect();
    let norm = d.iter().map(|v| v * v).sum::<f64>().sqrt();
    if norm.is_nan() || norm <= 1e-9 {
        return None;
    }
    let end: Vec<f64> = from
        .iter()
        .zip(&d)
        .map(|(a, v)| a + length * v / norm)
        .collect();
    limits.contains(&end).then_some(end)
}

/// One draw of the reference's iiwa generator; `None` when a step fails (the caller draws
/// again).
pub(crate) fn draw(
    env: &Environment,
    params: &WorkspaceIk,
    links: &[usize],
    rng: &mut ChaCha8Rng,
) -> Result<Option<CoupledDraw>> {
    let preset = env.preset();
    let horizon = preset.horizon;
    let ego = env.ego();
    let ego_base = *env.ego_base();
    let ego_limits = JointBox::of_chain(ego.chain());
    let arms = env.obstacle_arms();

    // 1. bases, the source target, the obstacles' sources
    let bases = (0..arms.len())
        .map(|i| crate::env_sampling::obstacle_base(env, i, rng))
        .collect::<dynaplan_robot::Result<Vec<_>>>()?;
    let (bx, by) = (bases[0].translation.x, bases[0].translation.y);
    let x = rng.random::<f64>() * bx / 4.0 + bx / 2.0;
    let y = (bx / by) * (x - bx / 2.0) + by / 2.0;
    let z = params.source_z[rng.random_range(0..params.source_z.len())];
    let source_target = Point3::new(x, y, z);
    let mut sources = Vec::with_capacity(arms.len());
    for (i, arm) in arms.iter().enumerate() {
        let zeros = vec![0.0; arm.dof()];
        let q = reach(
            arm,
            &bases[i],
            links[i + 1],
            &source_target,
            &zeros,
            params.ik,
        )?;
        if !JointBox::of_chain(arm.chain()).contains(&q) {
            return Ok(None);
        }
        sources.push(q);
    }

    // 2. the ego's start near the source, free of the obstacles at their sources
    let at_sources = world(
        env,
        &bases,
        sources.iter().map(|s| vec![s.clone()]).collect(),
    )?;
    // each try is seeded with the previous one's solution (the reference's arm keeps the joint
    // state it was set to for its collision check)
    let mut seed = vec![0.0; ego.dof()];
    let mut start = None;
    for _ in 0..params.start_tries {
        let o = params.start_offset;
        let target = source_target
            + nalgebra::Vector3::new(
                uniform(rng, -o, o),
                uniform(rng, -o, o),
                uniform(rng, -o, o),
            );
        let q = reach(ego, &ego_base, links[0], &target, &seed, params.ik)?;
        if ego_limits.contains(&q) && at_sources.is_free(&q, 0)? {
            start = Some(q);
            break;
        }
        seed = q;
    }
    let Some(start) = start else {
        return Ok(None);
    };

    // 3. the obstacles' vertical sweeps
    let mut trajectories = Vec::with_capacity(arms.len());
    for (i, arm) in arms.iter().enumerate() {
        let e = link_position(arm, &bases[i], &sources[i], links[i + 1])?;
        let up = e.z < params.obstacle_switch_z;
        // the second and later obstacles go the other way
        let up = if i == 0 { up } else { !up };
        let dest = Point3::new(e.x, e.y, if up { params.sweep_z } else { -params.sweep_z });
        let mut q = reach(arm, &bases[i], links[i + 1], &dest, &sources[i], params.ik)?;
        let n = params.direction_noise;
        for v in &mut q {
            *v += if i == 0 {
                uniform(rng, -n, n)
            } else {
                uniform(rng, 0.0, n)
            };
        }
        let limits = JointBox::of_chain(arm.chain());
        let Some(end) = along(&sources[i], &q, preset.trajectory_length, &limits) else {
            return Ok(None);
        };
        trajectories.push(straight_line(&sources[i], &end, horizon));
    }

    // 4. the ego's goal, free of the obstacles' last poses
    let dynamic = world(env, &bases, trajectories.clone())?;
    let e = link_position(ego, &ego_base, &start, links[0])?;
    let mut dest = Point3::new(
        e.x,
        e.y,
        if e.z < params.ego_switch_z {
            params.sweep_z
        } else {
            -params.sweep_z
        },
    );
    let mut goal = None;
    for _ in 0..params.goal_tries {
        let o = params.goal_offset;
        dest += nalgebra::Vector3::new(
            uniform(rng, -o, o),
            uniform(rng, -o, o),
            uniform(rng, -o, o),
        );
        let q = reach(ego, &ego_base, links[0], &dest, &start, params.ik)?;
        let Some(g) = along(&start, &q, preset.start_goal_distance, &ego_limits) else {
            continue;
        };
        if dynamic.is_free(&g, horizon - 1)? {
            goal = Some(g);
            break;
        }
    }
    let Some(goal) = goal else {
        return Ok(None);
    };
    Ok(Some(CoupledDraw {
        bases,
        trajectories,
        start,
        goal,
    }))
}

fn world(
    env: &Environment,
    bases: &[Isometry3<f64>],
    trajectories: Vec<Vec<Vec<f64>>>,
) -> Result<World> {
    Ok(env.world(bases, &trajectories, &[])?)
}
