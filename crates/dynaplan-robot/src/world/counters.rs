//! Counters of collision checks, edge checks and the paper's unit: cheap, resettable, exact
//! under concurrent use.

use std::sync::atomic::{AtomicU64, Ordering};

/// A snapshot of the counters.
#[derive(Debug, Clone, Copy, Default, PartialEq, Eq, serde::Serialize, serde::Deserialize)]
pub struct CheckCounts {
    /// Configuration-time queries: one per pose checked against the world at one time step.
    pub collision_checks: u64,
    /// Motion validations (an edge or a wait), each of which also counts its poses.
    pub edge_checks: u64,
    /// The paper's unit for the learned planner and Dijkstra-H: `1 + ⌊d / 0.5⌋` per motion
    /// validation, `d` the motion's joint-space length (a wait: 1).
    #[serde(default)]
    pub paper_checks: u64,
    /// Step intervals the continuous-time model certified or rejected (zero in the discrete
    /// model).
    #[serde(default)]
    pub interval_checks: u64,
    /// Distance evaluations of the continuous-time model: one per advancement step of an
    /// interval check that its broad phase did not settle (both arms placed, the open shape
    /// pairs' distances bounded).
    #[serde(default)]
    pub distance_queries: u64,
}

/// The paper's collision-check count of one motion of joint-space length `distance`:
/// `1 + ⌊distance / 0.5⌋` (the reference's count per edge attempt).
pub fn paper_check_units(distance: f64) -> u64 {
    1 + (distance / 0.5).floor().max(0.0) as u64
}

impl CheckCounts {
    /// The counts accumulated since `earlier` (saturating at zero after a reset).
    pub fn since(&self, earlier: &CheckCounts) -> CheckCounts {
        CheckCounts {
            collision_checks: self
                .collision_checks
                .saturating_sub(earlier.collision_checks),
            edge_checks: self.edge_checks.saturating_sub(earlier.edge_checks),
            paper_checks: self.paper_checks.saturating_sub(earlier.paper_checks),
            interval_checks: self.interval_checks.saturating_sub(earlier.interval_checks),
            distance_queries: self
                .distance_queries
                .saturating_sub(earlier.distance_queries),
        }
    }
}

impl std::ops::Add for CheckCounts {
    type Output = CheckCounts;
    fn add(self, rhs: CheckCounts) -> CheckCounts {
        CheckCounts {
            collision_checks: self.collision_checks + rhs.collision_checks,
            edge_checks: self.edge_checks + rhs.edge_checks,
            paper_checks: self.paper_checks + rhs.paper_checks,
            interval_checks: self.interval_checks + rhs.interval_checks,
            distance_queries: self.distance_queries + rhs.distance_queries,
        }
    }
}

/// Atomic counters of checks. Increments are relaxed atomics: exact totals from any number of
/// threads at the cost of one uncontended atomic add per query.
#[derive(Debug, Default)]
pub struct CheckCounters {
    collision_checks: AtomicU64,
    edge_checks: AtomicU64,
    paper_checks: AtomicU64,
    interval_checks: AtomicU64,
    distance_queries: AtomicU64,
}

impl CheckCounters {
    /// Fresh counters at zero.
    pub fn new() -> Self {
        Self::default()
    }

    /// Adds `n` collision checks.
    #[inline]
    pub fn add_collision_checks(&self, n: u64) {
        self.collision_checks.fetch_add(n, Ordering::Relaxed);
    }

    /// Adds one edge check of a motion `distance` long in joint space (a wait: 0).
    #[inline]
    pub fn add_edge_check(&self, distance: f64) {
        self.edge_checks.fetch_add(1, Ordering::Relaxed);
        self.paper_checks
            .fetch_add(paper_check_units(distance), Ordering::Relaxed);
    }

    /// Adds one interval check (continuous-time model).
    #[inline]
    pub fn add_interval_check(&self) {
        self.interval_checks.fetch_add(1, Ordering::Relaxed);
    }

    /// Adds one distance query (continuous-time model).
    #[inline]
    pub fn add_distance_query(&self) {
        self.distance_queries.fetch_add(1, Ordering::Relaxed);
    }

    /// The current counts.
    pub fn snapshot(&self) -> CheckCounts {
        CheckCounts {
            collision_checks: self.collision_checks.load(Ordering::Relaxed),
            edge_checks: self.edge_checks.load(Ordering::Relaxed),
            paper_checks: self.paper_checks.load(Ordering::Relaxed),
            interval_checks: self.interval_checks.load(Ordering::Relaxed),
            distance_queries: self.distance_queries.load(Ordering::Relaxed),
        }
    }

    /// Sets the counters back to zero and returns what they held.
    pub fn reset(&self) -> CheckCounts {
        CheckCounts {
            collision_checks: self.collision_checks.swap(0, Ordering::Relaxed),
            edge_checks: self.edge_checks.swap(0, Ordering::Relaxed),
            paper_checks: self.paper_checks.swap(0, Ordering::Relaxed),
            interval_checks: self.interval_checks.swap(0, Ordering::Relaxed),
            distance_queries: self.distance_queries.swap(0, Ordering::Relaxed),
        }
    }
}
