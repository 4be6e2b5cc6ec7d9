//! Inverse kinematics for the position of one link of any [`KinematicChain`].
//!
//! The solver is Levenberg–Marquardt style damped least squares on the chain's own forward
//! kinematics and its geometric position Jacobian: each iteration solves
//! `Δq = Jᵀ (J Jᵀ + λ² I)⁻¹ e` for the position error `e` of the chosen link's origin, keeps the
//! step only when it lowers the error (raising `λ` otherwise, lowering it after a success), and
//! stays inside the joint limits: the step is clamped to the limits, and a joint held at a limit
//! by a step that pushes it outwards is dropped from the next solve. Mimic joints move with their
//! leader; frozen joints do not move.
//!
//! [`IkMethod::FixedDamping`] is the other solver: plain damped least squares with a fixed
//! joint-space damping and a fixed number of iterations, no limits and no step rejection —
//! exactly what pybullet's `calculateInverseKinematics` computes for a position target with its
//! defaults (`Δq = (JᵀJ + 0.5 I)⁻¹ Jᵀ e`, at most 45° per joint and step, 20 iterations, stop
//! below 1e-4 m; checked against pybullet to machine precision by
//! `benches/pybullet_check.py`). It does not converge on purpose: the GNN-TE authors' problems
//! are drawn with it, and where it stops is part of their distribution.
//!
//! Why not a crate: `k` (openrr's kinematics) has a Jacobian IK solver, but on its own chain type
//! with its own URDF loader, so our frozen and mimic joints and `ignore_limits` would have to be
//! mirrored into it, and it cannot reproduce pybullet's solver, which the reference's problems
//! need; both solvers here are a few dozen lines on the chain every planner already uses.
//!
//! [`solve_position`] always returns the best configuration it found (what a generator that
//! accepts a best effort wants, as pybullet's `calculateInverseKinematics` does);
//! [`inverse_kinematics`] returns a configuration only when it reaches the target within the
//! tolerance and a typed [`RobotError::Unreachable`] otherwise.

use nalgebra::{Isometry3, Matrix3, Matrix3xX, Point3, Vector3};

use crate::chain::{JointMotion, JointValue, KinematicChain};
use crate::error::{Result, RobotError};

/// Which solver [`solve_position`] runs.
#[derive(Debug, Clone, Copy, PartialEq, Default)]
pub enum IkMethod {
    /// Levenberg–Marquardt style damped least squares: adaptive damping, steps kept only when
    /// they lower the error, limits respected as [`IkConfig::respect_limits`] says. Converges.
    #[default]
    LevenbergMarquardt,
    /// Damped least squares with a fixed joint-space damping `d` ([`IkConfig::damping`]): every
    /// iteration takes `Δq = (JᵀJ + d I)⁻¹ Jᵀ e`, scaled down to at most
    /// [`IkConfig::max_step`] per joint (pybullet's `calculateInverseKinematics`: `d = 0.5`,
    /// 45°, 20 iterations, 1e-4 m).
    FixedDamping,
}

impl IkMethod {
    /// The settings of pybullet's `calculateInverseKinematics` for a position target with its
    /// default arguments (no joint limits, 20 iterations, threshold 1e-4 m).
    pub fn pybullet() -> IkConfig {
        IkConfig {
            method: IkMethod::FixedDamping,
            max_iterations: 20,
            tolerance: 1e-4,
            damping: 0.5,
            max_step: std::f64::consts::FRAC_PI_4,
            respect_limits: false,
        }
    }
}

/// Settings of the inverse-kinematics solver.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct IkConfig {
    /// The solver.
    pub method: IkMethod,
    /// Most iterations (accepted or rejected steps).
    pub max_iterations: usize,
    /// Position error (metres) at which the target counts as reached.
    pub tolerance: f64,
    /// Levenberg–Marquardt: the initial damping `λ` (metres, squared onto `J Jᵀ`); fixed
    /// damping: the `d` added to the diagonal of `JᵀJ`.
    pub damping: f64,
    /// Largest change of any joint in one step (radians or metres).
    pub max_step: f64,
    /// Keep every degree of freedom inside its limits.
    pub respect_limits: bool,
}

impl Default for IkConfig {
    fn default() -> Self {
        IkConfig {
            method: IkMethod::LevenbergMarquardt,
            max_iterations: 200,
            tolerance: 1e-4,
            damping: 0.05,
            max_step: 0.5,
            respect_limits: true,
        }
    }
}

/// What the solver found.
#[derive(Debug, Clone, PartialEq)]
pub struct IkSolution {
    /// The best configuration found (inside the limits when they are respected).
    pub q: Vec<f64>,
    /// Distance (metres) from the link's origin at `q` to the target.
    pub error: f64,
    /// Iterations used.
    pub iterations: usize,
    /// Whether `error` is within the tolerance.
    pub converged: bool,
}

impl KinematicChain {
    /// Index of the link called `name` in chain order (the root is 0).
    pub fn link_index(&self, name: &str) -> Option<usize> {
        self.link_names().iter().position(|n| n == name)
    }

    /// World position of link `link`'s origin and its geometric position Jacobian (3 × dof:
    /// column `i` is the origin's velocity per unit of degree of freedom `i`) at `q`.
    pub fn position_jacobian(
        &self,
        q: &[f64],
        base: &Isometry3<f64>,
        link: usize,
    ) -> Result<(Point3<f64>, Matrix3xX<f64>)> {
        let poses = self.forward_kinematics(q, base)?;
        self.jacobian_from_poses(&poses, link)
    }

    fn jacobian_from_poses(
        &self,
        poses: &[Isometry3<f64>],
        link: usize,
    ) -> Result<(Point3<f64>, Matrix3xX<f64>)> {
        if link >= self.link_count() {
            return Err(RobotError::spec(
                "inverse kinematics",
                format!(
                    "link {link} is not in a chain of {} links",
                    self.link_count()
                ),
            ));
        }
        let p = Point3::from(poses[link].translation.vector);
        let mut jac = Matrix3xX::zeros(self.dof());
        // the joints on the path from the link up to the root move it
        for j in self.joints_above(link) {
            let joint = &self.joints()[j];
            let (dof, factor) = match joint.value {
                JointValue::Dof(i) => (i, 1.0),
                JointValue::Mimic {
                    dof, multiplier, ..
                } => (dof, multiplier),
                JointValue::None | JointValue::Constant(_) => continue,
            };
            let frame = poses[self.parent_link(j)] * joint.origin;
            let column: Vector3<f64> = match joint.motion {
                JointMotion::Fixed => continue,
                JointMotion::Revolute { axis } => {
                    let a = frame.rotation * axis.into_inner();
                    a.cross(&(p - Point3::from(frame.translation.vector)))
                }
                JointMotion::Prismatic { axis } => frame.rotation * axis.into_inner(),
            };
            let mut c = jac.column_mut(dof);
            c += column * factor;
        }
        Ok((p, jac))
    }

    fn link_position(&self, q: &[f64], base: &Isometry3<f64>, link: usize) -> Result<Point3<f64>> {
        let poses = self.forward_kinematics(q, base)?;
        Ok(Point3::from(poses[link].translation.vector))
    }
}

fn check_target(target: &Point3<f64>) -> Result<()> {
    if target.iter().all(|v| v.is_finite()) {
        Ok(())
    } else {
        Err(RobotError::spec(
            "inverse kinematics",
            format!(
                "target ({}, {}, {}) is not finite",
                target.x, target.y, target.z
            ),
        ))
    }
}

/// Damped least squares towards `target` for the origin of link `link` of `chain` (root at
/// `base`), from `seed`. Returns the best configuration found, reached or not.
///
/// Errors: a seed of the wrong dimension or with NaN, a link not in the chain, a non-finite
/// target, a chain without degrees of freedom.
pub fn solve_position(
    chain: &KinematicChain,
    base: &Isometry3<f64>,
    link: usize,
    target: &Point3<f64>,
    seed: &[f64],
    config: &IkConfig,
) -> Result<IkSolution> {
    // a seed is a guess: it may lie outside the limits (it is clamped when they are respected)
    crate::chain::validate_configuration(seed, chain.dof())?;
    check_target(target)?;
    if chain.dof() == 0 {
        return Err(RobotError::spec(
            "inverse kinematics",
            "the chain has no degrees of freedom",
        ));
    }
    if config.method == IkMethod::FixedDamping {
        return fixed_damping(chain, base, link, target, seed, config);
    }
    let n = chain.dof();
    let (lower, upper) = (chain.lower_limits(), chain.upper_limits());
    let clamp = |q: &mut [f64]| {
        if config.respect_limits {
            for ((v, lo), hi) in q.iter_mut().zip(&lower).zip(&upper) {
                *v = v.clamp(*lo, *hi);
            }
        }
    };
    let mut q = seed.to_vec();
    clamp(&mut q);
    let poses = chain.forward_kinematics(&q, base)?;
    let (mut p, mut jac) = chain.jacobian_from_poses(&poses, link)?;
    let mut error = (target - p).norm();
    let mut lambda = config.damping.max(1e-9);
    let mut iterations = 0;
    let mut trial = vec![0.0; n];
    while error > config.tolerance && iterations < config.max_iterations {
        iterations += 1;
        let e = target - p;
        // joints held at a limit by a step pushing outwards drop out of the solve
        let mut active = vec![true; n];
        let mut dq = vec![0.0; n];
        for _ in 0..=n {
            let mut j = jac.clone();
            for (i, a) in active.iter().enumerate() {
                if !a {
                    j.column_mut(i).fill(0.0);
                }
            }
            let jjt: Matrix3<f64> = &j * j.transpose() + Matrix3::identity() * (lambda * lambda);
            let Some(inv) = jjt.try_inverse() else {
                break;
            };
            let step = j.transpose() * (inv * e);
            dq.copy_from_slice(step.as_slice());
            let mut changed = false;
            if config.respect_limits {
                for i in 0..n {
                    let pushes_out =
                        (q[i] <= lower[i] && dq[i] < 0.0) || (q[i] >= upper[i] && dq[i] > 0.0);
                    if active[i] && pushes_out {
                        active[i] = false;
                        changed = true;
                    }
                }
            }
            if !changed {
                break;
            }
        }
        let largest = dq.iter().fold(0.0f64, |m, v| m.max(v.abs()));
        let scale = if largest > config.max_step {
            config.max_step / largest
        } else {
            1.0
        };
        for i in 0..n {
            trial[i] = q[i] + dq[i] * scale;
        }
        clamp(&mut trial);
        let tp = chain.link_position(&trial, base, link)?;
        let trial_error = (target - tp).norm();
        if trial_error < error {
            q.copy_from_slice(&trial);
            let poses = chain.forward_kinematics(&q, base)?;
            (p, jac) = chain.jacobian_from_poses(&poses, link)?;
            error = trial_error;
            lambda = (lambda * 0.5).max(1e-6);
        } else {
            lambda *= 4.0;
            if lambda > 1e6 {
                break;
            }
        }
    }
    Ok(IkSolution {
        q,
        error,
        iterations,
        converged: error <= config.tolerance,
    })
}

/// [`IkMethod::FixedDamping`]: plain DLS steps from `seed`, every one taken.
fn fixed_damping(
    chain: &KinematicChain,
    base: &Isometry3<f64>,
    link: usize,
    target: &Point3<f64>,
    seed: &[f64],
    config: &IkConfig,
) -> Result<IkSolution> {
    let damping = config.damping;
    let n = chain.dof();
    let (lower, upper) = (chain.lower_limits(), chain.upper_limits());
    let mut q = seed.to_vec();
    let mut iterations = 0;
    loop {
        let poses = chain.forward_kinematics(&q, base)?;
        let (p, jac) = chain.jacobian_from_poses(&poses, link)?;
        let e = target - p;
        let error = e.norm();
        if error <= config.tolerance || iterations >= config.max_iterations {
            return Ok(IkSolution {
                q,
                error,
                iterations,
                converged: error <= config.tolerance,
            });
        }
        iterations += 1;
        // Jᵀ (J Jᵀ + d I)⁻¹ e = (JᵀJ + d I)⁻¹ Jᵀ e
        let jjt: Matrix3<f64> = &jac * jac.transpose() + Matrix3::identity() * damping;
        let Some(inv) = jjt.try_inverse() else {
            return Ok(IkSolution {
                q,
                error,
                iterations,
                converged: false,
            });
        };
        let dq = jac.transpose() * (inv * e);
        let largest = dq.iter().fold(0.0f64, |m, v| m.max(v.abs()));
        let scale = if largest > config.max_step {
            config.max_step / largest
        } else {
            1.0
        };
        for i in 0..n {
            q[i] += dq[i] * scale;
            if config.respect_limits {
                q[i] = q[i].clamp(lower[i], upper[i]);
            }
        }
    }
}

/// A configuration that puts the origin of link `link` at `target` (within
/// `config.tolerance`), found from `seed`; [`RobotError::Unreachable`] when the solver ends
/// farther away (the target is out of reach within the limits, or not from this seed).
pub fn inverse_kinematics(
    chain: &KinematicChain,
    base: &Isometry3<f64>,
    link: usize,
    target: &Point3<f64>,
    seed: &[f64],
    config: &IkConfig,
) -> Result<Vec<f64>> {
    let s = solve_position(chain, base, link, target, seed, config)?;
    if s.converged {
        Ok(s.q)
    } else {
        Err(RobotError::Unreachable {
            link: chain.link_names()[link].clone(),
            target: [target.x, target.y, target.z],
            error: s.error,
        })
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::urdf::{UrdfOptions, load_arm_from_str};

    const TWO_LINK: &str = r#"<robot name="r">
      <link name="a"/><link name="b"/><link name="c"/>
      <joint name="j1" type="revolute"><parent link="a"/><child link="b"/>
        <axis xyz="0 0 1"/><limit lower="-3" upper="3" effort="1" velocity="1"/></joint>
      <joint name="j2" type="revolute"><parent link="b"/><child link="c"/>
        <origin xyz="1 0 0"/><axis xyz="0 0 1"/><limit lower="-3" upper="3" effort="1" velocity="1"/></joint>
    </robot>"#;

    #[test]
    fn jacobian_matches_finite_differences() {
        let arm = load_arm_from_str(TWO_LINK, std::path::Path::new("."), &UrdfOptions::default())
            .unwrap();
        let chain = arm.chain();
        let base = Isometry3::translation(0.1, 0.2, 0.3);
        let q = [0.4, -0.7];
        let (_, jac) = chain.position_jacobian(&q, &base, 2).unwrap();
        for i in 0..2 {
            let h = 1e-6;
            let mut a = q;
            a[i] += h;
            let mut b = q;
            b[i] -= h;
            let d = (chain.link_position(&a, &base, 2).unwrap()
                - chain.link_position(&b, &base, 2).unwrap())
                / (2.0 * h);
            assert!((d - jac.column(i)).norm() < 1e-6, "column {i}");
        }
    }

    #[test]
    fn unreachable_target_is_a_typed_error() {
        let arm = load_arm_from_str(TWO_LINK, std::path::Path::new("."), &UrdfOptions::default())
            .unwrap();
        let target = Point3::new(3.0, 0.0, 0.0);
        let base = Isometry3::identity();
        let (seed, config) = ([0.3, 0.3], IkConfig::default());
        let err = inverse_kinematics(arm.chain(), &base, 2, &target, &seed, &config).unwrap_err();
        assert!(matches!(err, RobotError::Unreachable { .. }), "{err}");
        // the best effort points at the target: 2 m away at best (the link is 1 m long)
        let best = solve_position(arm.chain(), &base, 2, &target, &seed, &config).unwrap();
        assert!((best.error - 2.0).abs() < 1e-3, "{}", best.error);
    }

    #[test]
    fn bad_inputs_are_errors() {
        let arm = load_arm_from_str(TWO_LINK, std::path::Path::new("."), &UrdfOptions::default())
            .unwrap();
        let c = IkConfig::default();
        let id = Isometry3::identity();
        let t = Point3::new(0.5, 0.5, 0.0);
        assert!(solve_position(arm.chain(), &id, 2, &t, &[0.0], &c).is_err());
        assert!(solve_position(arm.chain(), &id, 2, &t, &[f64::NAN, 0.0], &c).is_err());
        assert!(solve_position(arm.chain(), &id, 7, &t, &[0.0, 0.0], &c).is_err());
        let bad = Point3::new(f64::INFINITY, 0.0, 0.0);
        assert!(solve_position(arm.chain(), &id, 2, &bad, &[0.0, 0.0], &c).is_err());
    }
}
