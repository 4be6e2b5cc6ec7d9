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
//!
//! A cache can go on from an earlier one ([`CheckCache::continuing`]) where the checker it
//! wraps answers as the earlier one's did from some step on, shifted in time: a replanner's
//! world whose revised prediction says what the last one said.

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

    /// The number of configuration `q` where it has one.
    fn find(&mut self, q: &[f64]) -> Option<Id> {
        self.scratch.clear();
        self.scratch.extend(q.iter().map(|x| x.to_bits()));
        self.ids.get(self.scratch.as_slice()).copied()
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
    memory: Arc<Mutex<Memory>>,
    /// An earlier cache's memory whose answers hold here from a step on, shifted in time.
    earlier: Option<Earlier>,
}

/// An earlier cache's memory ([`CheckCache::continuing`]): a query at step `t ≥ from` is
/// answered as it answered at `t − shift`.
struct Earlier {
    memory: Arc<Mutex<Memory>>,
    shift: usize,
    from: usize,
}

/// The memory behind `lock` (it holds plain answers; a panic elsewhere cannot leave it
/// inconsistent).
fn locked(lock: &Mutex<Memory>) -> MutexGuard<'_, Memory> {
    lock.lock().unwrap_or_else(|e| e.into_inner())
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
            memory: Arc::new(Mutex::new(Memory::default())),
            earlier: None,
        }
    }

    /// An empty cache in front of `inner` that also knows what `earlier` learned, shifted in
    /// time: for a checker that from step `from` on answers every query at `from + k` as
    /// `earlier`'s did at `from − shift + k` (a world whose revised prediction says what the
    /// old one said, one step later say: `World::agrees_with`). A query at a step `t ≥ from`
    /// (a motion or wait from `t` on) is then answered by what `earlier` knew at `t − shift`,
    /// and remembered here; `earlier`'s own memory is read, not what it carried from before.
    /// The caller vouches for the agreement: the answers are `earlier`'s.
    pub fn continuing(
        inner: Arc<dyn CollisionChecker>,
        earlier: &CheckCache,
        shift: usize,
        from: usize,
    ) -> CheckCache {
        CheckCache {
            earlier: (from >= shift).then(|| Earlier {
                memory: Arc::clone(&earlier.memory),
                shift,
                from,
            }),
            ..CheckCache::new(inner)
        }
    }

    /// Poses whose answer is known (queried or implied).
    pub fn known_poses(&self) -> usize {
        self.memory().poses.len()
    }

    /// One query from step `t` on: its key (`key`, numbering its configurations), the answer
    /// from memory if `recall` knows it, else from the earlier cache's (`carried`, given its
    /// memory and the shift, where `t` is late enough), else the wrapped checker's (`ask`,
    /// made without holding the lock); `learn` records what was not known here.
    fn remembered<K: Copy, V: Copy>(
        &self,
        t: usize,
        key: impl FnOnce(&mut Memory) -> K,
        recall: impl FnOnce(&Memory, K) -> Option<V>,
        carried: impl FnOnce(&mut Memory, usize) -> Option<V>,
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
        let known = self
            .earlier
            .as_ref()
            .filter(|e| t >= e.from)
            .and_then(|e| carried(&mut locked(&e.memory), e.shift));
        let answer = match known {
            Some(answer) => answer,
            None => ask()?,
        };
        learn(&mut self.memory(), key, answer);
        Ok(answer)
    }

    fn memory(&self) -> MutexGuard<'_, Memory> {
        locked(&self.memory)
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
            t,
            |m| (m.id(q), t),
            |m, key| m.poses.get(&key).copied(),
            |e, d| {
                let key = (e.find(q)?, t - d);
                e.poses.get(&key).copied()
            },
            || self.inner.is_free(q, t),
            |m, key, free| {
                m.poses.insert(key, free);
            },
        )
    }
    fn check_motion(&self, from: &[f64], to: &[f64], t0: usize) -> Result<MotionCheck, RobotError> {
        self.remembered(
            t0,
            |m| (m.id(from), m.id(to), t0),
            |m, key| m.motions.get(&key).copied(),
            |e, d| {
                let key = (e.find(from)?, e.find(to)?, t0 - d);
                e.motions.get(&key).copied()
            },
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
            t0,
            |m| (m.id(from), m.id(to), t0),
            |m, key| m.interiors.get(&key).copied(),
            |e, d| {
                let key = (e.find(from)?, e.find(to)?, t0 - d);
                e.interiors.get(&key).copied()
            },
            || self.inner.check_motion_interior(from, to, t0),
            |m, key, check| {
                m.interiors.insert(key, check);
            },
        )
    }
    fn check_wait(&self, q: &[f64], from_t: usize, to_t: usize) -> Result<MotionCheck, RobotError> {
        let continuous = self.inner.time_model() == TimeModel::Continuous;
        self.remembered(
            from_t,
            |m| m.id(q),
            |m, id| m.wait(id, from_t, to_t, continuous),
            |e, d| {
                e.find(q)
                    .and_then(|id| e.wait(id, from_t - d, to_t.saturating_sub(d), continuous))
            },
            || self.inner.check_wait(q, from_t, to_t),
            |m, id, check| m.learn_wait(id, from_t, check),
        )
    }
    fn is_free_between(&self, from: &[f64], to: &[f64], t: usize) -> Result<bool, RobotError> {
        self.remembered(
            t,
            |m| (m.id(from), m.id(to), t),
            |m, key| m.intervals.get(&key).copied(),
            |e, d| {
                let key = (e.find(from)?, e.find(to)?, t - d);
                e.intervals.get(&key).copied()
            },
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
