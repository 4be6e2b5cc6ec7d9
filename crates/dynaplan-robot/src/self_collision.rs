//! Self-collision: which pairs of the robot's own links are checked, read from and written as
//! SRDF, generated the way MoveIt's setup assistant does, and compiled into a list of shape
//! pairs that a query walks without allocating.
//!
//! An [`AllowedCollisions`] is the set of link pairs whose contact is *allowed* (never checked):
//! SRDF's `<disable_collisions link1=".." link2=".." reason=".."/>`. Every other pair of links
//! that both carry collision shapes is checked at each step of a plan. [`AllowedCollisions::generate`]
//! builds the list from the robot alone:
//!
//! * **Adjacent**: links joined by a joint, where links without collision shapes are passed
//!   through (a flange link between a wrist and a hand makes the two adjacent);
//! * **Default**: links in contact at the default configuration (zero, or the middle of limits
//!   that exclude zero);
//! * **Always**: links in contact in at least [`AllowListConfig::always_fraction`] of the random
//!   samples;
//! * **Never**: links never in contact over [`AllowListConfig::samples`] random configurations
//!   within the limits (a heuristic, as MoveIt's: a pair that collides in a rare corner of the
//!   joint space can be missed with too few samples).
//!
//! A world checks the remaining pairs with precomputed shape pairs ([`SelfCollisionCheck`]) in
//! the same pass that tests the obstacles: each shape is placed once, its link frame and box are
//! kept in buffers reused per thread, and only pairs whose boxes overlap reach the narrow phase.

use std::collections::BTreeMap;
use std::fmt::Write as _;
use std::ops::ControlFlow;
use std::path::Path;

use crate::arm::Arm;
use crate::error::{Result, RobotError};
use crate::geometry::placed::{ExactShape, Frame, PlacedShape};
use crate::geometry::primitives::{Aabb, V3};
use crate::geometry::{axis, narrow};

/// Why a pair of links is allowed to touch (SRDF's `reason` attribute).
#[derive(Debug, Clone, Copy, PartialEq, Eq, PartialOrd, Ord, Hash)]
pub enum DisableReason {
    /// Joined by a joint (through links without shapes).
    Adjacent,
    /// In contact at the default configuration.
    Default,
    /// In contact in (almost) every sample.
    Always,
    /// Never in contact in any sample.
    Never,
    /// Given by the user or a file without a reason MoveIt knows.
    User,
}

impl DisableReason {
    /// The SRDF spelling (MoveIt's).
    pub fn as_str(self) -> &'static str {
        match self {
            DisableReason::Adjacent => "Adjacent",
            DisableReason::Default => "Default",
            DisableReason::Always => "Always",
            DisableReason::Never => "Never",
            DisableReason::User => "User",
        }
    }

    fn parse(s: &str) -> DisableReason {
        match s {
            "Adjacent" => DisableReason::Adjacent,
            "Default" => DisableReason::Default,
            "Always" => DisableReason::Always,
            "Never" => DisableReason::Never,
            _ => DisableReason::User,
        }
    }
}

/// How [`AllowedCollisions::generate`] samples the robot.
#[derive(Debug, Clone, PartialEq)]
pub struct AllowListConfig {
    /// Random configurations sampled within the limits (MoveIt's default density: 10,000).
    pub samples: usize,
    /// Seed of the samples.
    pub seed: u64,
    /// A pair in contact in at least this fraction of the samples is allowed as "Always".
    pub always_fraction: f64,
}

impl Default for AllowListConfig {
    fn default() -> Self {
        AllowListConfig {
            samples: 10_000,
            seed: 0,
            always_fraction: 0.95,
        }
    }
}

/// Link pairs whose contact is allowed, with the reason of each (an SRDF allow list).
#[derive(Debug, Clone, Default, PartialEq)]
pub struct AllowedCollisions {
    /// `(first, second)` with `first < second`, each pair once.
    pairs: BTreeMap<(String, String), DisableReason>,
}

fn ordered(a: &str, b: &str) -> (String, String) {
    if a <= b {
        (a.to_string(), b.to_string())
    } else {
        (b.to_string(), a.to_string())
    }
}

impl AllowedCollisions {
    /// An empty list: every pair of links is checked.
    pub fn new() -> Self {
        Self::default()
    }

    /// Allows links `a` and `b` to touch (keeps the first reason given for a pair).
    pub fn allow(&mut self, a: &str, b: &str, reason: DisableReason) {
        self.pairs.entry(ordered(a, b)).or_insert(reason);
    }

    /// Whether links `a` and `b` may touch.
    pub fn allows(&self, a: &str, b: &str) -> bool {
        self.pairs.contains_key(&ordered(a, b))
    }

    /// The reason links `a` and `b` may touch, if they may.
    pub fn reason(&self, a: &str, b: &str) -> Option<DisableReason> {
        self.pairs.get(&ordered(a, b)).copied()
    }

    /// Number of allowed pairs.
    pub fn len(&self) -> usize {
        self.pairs.len()
    }

    /// Whether no pair is allowed.
    pub fn is_empty(&self) -> bool {
        self.pairs.is_empty()
    }

    /// The allowed pairs with their reasons, in name order.
    pub fn iter(&self) -> impl Iterator<Item = (&str, &str, DisableReason)> {
        self.pairs
            .iter()
            .map(|((a, b), r)| (a.as_str(), b.as_str(), *r))
    }

    /// Reads the `<disable_collisions>` elements of SRDF text (every other element is ignored).
    pub fn from_srdf_str(text: &str) -> Result<Self> {
        let syntax = |reason: String| RobotError::spec("SRDF", reason);
        if crate::urdf::xml_depth(text, crate::urdf::MAX_XML_DEPTH).is_none() {
            return Err(syntax(format!(
                "elements are nested more than {} deep",
                crate::urdf::MAX_XML_DEPTH
            )));
        }
        let doc = roxmltree::Document::parse(text).map_err(|e| syntax(e.to_string()))?;
        let root = doc.root_element();
        if root.tag_name().name() != "robot" {
            return Err(syntax(format!(
                "the root element is <{}>, not <robot>",
                root.tag_name().name()
            )));
        }
        let mut out = AllowedCollisions::new();
        for node in root
            .children()
            .filter(|n| n.is_element() && n.tag_name().name() == "disable_collisions")
        {
            let pos = doc.text_pos_at(node.range().start);
            let attr = |name: &str| {
                node.attribute(name).ok_or_else(|| {
                    syntax(format!(
                        "<disable_collisions> at line {} has no `{name}`",
                        pos.row
                    ))
                })
            };
            let (a, b) = (attr("link1")?, attr("link2")?);
            let reason = node
                .attribute("reason")
                .map_or(DisableReason::User, DisableReason::parse);
            out.allow(a, b, reason);
        }
        Ok(out)
    }

    /// Reads an SRDF file's `<disable_collisions>` elements.
    pub fn load_srdf(path: impl AsRef<Path>) -> Result<Self> {
        let path = path.as_ref();
        let text = crate::limits::read_text(path, crate::limits::MAX_TEXT_BYTES)
            .map_err(|e| RobotError::io(path, e))?;
        Self::from_srdf_str(&text).map_err(|e| match e {
            RobotError::Spec { reason, .. } => {
                RobotError::spec(format!("SRDF {}", path.display()), reason)
            }
            other => other,
        })
    }

    /// The list as SRDF text for robot `robot_name` (MoveIt reads it).
    pub fn to_srdf(&self, robot_name: &str) -> String {
        let mut out = String::from("<?xml version=\"1.0\" ?>\n");
        let _ = writeln!(out, "<robot name=\"{}\">", xml_escape(robot_name));
        for (a, b, reason) in self.iter() {
            let _ = writeln!(
                out,
                "  <disable_collisions link1=\"{}\" link2=\"{}\" reason=\"{}\"/>",
                xml_escape(a),
                xml_escape(b),
                reason.as_str()
            );
        }
        out.push_str("</robot>\n");
        out
    }

    /// Checks that every link the list names is a link of `arm`.
    pub fn check_links(&self, arm: &Arm) -> Result<()> {
        let names = arm.chain().link_names();
        for (a, b, _) in self.iter() {
            for link in [a, b] {
                if !names.iter().any(|n| n == link) {
                    return Err(RobotError::spec(
                        "allowed collisions",
                        format!("link `{link}` is not a link of robot `{}`", arm.name()),
                    ));
                }
            }
        }
        Ok(())
    }

    /// Adjacent links of `arm` only (joined by a joint, through links without shapes).
    pub fn adjacent(arm: &Arm) -> Self {
        let mut out = AllowedCollisions::new();
        let names = arm.chain().link_names();
        for (a, b) in adjacent_links(arm) {
            out.allow(&names[a], &names[b], DisableReason::Adjacent);
        }
        out
    }

    /// Adjacent links and links in contact at the default configuration: what a world checks
    /// when self-collision is turned on without a list.
    pub fn adjacent_and_default(arm: &Arm) -> Self {
        let mut out = Self::adjacent(arm);
        let names = arm.chain().link_names();
        for (a, b) in arm.contacts_unchecked(&arm.default_configuration()) {
            out.allow(&names[a], &names[b], DisableReason::Default);
        }
        out
    }

    /// The automatic allow list of MoveIt's setup assistant: adjacent, default, always and
    /// never-colliding pairs (see the module documentation), from `config.samples` seeded
    /// random configurations within the limits.
    pub fn generate(arm: &Arm, config: &AllowListConfig) -> Self {
        let mut out = Self::adjacent_and_default(arm);
        let names = arm.chain().link_names();
        let links = arm.chain().link_count();
        let with_shapes: Vec<usize> = (0..links)
            .filter(|&l| !arm.link_shapes()[l].is_empty())
            .collect();
        let mut hits = vec![0usize; links * links];
        let mut rng = SplitMix64(config.seed);
        let dofs = arm.chain().dofs();
        let mut q = vec![0.0; dofs.len()];
        for _ in 0..config.samples {
            for (v, d) in q.iter_mut().zip(dofs) {
                *v = d.lower + rng.unit() * (d.upper - d.lower);
            }
            for (a, b) in arm.contacts_unchecked(&q) {
                hits[a * links + b] += 1;
            }
        }
        for (i, &a) in with_shapes.iter().enumerate() {
            for &b in &with_shapes[i + 1..] {
                let n = hits[a * links + b];
                let reason = if n == 0 {
                    DisableReason::Never
                } else if n as f64 >= config.always_fraction * config.samples as f64 {
                    DisableReason::Always
                } else {
                    continue;
                };
                out.allow(&names[a], &names[b], reason);
            }
        }
        out
    }
}

fn xml_escape(s: &str) -> String {
    s.replace('&', "&amp;")
        .replace('<', "&lt;")
        .replace('>', "&gt;")
        .replace('"', "&quot;")
}

/// A small seeded generator (SplitMix64), so that the list depends on nothing but the seed.
struct SplitMix64(u64);

impl SplitMix64 {
    fn next(&mut self) -> u64 {
        self.0 = self.0.wrapping_add(0x9E37_79B9_7F4A_7C15);
        let mut z = self.0;
        z = (z ^ (z >> 30)).wrapping_mul(0xBF58_476D_1CE4_E5B9);
        z = (z ^ (z >> 27)).wrapping_mul(0x94D0_49BB_1331_11EB);
        z ^ (z >> 31)
    }

    /// Uniform in `[0, 1)`.
    fn unit(&mut self) -> f64 {
        (self.next() >> 11) as f64 / (1u64 << 53) as f64
    }
}

/// Pairs `(a, b)`, `a < b`, of links with shapes joined by a joint, where links without shapes
/// are passed through towards the root.
fn adjacent_links(arm: &Arm) -> Vec<(usize, usize)> {
    let chain = arm.chain();
    let shapes = arm.link_shapes();
    let mut out = Vec::new();
    for link in 1..chain.link_count() {
        if shapes[link].is_empty() {
            continue;
        }
        // the nearest ancestor with shapes
        let mut parent = chain.parent_link(link - 1);
        while parent != 0 && shapes[parent].is_empty() {
            parent = chain.parent_link(parent - 1);
        }
        if !shapes[parent].is_empty() {
            out.push((parent.min(link), parent.max(link)));
        }
    }
    out
}

thread_local! {
    /// Link frames and shape boxes of one self-collision query (plain data, reused per thread).
    static SCRATCH: std::cell::RefCell<(Vec<Frame>, Vec<Aabb>)> =
        const { std::cell::RefCell::new((Vec::new(), Vec::new())) };
}

/// What the pair tests of one query hand the next: the pairs left open (scratch space) and the
/// direction that last separated each pair.
#[derive(Debug, Default)]
pub(crate) struct PairScratch {
    open: Vec<u32>,
    axes: Vec<Option<V3>>,
}

/// The shape pairs a world tests for self-collision, compiled from an arm and its allow list.
#[derive(Debug, Clone)]
pub struct SelfCollisionCheck {
    /// `(shape a, shape b)` indices into the arm's placement order.
    pairs: Vec<(u32, u32)>,
    /// The link of every shape.
    shape_link: Vec<u32>,
    /// Link pairs checked.
    link_pairs: usize,
}

impl SelfCollisionCheck {
    /// The pairs of `arm`'s links (link indices, each once) whose checked shapes touch at `q`
    /// (valid, root at `base`): what a report of a self-collision names.
    pub(crate) fn touching_links(&self, arm: &Arm, q: &[f64], base: &Frame) -> Vec<(usize, usize)> {
        let placed = arm.placed_shapes(q, base);
        let mut out: Vec<(usize, usize)> = self
            .pairs
            .iter()
            .filter(|&&(a, b)| narrow::intersects(&placed[a as usize].1, &placed[b as usize].1))
            .map(|&(a, b)| {
                (
                    self.shape_link[a as usize] as usize,
                    self.shape_link[b as usize] as usize,
                )
            })
            .collect();
        out.dedup();
        out
    }

    /// The pairs of `arm`'s links (both with shapes, not allowed by `allowed`) to check.
    pub fn new(arm: &Arm, allowed: &AllowedCollisions) -> Result<Self> {
        allowed.check_links(arm)?;
        let names = arm.chain().link_names();
        let shape_link: Vec<u32> = arm.shape_links().iter().map(|&l| l as u32).collect();
        let links = arm.chain().link_count();
        let mut pairs = Vec::new();
        let mut link_pairs = 0;
        for a in 0..links {
            for b in a + 1..links {
                if arm.link_shapes()[a].is_empty()
                    || arm.link_shapes()[b].is_empty()
                    || allowed.allows(&names[a], &names[b])
                {
                    continue;
                }
                link_pairs += 1;
                for sa in arm.link_shape_range(a) {
                    for sb in arm.link_shape_range(b) {
                        pairs.push((sa as u32, sb as u32));
                    }
                }
            }
        }
        Ok(SelfCollisionCheck {
            pairs,
            shape_link,
            link_pairs,
        })
    }

    /// Number of link pairs checked.
    pub fn link_pairs(&self) -> usize {
        self.link_pairs
    }

    /// Number of shape pairs checked.
    pub fn shape_pairs(&self) -> usize {
        self.pairs.len()
    }

    /// Whether the placed shapes of an arm (every shape, in its placement order) touch each
    /// other in a checked pair: the answer of [`SelfCollisionCheck::collides`] without
    /// obstacles, each pair settled by its boxes and bounds first, then the open ones against
    /// the axis that separated them last time (kept in `scratch` from one pose to the next),
    /// then by parry.
    pub(crate) fn collides_among(
        &self,
        placed: &[(usize, PlacedShape<&ExactShape>)],
        scratch: &mut PairScratch,
    ) -> bool {
        let PairScratch { open, axes } = scratch;
        if axes.len() < self.pairs.len() {
            axes.resize(self.pairs.len(), None);
        }
        open.clear();
        let settled = self.pairs.iter().enumerate().any(|(i, &(a, b))| {
            let (pa, pb) = (&placed[a as usize].1, &placed[b as usize].1);
            pa.aabb.overlaps(&pb.aabb)
                && narrow::settle(pa, pb, 0.0).unwrap_or_else(|| {
                    open.push(i as u32);
                    false
                })
        });
        settled
            || open.iter().any(|&i| {
                let (a, b) = self.pairs[i as usize];
                let (pa, pb) = (&placed[a as usize].1, &placed[b as usize].1);
                let axis = &mut axes[i as usize];
                if let Some(d) = axis
                    && axis::separates(pa, pb, d, axis::OVERLAP_PROOF)
                {
                    return false;
                }
                if let Some(d) = axis::guess(pa, pb)
                    && axis::separates(pa, pb, &d, axis::OVERLAP_PROOF)
                {
                    *axis = Some(d);
                    return false;
                }
                match narrow::gjk_intersects(pa, pb) {
                    Some((hit, d)) => {
                        *axis = d;
                        hit
                    }
                    None => narrow::exact(pa, pb, 0.0),
                }
            })
    }

    /// Whether `arm` at `q` (valid, root at `base`) touches an obstacle or itself: every shape
    /// is placed once, those of links `from_link..` are handed to `hits_obstacle` with their link
    /// (the first hit
    /// ends the query), and the checked pairs reuse the placements' boxes and link frames.
    pub(crate) fn collides<'a>(
        &self,
        arm: &'a Arm,
        q: &[f64],
        base: &Frame,
        from_link: usize,
        mut hits_obstacle: impl FnMut(usize, &PlacedShape<&'a ExactShape>) -> bool,
    ) -> bool {
        let local = arm.local_shapes();
        let mut run = |frames: &mut Vec<Frame>, boxes: &mut Vec<Aabb>| {
            frames.clear();
            boxes.clear();
            let hit = arm.for_each_link_frame(q, base, |link, frame| {
                frames.push(*frame);
                for shape in &local[arm.link_shape_range(link)] {
                    let placed = shape.place(frame);
                    if link >= from_link && hits_obstacle(link, &placed) {
                        return ControlFlow::Break(());
                    }
                    boxes.push(placed.aabb);
                }
                ControlFlow::Continue(())
            });
            if hit.is_break() {
                return true;
            }
            self.pairs.iter().any(|&(a, b)| {
                let (a, b) = (a as usize, b as usize);
                boxes[a].overlaps(&boxes[b]) && {
                    let pa = local[a].place(&frames[self.shape_link[a] as usize]);
                    let pb = local[b].place(&frames[self.shape_link[b] as usize]);
                    narrow::intersects(&pa, &pb)
                }
            })
        };
        SCRATCH.with(|cell| match cell.try_borrow_mut() {
            Ok(mut scratch) => {
                let (frames, boxes) = &mut *scratch;
                run(frames, boxes)
            }
            Err(_) => run(&mut Vec::new(), &mut Vec::new()),
        })
    }
}
