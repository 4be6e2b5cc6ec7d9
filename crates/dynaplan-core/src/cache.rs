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

use rustc_hash::FxBuildHasher;

use crate::checker::CollisionChecker;
use dynaplan_robot::{CheckCounts, MotionCheck, RobotError, TimeModel};

/// A configuration's number in the cache: each distinct bit pattern gets one when first queried.
type Id = u32;

/// A map with the fast non-cryptographic hasher (the keys come from the planner, not from an
/// adversary).
type FastMap<K, V> = HashMap<K, V, FxBuildHasher>;

/// What the cache knows, its configurations numbered (a query hashes its configuration once,
/// without allocating when it was seen before, and every answer is keyed by small numbers).
#[derive(Debug, Default)]
struct Memory {
    /// A configuration's bit pattern → its number.
    ids: FastMap<Box<[u64]>, Id>,
    /// The bit pattern of the configuration being looked up (reused between queries).
    scratch: Vec<u64>,
    /// Pose `(q, t)` → free.
    poses: FastMap<(Id, usize), bool>,
    /// Motion `(from, to, t₀)` → its whole check.
    motions: FastMap<(Id, Id, usize), MotionCheck>,
    /// Motion `(from, to, t₀)` → the check of its interior poses.
    interiors: FastMap<(Id, Id, usize), MotionCheck>,
    /// Step interval `(from, to, t)` → free between the steps (continuous-time model).
    intervals: FastMap<(Id, Id, usize), bool>,
}

impl Memory {
    /// The number of configuration `q` (compared bit for bit), given one if it is new.
    fn id(&mut self, q: &[f64]) -> Id {
        self.scratch.clear();
        self.scratch.extend(q.iter().map(|x| x.to_bits()));
        if let Some(&id) = self.ids.get(self.scratch.as_slice()) {
            return id;
        }
        // more distinct configurations than u32 numbers cannot fit in memory anyway
        let id = self.ids.len() as Id;
        self.ids.insert(self.scratch.clone().into_boxed_slice(), id);
        id
    }

    /// Records a motion check's result and the poses it implies.
    fn learn_motion(&mut self, from: Id, to: Id, t0: usize, m: MotionCheck) {
        self.motions.insert((from, to, t0), m);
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
            self.interiors.insert((from, to, t0), i);
        }
        match m.collision {
            Some(0) => {
                self.poses.insert((from, t0), false);
            }
            Some(k) => {
                self.poses.insert((from, t0), true);
                if k == m.steps && !m.in_interval {
                    self.poses.insert((to, t0 + k), false);
                }
            }
            None => {
                self.poses.insert((from, t0), true);
                self.poses.insert((to, t0 + m.steps), true);
            }
        }
    }

    /// Records a wait check's result (poses `from_t..` up to the first collision, and the
    /// intervals between them).
    fn learn_wait(&mut self, q: Id, from_t: usize, m: MotionCheck) {
        let last = m.collision.unwrap_or(m.steps);
        for k in 0..=last {
            if k > 0 {
                let free = !(m.in_interval && Some(k) == m.collision);
                self.intervals.insert((q, q, from_t + k - 1), free);
                if !free {
                    break;
                }
            }
            let free = Some(k) != m.collision;
            self.poses.insert((q, from_t + k), free);
        }
    }

    /// The wait `from_t..=to_t` at `q`, if every pose (and, with `continuous`, every interval)
    /// up to its first collision is known.
    fn wait(&self, q: Id, from_t: usize, to_t: usize, continuous: bool) -> Option<MotionCheck> {
        let steps = to_t.saturating_sub(from_t);
        for k in 0..=steps {
            if continuous && k > 0 && !*self.intervals.get(&(q, q, from_t + k - 1))? {
                return Some(MotionCheck {
                    steps,
                    collision: Some(k),
                    in_interval: true,
                });
            }
            if !*self.poses.get(&(q, from_t + k))? {
                return Some(MotionCheck {
                    steps,
                    collision: Some(k),
                    in_interval: false,
                });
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

    /// One query: its key (`key`, numbering its configurations), the answer from memory if
    /// `recall` knows it, else the wrapped checker's (`ask`, made without holding the lock),
    /// which `learn` records.
    fn remembered<K: Copy, V: Copy>(
        &self,
        key: impl FnOnce(&mut Memory) -> K,
        recall: impl FnOnce(&Memory, K) -> Option<V>,
        ask: impl FnOnce() -> Result<V, RobotError>,
        learn: impl FnOnce(&mut Memory, K, V),
    ) -> Result<V, RobotError> {
        let key = {
            let mut memory = self.memory();
            let key = key(&mut memory);
            if let Some(answer) = recall(&memory, key) {
                return Ok(answer);
            }
            key
        };
        let answer = ask()?;
        learn(&mut self.memory(), key, answer);
        Ok(answer)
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
        self.remembered(
            |m| (m.id(q), t),
            |m, key| m.poses.get(&key).copied(),
            || self.inner.is_free(q, t),
            |m, key, free| {
                m.poses.insert(key, free);
            },
        )
    }
    fn check_motion(&self, from: &[f64], to: &[f64], t0: usize) -> Result<MotionCheck, RobotError> {
        self.remembered(
            |m| (m.id(from), m.id(to), t0),
            |m, key| m.motions.get(&key).copied(),
            || self.inner.check_motion(from, to, t0),
            |m, (a, b, t0), check| m.learn_motion(a, b, t0, check),
        )
    }
    fn check_motion_interior(
        &self,
        from: &[f64],
        to: &[f64],
        t0: usize,
    ) -> Result<MotionCheck, RobotError> {
        self.remembered(
            |m| (m.id(from), m.id(to), t0),
            |m, key| m.interiors.get(&key).copied(),
            || self.inner.check_motion_interior(from, to, t0),
            |m, key, check| {
                m.interiors.insert(key, check);
            },
        )
    }
    fn check_wait(&self, q: &[f64], from_t: usize, to_t: usize) -> Result<MotionCheck, RobotError> {
        let continuous = self.inner.time_model() == TimeModel::Continuous;
        self.remembered(
            |m| m.id(q),
            |m, id| m.wait(id, from_t, to_t, continuous),
            || self.inner.check_wait(q, from_t, to_t),
            |m, id, check| m.learn_wait(id, from_t, check),
        )
    }
    fn is_free_between(&self, from: &[f64], to: &[f64], t: usize) -> Result<bool, RobotError> {
        self.remembered(
            |m| (m.id(from), m.id(to), t),
            |m, key| m.intervals.get(&key).copied(),
            || self.inner.is_free_between(from, to, t),
            |m, key, free| {
                m.intervals.insert(key, free);
            },
        )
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
    fn contacts(
        &self,
        q: &[f64],
        t: usize,
    ) -> Result<Vec<dynaplan_robot::Contact>, dynaplan_robot::RobotError> {
        self.inner.contacts(q, t)
    }
}
