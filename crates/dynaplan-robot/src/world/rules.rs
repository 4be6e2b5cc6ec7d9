//! Per-obstacle collision rules: a clearance of an obstacle's own (on top of the world's), and
//! contacts allowed between named ego links and static obstacles (a robot's base on the table it
//! is bolted to, as MoveIt's allowed-collision matrix allows it).
//!
//! Every query of the world reads the rule of each pair it tests through [`PairRules`]: `None`
//! when the pair is not tested, else the distance the two shapes must keep.

/// One obstacle of a world, for rules and reports.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Hash, serde::Serialize, serde::Deserialize)]
#[serde(rename_all = "snake_case")]
pub enum ObstacleId {
    /// Obstacle arm `i`.
    Arm(usize),
    /// Static cuboid `i`.
    Cuboid(usize),
    /// Rigid shape `i` (static or moving), in the order given.
    Shape(usize),
}

/// What the queries read of the rules, precomputed when the world is built.
#[derive(Debug, Clone, Default)]
pub(crate) struct PairRules {
    /// Whether any obstacle has a clearance of its own or any contact is allowed (else the
    /// world's clearance holds for every pair, and the fast paths need no rule).
    pub(crate) active: bool,
    /// The obstacle of each static shape (the statics' order: cuboids, then static shapes).
    pub(crate) static_ids: Vec<ObstacleId>,
    /// The clearance to keep from each static shape (the world's plus its own).
    pub(crate) static_clearance: Vec<f32>,
    /// The ego links allowed to touch each static shape.
    pub(crate) static_allowed: Vec<Vec<usize>>,
    /// The obstacle of each mover (the arms, then the moving shapes).
    pub(crate) mover_ids: Vec<ObstacleId>,
    /// The clearance to keep from each shape of a slice (the world's plus its mover's own).
    pub(crate) slice_clearance: Vec<f32>,
    /// The mover and link of each shape of a slice.
    pub(crate) slice_owner: Vec<(usize, usize)>,
    /// The largest clearance of any pair.
    pub(crate) widest: f32,
}

impl PairRules {
    /// The clearance ego link `link` keeps from static shape `i`, `None` if their contact is
    /// allowed.
    #[inline]
    pub(crate) fn static_rule(&self, link: usize, i: usize) -> Option<f32> {
        if self.static_allowed[i].contains(&link) {
            None
        } else {
            Some(self.static_clearance[i])
        }
    }
}
