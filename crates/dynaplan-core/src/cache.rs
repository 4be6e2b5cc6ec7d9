//! A collision checker that remembers its answers, so that a second planner on the same
//! problem pays only for the queries the first did not make.
//!
//! [`CheckCache`] wraps another checker. Every query is answered from memory when the answer is
//! known, else by the wrapped checker (and counted there, as always). Besides the exact
//! queries, it derives what a motion check implies: a motion `from → to` from `t₀` whose first
//! colliding pose is `k` (or none) shows the poses before `k` free and pose `k` colliding, so
//! later pose queries ([`CollisionChecker::is_free`]), interior checks and waits at those
//! poses and times are free of charge. Configurations are compared bit for bit.
//!
//! [`CollisionChecker::counts`] reports the wrapped checker's counts: the checks actually
//! made. A cache belongs to one problem; [`CollisionChecker::fork`] gives an empty one.

use std::collections::HashMap;
use std::sync::{Arc, Mutex, MutexGuard};

use crate::checker::CollisionChecker;
use dynaplan_robot::{CheckCounts, MotionCheck, RobotError, TimeModel};

/// A configuration's bit pattern, the cache key of a pose.
type Bits = Box<[u64]>;

fn bits(q: &[f64]) -> Bits {
    q.iter().map(|x| x.to_bits()).collect()
}

/// What the cache knows.
#[derive(Debug, Default)]
struct Memory {
    /// Pose `(q, t)` → free.
    poses: HashMap<(Bits, usize), bool>,
    /// Motion `(from, to, t₀)` → its whole check.
    motions: HashMap<(Bits, Bits, usize), MotionCheck>,
    /// Motion `(from, to, t₀)` → the check of its interior poses.
    interiors: HashMap<(Bits, Bits, usize), MotionCheck>,
    /// Step interval `(from, to, t)` → free between the steps (continuous-time model).
    intervals: HashMap<(Bits, Bits, usize), bool>,
}

impl Memory {
    /// Records a motion check's result and the poses it implies.
    fn learn_motion(&mut self, from: &Bits, to: &Bits, t0: usize, m: MotionCheck) {
        self.motions.insert((from.clone(), to.clone(), t0), m);
        // the interior is poses 1..steps (and, in the continuous model, every interval): a
        // collision at the last pose itself leaves it free
        let interior = match m.collision {
            None => Some(MotionCheck {
                collision: None,
                ..m
            }),
            Some(k) if k == m.steps && k > 0 && !m.in_interval => Some(MotionCheck {
                collision: None,
                ..m
            }),
            Some(0) => None,
            Some(_) => Some(m),
        };
        if let Some(i) = interior {
            self.interiors.insert((from.clone(), to.clone(), t0), i);
        }
        match m.collision {
            Some(0) => {
                self.poses.insert((from.clone(), t0), false);
            }
            Some(k) => {
                self.poses.insert((from.clone(), t0), true);
                if k == m.steps && !m.in_interval {
                    self.poses.insert((to.clone(), t0 + k), false);
                }
            }
            None => {
                self.poses.insert((from.clone(), t0), true);
                self.poses.insert((to.clone(), t0 + m.steps), true);
            }
        }
    }

    /// Records a wait check's result (poses `from_t..` up to the first collision, and the
    /// intervals between them).
    fn learn_wait(&mut self, q: &Bits, from_t: usize, m: MotionCheck) {
        let last = m.collision.unwrap_or(m.steps);
        for k in 0..=last {
            if k > 0 {
                let free = !(m.in_interval && Some(k) == m.collision);
                self.intervals
                    .insert((q.clone(), q.clone(), from_t + k - 1), free);
                if !free {
                    break;
                }
            }
            let free = Some(k) != m.collision;
            self.poses.insert((q.clone(), from_t + k), free);
        }
    }

    /// The wait `from_t..=to_t` at `q`, if every pose (and, with `continuous`, every interval)
    /// up to its first collision is known.
    fn wait(&self, q: &Bits, from_t: usize, to_t: usize, continuous: bool) -> Option<MotionCheck> {
        let steps = to_t.saturating_sub(from_t);
        // one key, its time moved along the wait (no copy of the configuration per step)
        let mut key = (q.clone(), from_t);
        let mut between = (q.clone(), q.clone(), from_t);
        for k in 0..=steps {
            if continuous && k > 0 {
                between.2 = from_t + k - 1;
                if !*self.intervals.get(&between)? {
                    return Some(MotionCheck {
                        steps,
                        collision: Some(k),
                        in_interval: true,
                    });
                }
            }
            key.1 = from_t + k;
            match self.poses.get(&key)? {
                true => {}
                false => {
                    return Some(MotionCheck {
                        steps,
                        collision: Some(k),
                        in_interval: false,
                    });
                }
            }
        }
        Some(MotionCheck {
            steps,
            collision: None,
            in_interval: false,
        })
    }
}

/// A [`CollisionChecker`] that answers repeated (and implied) queries from memory.
pub struct CheckCache {
    inner: Arc<dyn CollisionChecker>,
    memory: Mutex<Memory>,
}

impl std::fmt::Debug for CheckCache {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        f.debug_struct("CheckCache")
            .field("known_poses", &self.known_poses())
            .finish()
    }
}

impl CheckCache {
    /// An empty cache in front of `inner`.
    pub fn new(inner: Arc<dyn CollisionChecker>) -> CheckCache {
        CheckCache {
            inner,
            memory: Mutex::new(Memory::default()),
        }
    }

    /// Poses whose answer is known (queried or implied).
    pub fn known_poses(&self) -> usize {
        self.memory().poses.len()
    }

    fn memory(&self) -> MutexGuard<'_, Memory> {
        // the memory holds plain answers; a panic elsewhere cannot leave it inconsistent
        self.memory.lock().unwrap_or_else(|e| e.into_inner())
    }
}

impl CollisionChecker for CheckCache {
    fn dof(&self) -> usize {
        self.inner.dof()
    }
    fn horizon(&self) -> usize {
        self.inner.horizon()
    }
    fn speed(&self) -> f64 {
        self.inner.speed()
    }
    fn validate(&self, q: &[f64]) -> Result<(), RobotError> {
        self.inner.validate(q)
    }
    fn is_free(&self, q: &[f64], t: usize) -> Result<bool, RobotError> {
        let key = (bits(q), t);
        if let Some(&free) = self.memory().poses.get(&key) {
            return Ok(free);
        }
        let free = self.inner.is_free(q, t)?;
        self.memory().poses.insert(key, free);
        Ok(free)
    }
    fn check_motion(&self, from: &[f64], to: &[f64], t0: usize) -> Result<MotionCheck, RobotError> {
        let (a, b) = (bits(from), bits(to));
        if let Some(&m) = self.memory().motions.get(&(a.clone(), b.clone(), t0)) {
            return Ok(m);
        }
        let m = self.inner.check_motion(from, to, t0)?;
        self.memory().learn_motion(&a, &b, t0, m);
        Ok(m)
    }
    fn check_motion_interior(
        &self,
        from: &[f64],
        to: &[f64],
        t0: usize,
    ) -> Result<MotionCheck, RobotError> {
        let key = (bits(from), bits(to), t0);
        if let Some(&m) = self.memory().interiors.get(&key) {
            return Ok(m);
        }
        let m = self.inner.check_motion_interior(from, to, t0)?;
        self.memory().interiors.insert(key, m);
        Ok(m)
    }
    fn check_wait(&self, q: &[f64], from_t: usize, to_t: usize) -> Result<MotionCheck, RobotError> {
        let key = bits(q);
        let continuous = self.inner.time_model() == TimeModel::Continuous;
        if let Some(m) = self.memory().wait(&key, from_t, to_t, continuous) {
            return Ok(m);
        }
        let m = self.inner.check_wait(q, from_t, to_t)?;
        self.memory().learn_wait(&key, from_t, m);
        Ok(m)
    }
    fn is_free_between(&self, from: &[f64], to: &[f64], t: usize) -> Result<bool, RobotError> {
        let key = (bits(from), bits(to), t);
        if let Some(&free) = self.memory().intervals.get(&key) {
            return Ok(free);
        }
        let free = self.inner.is_free_between(from, to, t)?;
        self.memory().intervals.insert(key, free);
        Ok(free)
    }
    fn time_model(&self) -> TimeModel {
        self.inner.time_model()
    }
    fn counts(&self) -> CheckCounts {
        self.inner.counts()
    }
    fn fork(&self) -> Arc<dyn CollisionChecker> {
        Arc::new(CheckCache::new(self.inner.fork()))
    }
}
