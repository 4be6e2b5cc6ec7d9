//! Safe intervals: the maximal runs of time steps during which a vertex is collision-free.
//!
//! Obstacles move during steps `0..T` and hold their last pose afterwards, so a vertex free at
//! `T − 1` stays free forever: its last interval is open-ended. Computing the intervals of `N`
//! vertices costs `N · T` collision checks (fewer when planning starts after step 0). In the
//! continuous-time model a run also needs the vertex free *between* its consecutive steps, so a
//! wait that the obstacles sweep through between two steps splits it.

use dynaplan_core::{CollisionChecker, Roadmap, RobotError};

/// Marks an interval that never ends.
pub const FOREVER: usize = usize::MAX;

/// A run of collision-free steps `[start, end]` (both included; `end == FOREVER` when open).
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub struct Interval {
    /// First free step.
    pub start: usize,
    /// Last free step, or [`FOREVER`].
    pub end: usize,
}

impl Interval {
    /// Whether step `t` lies in the interval.
    pub fn contains(&self, t: usize) -> bool {
        self.start <= t && t <= self.end
    }
}

/// The safe intervals of every vertex of a roadmap.
#[derive(Debug, Clone, PartialEq, Eq)]
pub struct SafeIntervals {
    offsets: Vec<usize>,
    intervals: Vec<Interval>,
}

impl SafeIntervals {
    /// Computes the intervals of every vertex from step `from` on (steps before `from` are
    /// treated as occupied), checking each vertex at each step `from..T`.
    pub fn compute(
        roadmap: &Roadmap,
        checker: &dyn CollisionChecker,
        from: usize,
    ) -> Result<SafeIntervals, RobotError> {
        let horizon = checker.horizon();
        let first = from.min(horizon.saturating_sub(1));
        let mut offsets = Vec::with_capacity(roadmap.len() + 1);
        let mut intervals = Vec::new();
        offsets.push(0);
        let mut free_at = Vec::with_capacity(horizon - first);
        let (mut waits, mut wait_free) = (Vec::new(), Vec::new());
        for v in 0..roadmap.len() as u32 {
            let q = roadmap.vertex(v);
            // the vertex at every step at once (the world places the ego once for them all)
            checker.free_steps(q, first..horizon, &mut free_at)?;
            // staying from t − 1 to t must be free between the steps too (continuous model),
            // asked where a run is open at t − 1 and the vertex is free at t
            waits.clear();
            waits.extend(
                (first..horizon.saturating_sub(1))
                    .filter(|&t| free_at[t - first] && free_at[t + 1 - first]),
            );
            checker.free_waiting(q, &waits, &mut wait_free)?;
            let mut between = waits.iter().zip(&wait_free);
            let mut open: Option<usize> = None;
            for (t, &free) in (first..horizon).zip(&free_at) {
                // where staying is not free between the steps, the run ends at t − 1 and a new
                // one may start at t
                if let Some(s) = open
                    && (!free || !between.next().is_some_and(|(_, ok)| *ok))
                {
                    intervals.push(Interval {
                        start: s,
                        end: t - 1,
                    });
                    open = None;
                }
                if free && open.is_none() {
                    open = Some(t.max(from));
                }
            }
            if let Some(s) = open {
                intervals.push(Interval {
                    start: s,
                    end: FOREVER,
                });
            }
            offsets.push(intervals.len());
        }
        Ok(SafeIntervals { offsets, intervals })
    }

    /// The intervals of vertex `v`, in time order.
    pub fn of(&self, v: u32) -> &[Interval] {
        let v = v as usize;
        &self.intervals[self.offsets[v]..self.offsets[v + 1]]
    }

    /// Index (within [`of`](Self::of)) of `v`'s interval containing `t`, if `v` is free at `t`.
    pub fn find(&self, v: u32, t: usize) -> Option<usize> {
        self.of(v).iter().position(|i| i.contains(t))
    }

    /// Total number of intervals.
    pub fn len(&self) -> usize {
        self.intervals.len()
    }

    /// Whether no vertex has a free step.
    pub fn is_empty(&self) -> bool {
        self.intervals.is_empty()
    }
}
