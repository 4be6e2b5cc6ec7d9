//! A URDF chain's joints resolved for planning, in stages: the options checked against the
//! chain (frozen joints, planning joints), each joint's motion and limits, its value (a degree of
//! freedom, a constant, or nothing), then the mimic joints composed onto their leaders.

use std::collections::BTreeMap;

use nalgebra::{Unit, Vector3};

use super::{ORIGIN_REFUSED, UrdfOptions, pose_to_isometry};
use crate::chain::{ChainJoint, JointMotion, JointType, JointValue};
use crate::error::{Result, RobotError};

fn invalid(joint: &str, reason: String) -> RobotError {
    RobotError::InvalidJoint {
        joint: joint.to_string(),
        reason,
    }
}

/// The chain's joints (`joints`: indices into `robot.joints`, parents first) resolved with
/// `options`.
pub(super) fn resolve_joints(
    robot: &urdf_rs::Robot,
    joints: &[usize],
    options: &UrdfOptions,
) -> Result<Vec<ChainJoint>> {
    let chain: Vec<&urdf_rs::Joint> = joints.iter().map(|&ji| &robot.joints[ji]).collect();
    check_frozen(&chain, &options.frozen)?;
    if let Some(names) = &options.planning_joints {
        check_planning_joints(&chain, names, &options.frozen)?;
    }
    let mut out: Vec<ChainJoint> = Vec::with_capacity(chain.len());
    let mut dof = 0usize;
    for j in &chain {
        let origin =
            pose_to_isometry(&j.origin).ok_or_else(|| invalid(&j.name, ORIGIN_REFUSED.into()))?;
        let (joint_type, motion) = joint_motion(j)?;
        let limits = joint_limits(j, joint_type, options)?;
        let value = joint_value(j, joint_type, limits, options, &mut dof)?;
        let velocity = j.limit.velocity;
        out.push(ChainJoint {
            name: j.name.clone(),
            joint_type,
            origin,
            motion,
            value,
            limits,
            max_velocity: (velocity.is_finite() && velocity > 0.0).then_some(velocity),
        });
    }
    resolve_mimics(&chain, &mut out)?;
    Ok(out)
}

/// The frozen names must all be movable, non-mimic joints of the chain, at finite values.
fn check_frozen(chain: &[&urdf_rs::Joint], frozen: &BTreeMap<String, f64>) -> Result<()> {
    for (name, value) in frozen {
        let refuse = |reason: &str| RobotError::FreezeJoint {
            joint: name.clone(),
            reason: reason.into(),
        };
        let Some(j) = chain.iter().find(|j| &j.name == name) else {
            return Err(refuse("no joint of that name in the chain"));
        };
        if j.joint_type == urdf_rs::JointType::Fixed {
            return Err(refuse("it is a fixed joint"));
        }
        if j.mimic.is_some() {
            return Err(refuse("it is a mimic joint; freeze the joint it follows"));
        }
        if !value.is_finite() {
            return Err(refuse(&format!("value {value} is not finite")));
        }
    }
    Ok(())
}

/// The planning joints asked for must be movable joints of the chain, neither mimic nor frozen.
fn check_planning_joints(
    chain: &[&urdf_rs::Joint],
    names: &[String],
    frozen: &BTreeMap<String, f64>,
) -> Result<()> {
    for name in names {
        let Some(j) = chain.iter().find(|j| &j.name == name) else {
            return Err(RobotError::spec(
                "planning joints",
                format!("no joint `{name}` in the robot"),
            ));
        };
        let reason = if j.joint_type == urdf_rs::JointType::Fixed {
            Some("it is a fixed joint")
        } else if j.mimic.is_some() {
            Some("it is a mimic joint, which follows its leader")
        } else if frozen.contains_key(name) {
            Some("it is also frozen")
        } else {
            None
        };
        if let Some(reason) = reason {
            return Err(RobotError::spec(
                "planning joints",
                format!("`{name}` cannot be planned: {reason}"),
            ));
        }
    }
    Ok(())
}

/// The joint's type and how it moves (its axis, unit length).
fn joint_motion(j: &urdf_rs::Joint) -> Result<(JointType, JointMotion)> {
    let axis = || -> Result<Unit<Vector3<f64>>> {
        let v = Vector3::from(j.axis.xyz.0);
        if !v.iter().all(|c| c.is_finite()) || v.norm() < 1e-12 {
            return Err(invalid(
                &j.name,
                format!("axis {:?} is zero or not finite", j.axis.xyz.0),
            ));
        }
        Ok(Unit::new_normalize(v))
    };
    Ok(match j.joint_type {
        urdf_rs::JointType::Revolute => {
            (JointType::Revolute, JointMotion::Revolute { axis: axis()? })
        }
        urdf_rs::JointType::Continuous => (
            JointType::Continuous,
            JointMotion::Revolute { axis: axis()? },
        ),
        urdf_rs::JointType::Prismatic => (
            JointType::Prismatic,
            JointMotion::Prismatic { axis: axis()? },
        ),
        urdf_rs::JointType::Fixed => (JointType::Fixed, JointMotion::Fixed),
        ref other => {
            return Err(RobotError::UnsupportedJoint {
                joint: j.name.clone(),
                kind: format!("{other:?}").to_lowercase(),
            });
        }
    })
}

/// The joint's limits: exactly the URDF's (an infinite revolute limit becomes a half turn, a
/// continuous joint a whole one), a full turn each way when limits are ignored.
fn joint_limits(
    j: &urdf_rs::Joint,
    joint_type: JointType,
    options: &UrdfOptions,
) -> Result<(f64, f64)> {
    let pi = std::f64::consts::PI;
    match joint_type {
        JointType::Fixed => Ok((0.0, 0.0)),
        JointType::Continuous => Ok((-pi, pi)),
        JointType::Revolute | JointType::Prismatic => {
            let (lo, hi) = (j.limit.lower, j.limit.upper);
            if lo.is_nan() || hi.is_nan() {
                return Err(invalid(&j.name, "limit is NaN".into()));
            }
            if lo > hi {
                return Err(invalid(
                    &j.name,
                    format!("lower limit {lo} is above upper limit {hi}"),
                ));
            }
            // urdf-rs reads a missing `<limit>` as [0, 0]
            if lo == 0.0 && hi == 0.0 && j.mimic.is_none() && !options.frozen.contains_key(&j.name)
            {
                return Err(invalid(
                    &j.name,
                    format!(
                        "a {} joint needs a <limit> with lower < upper (read as [0, 0]); \
                         make it fixed or freeze it",
                        if joint_type == JointType::Revolute {
                            "revolute"
                        } else {
                            "prismatic"
                        }
                    ),
                ));
            }
            if joint_type == JointType::Revolute && options.ignore_limits {
                Ok((-2.0 * pi, 2.0 * pi))
            } else if joint_type == JointType::Revolute {
                Ok((
                    if lo.is_finite() { lo } else { -pi },
                    if hi.is_finite() { hi } else { pi },
                ))
            } else if !lo.is_finite() || !hi.is_finite() {
                Err(invalid(
                    &j.name,
                    "a prismatic joint needs finite limits".into(),
                ))
            } else if !(crate::limits::within_extent(lo) && crate::limits::within_extent(hi)) {
                Err(invalid(
                    &j.name,
                    format!(
                        "limits [{lo}, {hi}] m reach beyond the limit of {} m",
                        crate::limits::MAX_EXTENT
                    ),
                ))
            } else {
                Ok((lo, hi))
            }
        }
    }
}

/// What sets the joint: nothing (fixed; mimic joints are resolved later), a constant (frozen,
/// or held because other joints are planned), or the next degree of freedom (`dof` counts them).
fn joint_value(
    j: &urdf_rs::Joint,
    joint_type: JointType,
    limits: (f64, f64),
    options: &UrdfOptions,
    dof: &mut usize,
) -> Result<JointValue> {
    let held = options
        .planning_joints
        .as_ref()
        .is_some_and(|names| !names.contains(&j.name));
    if joint_type == JointType::Fixed || j.mimic.is_some() {
        return Ok(JointValue::None);
    }
    if held && !options.frozen.contains_key(&j.name) {
        return Ok(JointValue::Constant(0.0f64.clamp(limits.0, limits.1)));
    }
    if let Some(&v) = options.frozen.get(&j.name) {
        if v < limits.0 - 1e-9 || v > limits.1 + 1e-9 {
            return Err(RobotError::FreezeJoint {
                joint: j.name.clone(),
                reason: format!(
                    "value {v} is outside the limits [{}, {}]",
                    limits.0, limits.1
                ),
            });
        }
        return Ok(JointValue::Constant(v));
    }
    *dof += 1;
    Ok(JointValue::Dof(*dof - 1))
}

/// Mimic joints follow a leader in the chain (possibly through other mimic joints): each
/// becomes `multiplier · leader + offset` of the leader's degree of freedom, or a constant.
fn resolve_mimics(chain: &[&urdf_rs::Joint], out: &mut [ChainJoint]) -> Result<()> {
    for (pos, j) in chain.iter().enumerate() {
        if j.mimic.is_none() || out[pos].joint_type == JointType::Fixed {
            continue;
        }
        let (mut multiplier, mut offset) = (1.0f64, 0.0f64);
        let mut cur: &urdf_rs::Joint = j;
        let mut hops = 0;
        let value = loop {
            let Some(m) = cur.mimic.as_ref() else {
                unreachable!("only mimic joints are followed")
            };
            let mul = m.multiplier.unwrap_or(1.0);
            let off = m.offset.unwrap_or(0.0);
            if !mul.is_finite() || !off.is_finite() {
                return Err(invalid(
                    &j.name,
                    "mimic multiplier or offset is not finite".into(),
                ));
            }
            // value = mul * leader + off, composed with what we have so far
            offset += multiplier * off;
            multiplier *= mul;
            let Some(lpos) = chain.iter().position(|k| k.name == m.joint) else {
                return Err(invalid(
                    &j.name,
                    format!("mimics joint `{}`, which is not in the chain", m.joint),
                ));
            };
            let leader = chain[lpos];
            if leader.mimic.is_some() {
                hops += 1;
                if hops > chain.len() {
                    return Err(invalid(&j.name, "mimic joints form a cycle".into()));
                }
                cur = leader;
                continue;
            }
            break match out[lpos].value {
                JointValue::Dof(dof) => JointValue::Mimic {
                    dof,
                    multiplier,
                    offset,
                },
                JointValue::Constant(v) => JointValue::Constant(multiplier * v + offset),
                _ => {
                    return Err(invalid(
                        &j.name,
                        format!("mimics joint `{}`, which does not move", m.joint),
                    ));
                }
            };
        };
        out[pos].value = value;
    }
    Ok(())
}
