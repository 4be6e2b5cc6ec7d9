//! Counters of collision checks and edge checks: cheap, resettable, exact under concurrent use.

use std::sync::atomic::{AtomicU64, Ordering};

/// A snapshot of the counters.
#[derive(Debug, Clone, Copy, Default, PartialEq, Eq, serde::Serialize, serde::Deserialize)]
pub struct CheckCounts {
    /// Configuration-time queries: one per pose checked against the world at one time step.
    pub collision_checks: u64,
    /// Motion validations (an edge or a wait), each of which also counts its poses.
    pub edge_checks: u64,
}

impl CheckCounts {
    /// The counts accumulated since `earlier` (saturating at zero after a reset).
    pub fn since(&self, earlier: &CheckCounts) -> CheckCounts {
        CheckCounts {
            collision_checks: self
                .collision_checks
                .saturating_sub(earlier.collision_checks),
            edge_checks: self.edge_checks.saturating_sub(earlier.edge_checks),
        }
    }
}

impl std::ops::Add for CheckCounts {
    type Output = CheckCounts;
    fn add(self, rhs: CheckCounts) -> CheckCounts {
        CheckCounts {
            collision_checks: self.collision_checks + rhs.collision_checks,
            edge_checks: self.edge_checks + rhs.edge_checks,
        }
    }
}

/// Atomic counters of checks. Increments are relaxed atomics: exact totals from any number of
/// threads at the cost of one uncontended atomic add per query.
#[derive(Debug, Default)]
pub struct CheckCounters {
    collision_checks: AtomicU64,
    edge_checks: AtomicU64,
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

    /// Adds one edge check.
    #[inline]
    pub fn add_edge_check(&self) {
        self.edge_checks.fetch_add(1, Ordering::Relaxed);
    }

    /// The current counts.
    pub fn snapshot(&self) -> CheckCounts {
        CheckCounts {
            collision_checks: self.collision_checks.load(Ordering::Relaxed),
            edge_checks: self.edge_checks.load(Ordering::Relaxed),
        }
    }

    /// Sets both counters back to zero and returns what they held.
    pub fn reset(&self) -> CheckCounts {
        CheckCounts {
            collision_checks: self.collision_checks.swap(0, Ordering::Relaxed),
            edge_checks: self.edge_checks.swap(0, Ordering::Relaxed),
        }
    }
}
