//! An arm: its kinematic chain, its link collision shapes, and the compiled `f32` model that
//! places every shape in the world for a configuration without allocating.

use std::ops::ControlFlow;
use std::path::{Path, PathBuf};

use nalgebra::{Isometry3, Vector3};
use std::sync::Arc;

use crate::chain::{JointMotion, JointValue, KinematicChain};
use crate::error::Result;
use crate::geometry::LinkShape;
use crate::geometry::narrow;
use crate::geometry::placed::{ExactShape, Frame, LocalShape, PlacedShape};
use crate::geometry::primitives::{M3, V3};
use crate::motion_bound::MotionBounds;

/// How a compiled joint moves its child.
#[derive(Clone, Copy)]
enum FastMotion {
    Fixed,
    /// `origin.rot · R(θ) = origin.rot + sin θ · b + (1 − cos θ) · c` (Rodrigues).
    Revolute {
        b: M3,
        c: M3,
    },
    Prismatic {
        axis: V3,
    },
}

#[derive(Clone, Copy)]
struct FastJoint {
    origin: Frame,
    motion: FastMotion,
    value: JointValue,
    /// The parent link (the child is the joint's index + 1).
    parent: usize,
}

thread_local! {
    /// Link frames of a branching arm during one placement (plain data, reused per thread).
    static TREE_FRAMES: std::cell::RefCell<Vec<Frame>> = const { std::cell::RefCell::new(Vec::new()) };
}

impl FastJoint {
    #[inline]
    fn child_frame(&self, parent: &Frame, q: &[f64]) -> Frame {
        let value = match self.value {
            JointValue::None => 0.0,
            JointValue::Dof(i) => q[i],
            JointValue::Constant(v) => v,
            JointValue::Mimic {
                dof,
                multiplier,
                offset,
            } => multiplier * q[dof] + offset,
        } as f32;
        let local = match self.motion {
            FastMotion::Fixed => self.origin,
            FastMotion::Revolute { b, c } => {
                let (s, cos) = value.sin_cos();
                Frame {
                    rot: self.origin.rot + b * s + c * (1.0 - cos),
                    pos: self.origin.pos,
                }
            }
            FastMotion::Prismatic { axis } => Frame {
                rot: self.origin.rot,
                pos: self.origin.pos + self.origin.rot * axis * value,
            },
        };
        parent.then(&local)
    }
}

fn cross_matrix(a: &Vector3<f64>) -> M3 {
    let a = a.cast::<f32>();
    M3::new(0.0, -a.z, a.y, a.z, 0.0, -a.x, -a.y, a.x, 0.0)
}

/// A robot arm: kinematic chain plus per-link collision shapes.
#[derive(Clone)]
pub struct Arm {
    name: String,
    chain: KinematicChain,
    link_shapes: Vec<Vec<LinkShape>>,
    source: Option<PathBuf>,
    joints: Vec<FastJoint>,
    local: Vec<LocalShape>,
    /// For link `i`, its compiled shapes are `local[shape_start[i]..shape_start[i + 1]]`.
    shape_start: Vec<usize>,
    bounds: MotionBounds,
    /// Whether joint `i` joins links `i` and `i + 1` throughout (no branch).
    serial: bool,
}

impl std::fmt::Debug for Arm {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        f.debug_struct("Arm")
            .field("name", &self.name)
            .field("dof", &self.chain.dof())
            .field("links", &self.chain.link_names())
            .field("shapes", &self.local.len())
            .finish()
    }
}

impl Arm {
    /// Builds an arm from a chain and one list of collision shapes per chain link.
    pub fn new(name: String, chain: KinematicChain, link_shapes: Vec<Vec<LinkShape>>) -> Arm {
        assert_eq!(
            link_shapes.len(),
            chain.link_count(),
            "one shape list per link"
        );
        let joints = chain
            .joints()
            .iter()
            .map(|j| {
                let origin = Frame::from_isometry(&j.origin);
                let motion = match j.motion {
                    JointMotion::Fixed => FastMotion::Fixed,
                    JointMotion::Revolute { axis } => {
                        let k = cross_matrix(&axis);
                        FastMotion::Revolute {
                            b: origin.rot * k,
                            c: origin.rot * k * k,
                        }
                    }
                    JointMotion::Prismatic { axis } => FastMotion::Prismatic {
                        axis: axis.into_inner().cast::<f32>(),
                    },
                };
                let motion = match (motion, j.value) {
                    // a frozen joint is a fixed joint at its value
                    (FastMotion::Fixed, _) | (_, JointValue::Constant(_)) => {
                        let fixed = Frame::from_isometry(&j.transform(j.resolve(&[])));
                        return FastJoint {
                            origin: fixed,
                            motion: FastMotion::Fixed,
                            value: JointValue::None,
                            parent: 0,
                        };
                    }
                    (m, _) => m,
                };
                FastJoint {
                    origin,
                    motion,
                    value: j.value,
                    parent: 0,
                }
            })
            .enumerate()
            .map(|(i, j)| FastJoint {
                parent: chain.parent_link(i),
                ..j
            })
            .collect();
        let serial = chain.is_serial();
        let mut local = Vec::new();
        let mut shape_start = vec![0];
        for shapes in &link_shapes {
            local.extend(shapes.iter().map(LocalShape::compile));
            shape_start.push(local.len());
        }
        let bounds = MotionBounds::new(&chain, &link_shapes);
        Arm {
            name,
            chain,
            link_shapes,
            source: None,
            joints,
            local,
            shape_start,
            bounds,
            serial,
        }
    }

    /// The link of each collision shape, in placement order (the order of
    /// [`Arm::shape_count`] shapes everywhere shapes are placed).
    pub fn shape_links(&self) -> Vec<usize> {
        self.shape_start
            .windows(2)
            .enumerate()
            .flat_map(|(link, w)| std::iter::repeat_n(link, w[1] - w[0]))
            .collect()
    }

    /// Bounds on how far each link's points move per unit of joint motion (the continuous-time
    /// model's conservative advancement).
    pub fn motion_bounds(&self) -> &MotionBounds {
        &self.bounds
    }

    pub(crate) fn set_source(&mut self, path: PathBuf) {
        self.source = Some(path);
    }

    /// The URDF file the arm was loaded from, if any.
    pub fn source(&self) -> Option<&Path> {
        self.source.as_deref()
    }

    /// The robot's name (`<robot name>`).
    pub fn name(&self) -> &str {
        &self.name
    }

    /// The kinematic chain.
    pub fn chain(&self) -> &KinematicChain {
        &self.chain
    }

    /// Number of degrees of freedom.
    pub fn dof(&self) -> usize {
        self.chain.dof()
    }

    /// Collision shapes of each chain link, in link order.
    pub fn link_shapes(&self) -> &[Vec<LinkShape>] {
        &self.link_shapes
    }

    /// Total number of collision shapes.
    pub fn shape_count(&self) -> usize {
        self.local.len()
    }

    /// Forward kinematics in `f64` (see [`KinematicChain::forward_kinematics`]).
    pub fn forward_kinematics(
        &self,
        q: &[f64],
        base: &Isometry3<f64>,
    ) -> Result<Vec<Isometry3<f64>>> {
        self.chain.forward_kinematics(q, base)
    }

    /// Calls `f(link_index, frame)` for every link in link order (`f32` fast path, `q` must be
    /// valid). Stops early when `f` breaks. No allocation (a branching arm keeps its frames in a
    /// buffer reused per thread).
    #[inline]
    pub(crate) fn for_each_link_frame(
        &self,
        q: &[f64],
        base: &Frame,
        mut f: impl FnMut(usize, &Frame) -> ControlFlow<()>,
    ) -> ControlFlow<()> {
        if self.serial {
            let mut frame = *base;
            f(0, &frame)?;
            for (i, j) in self.joints.iter().enumerate() {
                frame = j.child_frame(&frame, q);
                f(i + 1, &frame)?;
            }
            return ControlFlow::Continue(());
        }
        let walk = |frames: &mut Vec<Frame>,
                    f: &mut dyn FnMut(usize, &Frame) -> ControlFlow<()>| {
            frames.clear();
            frames.push(*base);
            f(0, base)?;
            for (i, j) in self.joints.iter().enumerate() {
                let frame = j.child_frame(&frames[j.parent], q);
                frames.push(frame);
                f(i + 1, &frame)?;
            }
            ControlFlow::Continue(())
        };
        TREE_FRAMES.with(|buffer| match buffer.try_borrow_mut() {
            Ok(mut frames) => walk(&mut frames, &mut f),
            // a placement inside another one's callback: a buffer of its own
            Err(_) => walk(&mut Vec::with_capacity(self.joints.len() + 1), &mut f),
        })
    }

    /// Calls `f(link_index, shape)` for every collision shape of links `from_link..` placed at
    /// `q` (fast path, `q` must be valid), base side first. Stops early when `f` breaks. No
    /// allocation.
    #[inline]
    pub(crate) fn for_each_placed_shape<'a>(
        &'a self,
        q: &[f64],
        base: &Frame,
        from_link: usize,
        mut f: impl FnMut(usize, PlacedShape<&'a ExactShape>) -> ControlFlow<()>,
    ) -> ControlFlow<()> {
        self.for_each_shape_frame(q, base, from_link, |link, shape, frame| {
            f(link, shape.place(frame))
        })
    }

    /// Calls `f(link_index, shape, link_frame)` for every collision shape of links
    /// `from_link..` at `q`, unplaced (the caller places the ones it needs). Stops early when
    /// `f` breaks.
    #[inline]
    pub(crate) fn for_each_shape_frame<'a>(
        &'a self,
        q: &[f64],
        base: &Frame,
        from_link: usize,
        mut f: impl FnMut(usize, &'a LocalShape, &Frame) -> ControlFlow<()>,
    ) -> ControlFlow<()> {
        self.for_each_link_frame(q, base, |link, frame| {
            if link >= from_link {
                for shape in &self.local[self.shape_start[link]..self.shape_start[link + 1]] {
                    f(link, shape, frame)?;
                }
            }
            ControlFlow::Continue(())
        })
    }

    /// All collision shapes placed at `q` with their link index (allocates; for distance queries).
    pub(crate) fn placed_shapes(
        &self,
        q: &[f64],
        base: &Frame,
    ) -> Vec<(usize, PlacedShape<&ExactShape>)> {
        let mut out = Vec::with_capacity(self.local.len());
        self.place_shapes_into(q, base, &mut out);
        out
    }

    /// [`Arm::placed_shapes`] into `out` (cleared first), reusing its allocation.
    pub(crate) fn place_shapes_into<'a>(
        &'a self,
        q: &[f64],
        base: &Frame,
        out: &mut Vec<(usize, PlacedShape<&'a ExactShape>)>,
    ) {
        out.clear();
        let _ = self.for_each_placed_shape(q, base, 0, |link, s| {
            out.push((link, s));
            ControlFlow::Continue(())
        });
    }

    /// All collision shapes placed at `q`, holding shared handles on their parry parts (for
    /// shapes precomputed once and kept, such as obstacle timelines).
    pub(crate) fn placed_shapes_owned(
        &self,
        q: &[f64],
        base: &Frame,
    ) -> Vec<PlacedShape<Arc<ExactShape>>> {
        let mut out = Vec::with_capacity(self.local.len());
        let _ = self.for_each_link_frame(q, base, |link, frame| {
            out.extend(
                self.local[self.shape_start[link]..self.shape_start[link + 1]]
                    .iter()
                    .map(|s| s.place_owned(frame)),
            );
            ControlFlow::Continue(())
        });
        out
    }

    /// The first link whose pose depends on the configuration: links before it never move
    /// relative to the base.
    pub(crate) fn first_moving_link(&self) -> usize {
        self.joints
            .iter()
            .position(|j| !matches!(j.value, JointValue::None))
            .map_or(self.joints.len() + 1, |i| i + 1)
    }

    /// World positions of the non-root link origins at `q`, appended to `out` as `f32` triples
    /// (the obstacle token of the learned planner).
    pub(crate) fn link_origins_into(&self, q: &[f64], base: &Frame, out: &mut Vec<f32>) {
        let _ = self.for_each_link_frame(q, base, |link, frame| {
            if link > 0 {
                out.extend_from_slice(&[frame.pos.x, frame.pos.y, frame.pos.z]);
            }
            ControlFlow::Continue(())
        });
    }

    /// Size of this arm's obstacle token: 3 `f32` values (a world position) per non-root link.
    pub fn token_size(&self) -> usize {
        3 * (self.chain.link_count() - 1)
    }

    /// Minimum distance between any shape of this arm at (`base`, `q`) and any shape of
    /// `other` at (`other_base`, `other_q`); zero when they touch or overlap.
    pub fn distance_to_arm(
        &self,
        base: &Isometry3<f64>,
        q: &[f64],
        other: &Arm,
        other_base: &Isometry3<f64>,
        other_q: &[f64],
    ) -> Result<f64> {
        let (mine, theirs) = self.placed_with(base, q, other, other_base, other_q)?;
        let mut best = f32::INFINITY;
        for (_, a) in &mine {
            for (_, b) in &theirs {
                best = best.min(narrow::distance(a, b));
            }
        }
        Ok(best as f64)
    }

    /// Whether any shape of this arm at (`base`, `q`) touches any shape of `other` at
    /// (`other_base`, `other_q`), by the narrow phase the world's collision checks use.
    pub fn intersects_arm(
        &self,
        base: &Isometry3<f64>,
        q: &[f64],
        other: &Arm,
        other_base: &Isometry3<f64>,
        other_q: &[f64],
    ) -> Result<bool> {
        let (mine, theirs) = self.placed_with(base, q, other, other_base, other_q)?;
        Ok(mine.iter().any(|(_, a)| {
            theirs
                .iter()
                .any(|(_, b)| a.aabb.overlaps(&b.aabb) && narrow::intersects(a, b))
        }))
    }

    /// This arm's shapes and `other`'s, each placed at its base and (validated) configuration.
    #[allow(clippy::type_complexity)]
    fn placed_with<'a>(
        &'a self,
        base: &Isometry3<f64>,
        q: &[f64],
        other: &'a Arm,
        other_base: &Isometry3<f64>,
        other_q: &[f64],
    ) -> Result<(
        Vec<(usize, PlacedShape<&'a ExactShape>)>,
        Vec<(usize, PlacedShape<&'a ExactShape>)>,
    )> {
        self.chain.validate(q)?;
        other.chain.validate(other_q)?;
        Ok((
            self.placed_shapes(q, &Frame::from_isometry(base)),
            other.placed_shapes(other_q, &Frame::from_isometry(other_base)),
        ))
    }

    /// The default configuration: zero for every degree of freedom whose limits hold it, else
    /// the middle of its limits.
    pub fn default_configuration(&self) -> Vec<f64> {
        self.chain
            .dofs()
            .iter()
            .map(|d| {
                if d.lower <= 0.0 && 0.0 <= d.upper {
                    0.0
                } else {
                    0.5 * (d.lower + d.upper)
                }
            })
            .collect()
    }

    /// Every pair `(a, b)`, `a < b`, of this arm's links whose shapes touch at `q` (root at the
    /// identity), by testing every pair of shapes: adjacent links included, no allow list.
    pub fn self_contacts(&self, q: &[f64]) -> Result<Vec<(usize, usize)>> {
        self.chain.validate(q)?;
        Ok(self.contacts_unchecked(q))
    }

    /// [`Arm::self_contacts`] for a `q` already validated.
    pub(crate) fn contacts_unchecked(&self, q: &[f64]) -> Vec<(usize, usize)> {
        let placed = self.placed_shapes(q, &Frame::IDENTITY);
        let mut out = Vec::new();
        for (i, (la, a)) in placed.iter().enumerate() {
            for (lb, b) in &placed[i + 1..] {
                if la != lb && a.aabb.overlaps(&b.aabb) && narrow::intersects(a, b) {
                    let pair = (*la.min(lb), *la.max(lb));
                    if !out.contains(&pair) {
                        out.push(pair);
                    }
                }
            }
        }
        out.sort_unstable();
        out
    }

    /// The compiled shapes in placement order.
    pub(crate) fn local_shapes(&self) -> &[LocalShape] {
        &self.local
    }

    /// The indices (in placement order) of link `link`'s shapes.
    pub(crate) fn link_shape_range(&self, link: usize) -> std::ops::Range<usize> {
        self.shape_start[link]..self.shape_start[link + 1]
    }
}
