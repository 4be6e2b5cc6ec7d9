//! A roadmap: configurations and the edges between them, each with its duration in steps.
//!
//! Edges are stored as compressed adjacency lists. A self-loop (an edge from a vertex to itself,
//! length 0) stands for waiting one step.

use std::cmp::Ordering;
use std::collections::BinaryHeap;

use crate::cspace::{distance, steps_for_distance};

/// An edge out of a vertex.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Edge {
    /// The target vertex.
    pub to: u32,
    /// Duration in steps, `ceil(length / speed)`, at least 1 (a self-loop waits one step).
    pub steps: u32,
    /// Euclidean length in configuration space.
    pub length: f64,
}

/// What a shortest-path computation on the roadmap minimises.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum EdgeMetric {
    /// Edge durations in steps.
    Steps,
    /// Euclidean edge lengths.
    Length,
}

/// Why a roadmap cannot be built.
#[derive(Debug, thiserror::Error, PartialEq)]
#[non_exhaustive]
pub enum RoadmapError {
    /// The vertex array is not a whole number of configurations.
    #[error("{values} vertex values are not a multiple of the dimension {dof}")]
    Shape {
        /// Number of values given.
        values: usize,
        /// The dimension.
        dof: usize,
    },
    /// A vertex holds NaN or an infinity.
    #[error("vertex {0} holds a value that is not finite")]
    NonFinite(usize),
    /// An edge names a vertex that does not exist.
    #[error("edge {from} → {to} names a vertex that does not exist ({vertices} vertices)")]
    BadEdge {
        /// Source vertex.
        from: usize,
        /// Target vertex.
        to: usize,
        /// Number of vertices.
        vertices: usize,
    },
    /// The speed is not a positive number.
    #[error("speed {0} must be a positive number")]
    Speed(f64),
    /// More vertices than [`MAX_VERTICES`](dynaplan_robot::limits::MAX_VERTICES).
    #[error("too many vertices ({0}; the limit is {max})", max = dynaplan_robot::limits::MAX_VERTICES)]
    TooLarge(usize),
    /// An edge takes more steps at the speed than [`MAX_STEPS`](dynaplan_robot::limits::MAX_STEPS).
    #[error(
        "edge {from} → {to} ({length:.3e} long) takes more than {max} steps at speed {speed:e}",
        max = dynaplan_robot::limits::MAX_STEPS
    )]
    EdgeTooLong {
        /// Source vertex.
        from: usize,
        /// Target vertex.
        to: usize,
        /// The edge's length (joint-space units).
        length: f64,
        /// The speed (joint-space units per step).
        speed: f64,
    },
}

/// A graph over ego configurations.
#[derive(Debug, Clone, PartialEq)]
pub struct Roadmap {
    dof: usize,
    vertices: Vec<f64>,
    offsets: Vec<usize>,
    edges: Vec<Edge>,
    /// Whether every edge `u → v` has its reverse `v → u` (then distances *to* a vertex are
    /// distances *from* it, and no reversed graph is needed).
    symmetric: bool,
    /// The ego speed the edge durations were computed at.
    speed: f64,
}

impl Roadmap {
    /// Builds a roadmap from `dof`-dimensional vertices (flattened) and adjacency lists.
    /// Edge durations are `max(1, ceil(length / speed))`. Duplicate edges in a list are merged; lists
    /// are sorted by target.
    ///
    /// # Examples
    ///
    /// ```
    /// use dynaplan_core::Roadmap;
    ///
    /// // three planar configurations in a row, each joined to its neighbours and to itself
    /// let vertices = vec![0.0, 0.0, 0.5, 0.0, 1.0, 0.0];
    /// let edges = [vec![0, 1], vec![0, 1, 2], vec![1, 2]];
    /// let roadmap = Roadmap::new(2, vertices, &edges, 0.1)?;
    /// assert_eq!(roadmap.edge(0, 1).unwrap().steps, 5); // 0.5 rad at 0.1 rad per step
    /// assert_eq!(roadmap.edge(1, 1).unwrap().steps, 1); // a self-loop waits one step
    /// assert!(roadmap.edge(0, 2).is_none() && roadmap.is_symmetric());
    /// assert!(Roadmap::new(2, vec![0.0, f64::NAN], &[], 0.1).is_err());
    /// # Ok::<(), dynaplan_core::RoadmapError>(())
    /// ```
    pub fn new(
        dof: usize,
        vertices: Vec<f64>,
        adjacency: &[Vec<u32>],
        speed: f64,
    ) -> Result<Roadmap, RoadmapError> {
        if dof == 0 || !vertices.len().is_multiple_of(dof) {
            return Err(RoadmapError::Shape {
                values: vertices.len(),
                dof,
            });
        }
        if !(speed.is_finite() && speed > 0.0) {
            return Err(RoadmapError::Speed(speed));
        }
        let n = vertices.len() / dof;
        if n > dynaplan_robot::limits::MAX_VERTICES {
            return Err(RoadmapError::TooLarge(n));
        }
        if let Some(i) = (0..n).find(|&i| {
            vertices[i * dof..(i + 1) * dof]
                .iter()
                .any(|v| !v.is_finite())
        }) {
            return Err(RoadmapError::NonFinite(i));
        }
        let mut offsets = Vec::with_capacity(n + 1);
        let mut edges = Vec::new();
        offsets.push(0);
        for v in 0..n {
            let mut list: Vec<u32> = adjacency.get(v).cloned().unwrap_or_default();
            list.sort_unstable();
            list.dedup();
            for &to in &list {
                if to as usize >= n {
                    return Err(RoadmapError::BadEdge {
                        from: v,
                        to: to as usize,
                        vertices: n,
                    });
                }
                let length = distance(
                    &vertices[v * dof..(v + 1) * dof],
                    &vertices[to as usize * dof..(to as usize + 1) * dof],
                );
                let steps = steps_for_distance(length, speed);
                if steps > dynaplan_robot::limits::MAX_STEPS {
                    return Err(RoadmapError::EdgeTooLong {
                        from: v,
                        to: to as usize,
                        length,
                        speed,
                    });
                }
                edges.push(Edge {
                    to,
                    // at least one step: a self-loop is a one-step wait, and two distinct
                    // vertices at the same configuration still take a step to traverse
                    steps: steps.max(1) as u32,
                    length,
                });
            }
            offsets.push(edges.len());
        }
        let mut roadmap = Roadmap {
            dof,
            vertices,
            offsets,
            edges,
            symmetric: false,
            speed,
        };
        roadmap.symmetric = (0..n as u32).all(|v| {
            roadmap
                .neighbors(v)
                .iter()
                .all(|e| roadmap.edge(e.to, v).is_some())
        });
        Ok(roadmap)
    }

    /// The same vertices and edges with each edge's duration set by `steps(from, to, edge)`
    /// (at least 1; a self-loop keeps its one step): a roadmap for another motion model than
    /// the straight line at the speed limit, such as edges run from rest to rest under
    /// acceleration limits. A duration `steps` returns as `Err` is refused as too long.
    pub fn with_edge_steps<E>(
        &self,
        mut steps: impl FnMut(u32, u32, &Edge) -> Result<u32, E>,
    ) -> Result<Roadmap, E> {
        let mut out = self.clone();
        for v in 0..self.len() as u32 {
            let (lo, hi) = (self.offsets[v as usize], self.offsets[v as usize + 1]);
            for e in &mut out.edges[lo..hi] {
                if e.to != v {
                    e.steps = steps(v, e.to, e)?.max(1);
                }
            }
        }
        // distances to a vertex are distances from it only if every reverse edge lasts as long
        if out.symmetric {
            out.symmetric = (0..out.len() as u32).all(|v| {
                out.neighbors(v)
                    .iter()
                    .all(|e| out.edge(e.to, v).is_some_and(|r| r.steps == e.steps))
            });
        }
        Ok(out)
    }

    /// This roadmap with `vertices` (flattened) appended after its own, which keep their
    /// indices, and the directed `edges` added (between any vertices, old or new; ones it has
    /// already are kept as they are): a grown copy that a plan off the roadmap carries. Each
    /// added edge's duration is computed as [`Roadmap::new`] computes it.
    pub fn with_additions(
        &self,
        vertices: &[f64],
        edges: &[(u32, u32)],
    ) -> Result<Roadmap, RoadmapError> {
        if !vertices.len().is_multiple_of(self.dof) {
            return Err(RoadmapError::Shape {
                values: vertices.len(),
                dof: self.dof,
            });
        }
        let n = self.len() + vertices.len() / self.dof;
        if n > dynaplan_robot::limits::MAX_VERTICES {
            return Err(RoadmapError::TooLarge(n));
        }
        if let Some(i) = (0..vertices.len() / self.dof).find(|&i| {
            vertices[i * self.dof..(i + 1) * self.dof]
                .iter()
                .any(|v| !v.is_finite())
        }) {
            return Err(RoadmapError::NonFinite(self.len() + i));
        }
        let mut all = Vec::with_capacity(self.vertices.len() + vertices.len());
        all.extend_from_slice(&self.vertices);
        all.extend_from_slice(vertices);
        let mut added: Vec<(u32, u32)> = edges.to_vec();
        added.sort_unstable();
        added.dedup();
        let mut out_edges = Vec::with_capacity(self.edges.len() + added.len());
        let mut offsets = Vec::with_capacity(n + 1);
        offsets.push(0);
        let mut next = added.iter().peekable();
        for v in 0..n as u32 {
            let old = if (v as usize) < self.len() {
                self.neighbors(v)
            } else {
                &[]
            };
            if next.peek().is_none_or(|&&(from, _)| from != v) {
                // nothing added here: the old list as it is (sorted already)
                out_edges.extend_from_slice(old);
                offsets.push(out_edges.len());
                continue;
            }
            let mut merged: Vec<Edge> = old.to_vec();
            while let Some(&&(from, to)) = next.peek() {
                if from != v {
                    break;
                }
                next.next();
                if to as usize >= n {
                    return Err(RoadmapError::BadEdge {
                        from: from as usize,
                        to: to as usize,
                        vertices: n,
                    });
                }
                if old.binary_search_by_key(&to, |e| e.to).is_ok() {
                    continue;
                }
                let d = self.dof;
                let length = distance(
                    &all[v as usize * d..(v as usize + 1) * d],
                    &all[to as usize * d..(to as usize + 1) * d],
                );
                let steps = steps_for_distance(length, self.speed);
                if steps > dynaplan_robot::limits::MAX_STEPS {
                    return Err(RoadmapError::EdgeTooLong {
                        from: v as usize,
                        to: to as usize,
                        length,
                        speed: self.speed,
                    });
                }
                merged.push(Edge {
                    to,
                    steps: steps.max(1) as u32,
                    length,
                });
            }
            merged.sort_unstable_by_key(|e| e.to);
            out_edges.extend_from_slice(&merged);
            offsets.push(out_edges.len());
        }
        if let Some(&&(from, to)) = next.peek() {
            return Err(RoadmapError::BadEdge {
                from: from as usize,
                to: to as usize,
                vertices: n,
            });
        }
        let mut roadmap = Roadmap {
            dof: self.dof,
            vertices: all,
            offsets,
            edges: out_edges,
            symmetric: false,
            speed: self.speed,
        };
        // only the added edges can lack a reverse where this roadmap had every one
        roadmap.symmetric = if self.symmetric {
            added
                .iter()
                .all(|&(from, to)| roadmap.edge(to, from).is_some())
        } else {
            (0..n as u32).all(|v| {
                roadmap
                    .neighbors(v)
                    .iter()
                    .all(|e| roadmap.edge(e.to, v).is_some())
            })
        };
        Ok(roadmap)
    }

    /// Number of vertices.
    pub fn len(&self) -> usize {
        self.offsets.len() - 1
    }

    /// Whether there is no vertex.
    pub fn is_empty(&self) -> bool {
        self.len() == 0
    }

    /// Dimension of the configurations.
    pub fn dof(&self) -> usize {
        self.dof
    }

    /// The ego speed (configuration-space distance per step) the edge durations were computed at;
    /// a [`Problem`](crate::Problem) requires its world's speed to be this one.
    pub fn speed(&self) -> f64 {
        self.speed
    }

    /// Configuration of vertex `v`.
    #[inline]
    pub fn vertex(&self, v: u32) -> &[f64] {
        let v = v as usize;
        &self.vertices[v * self.dof..(v + 1) * self.dof]
    }

    /// All vertices, flattened.
    pub fn vertices(&self) -> &[f64] {
        &self.vertices
    }

    /// The edges out of `v`, sorted by target (self-loop included if present).
    #[inline]
    pub fn neighbors(&self, v: u32) -> &[Edge] {
        let v = v as usize;
        &self.edges[self.offsets[v]..self.offsets[v + 1]]
    }

    /// The edge `from → to`, if any.
    pub fn edge(&self, from: u32, to: u32) -> Option<&Edge> {
        let list = self.neighbors(from);
        list.binary_search_by_key(&to, |e| e.to)
            .ok()
            .map(|i| &list[i])
    }

    /// Whether every edge has its reverse.
    pub fn is_symmetric(&self) -> bool {
        self.symmetric
    }

    /// Total number of directed edges (self-loops included).
    pub fn edge_count(&self) -> usize {
        self.edges.len()
    }

    /// Largest number of edges out of one vertex.
    pub fn max_degree(&self) -> usize {
        (0..self.len())
            .map(|v| self.neighbors(v as u32).len())
            .max()
            .unwrap_or(0)
    }

    /// Adjacency lists (targets only), e.g. for serialisation.
    pub fn adjacency(&self) -> Vec<Vec<u32>> {
        (0..self.len())
            .map(|v| self.neighbors(v as u32).iter().map(|e| e.to).collect())
            .collect()
    }

    /// Shortest-path distance from every vertex to `goal` under `metric`, ignoring obstacles and
    /// time (Dijkstra on the reversed graph; `f64::INFINITY` where the goal is unreachable).
    pub fn distances_to(&self, goal: u32, metric: EdgeMetric) -> Vec<f64> {
        self.distances_to_any(&[goal], metric)
    }

    /// Shortest-path distance from every vertex to the nearest of `targets` under `metric`,
    /// ignoring obstacles and time ([`Roadmap::distances_to`] from several targets at once;
    /// targets that are not vertices are ignored).
    pub fn distances_to_any(&self, targets: &[u32], metric: EdgeMetric) -> Vec<f64> {
        if metric == EdgeMetric::Steps {
            return self.steps_to_any(targets);
        }
        let n = self.len();
        let into = self.in_edges();
        let mut dist = vec![f64::INFINITY; n];
        let mut heap = BinaryHeap::new();
        for &goal in targets.iter().filter(|&&g| (g as usize) < n) {
            dist[goal as usize] = 0.0;
            heap.push(MinItem(0.0, goal));
        }
        while let Some(MinItem(d, v)) = heap.pop() {
            if d > dist[v as usize] {
                continue;
            }
            into.each(self, v, |u, e| {
                let nd = d + e.length;
                if nd < dist[u as usize] {
                    dist[u as usize] = nd;
                    heap.push(MinItem(nd, u));
                }
            });
        }
        dist
    }

    /// The edges into each vertex, to walk the roadmap backwards.
    fn in_edges(&self) -> InEdges {
        // the reversed graph, unless the roadmap is its own reverse
        InEdges((!self.symmetric).then(|| {
            let mut rev = vec![Vec::new(); self.len()];
            for v in 0..self.len() as u32 {
                for e in self.neighbors(v) {
                    if e.to != v {
                        rev[e.to as usize].push((v, *e));
                    }
                }
            }
            rev
        }))
    }
}

/// The edges into each vertex of a roadmap, each with its source (`None`: the roadmap is its
/// own reverse, and the edges out of a vertex stand for the edges into it).
struct InEdges(Option<Vec<Vec<(u32, Edge)>>>);

impl InEdges {
    /// Calls `f(u, e)` for each edge `e` from another vertex `u` into `v` of `roadmap`.
    fn each(&self, roadmap: &Roadmap, v: u32, mut f: impl FnMut(u32, &Edge)) {
        match &self.0 {
            Some(rev) => rev[v as usize].iter().for_each(|(u, e)| f(*u, e)),
            None => roadmap
                .neighbors(v)
                .iter()
                .filter(|e| e.to != v)
                .for_each(|e| f(e.to, e)),
        }
    }
}

impl Roadmap {
    /// [`Roadmap::distances_to_any`] in steps: edge durations are whole steps, so the vertices
    /// are settled from a ring of buckets, one per distance (Dial's algorithm: as many buckets
    /// as the longest edge has steps, plus one), instead of a heap. The same distances.
    fn steps_to_any(&self, targets: &[u32]) -> Vec<f64> {
        let n = self.len();
        let into = self.in_edges();
        let longest = self.edges.iter().map(|e| e.steps).max().unwrap_or(0) as usize;
        let mut ring: Vec<Vec<u32>> = vec![Vec::new(); longest + 1];
        let size = ring.len() as u64;
        let mut dist = vec![u64::MAX; n];
        let mut pending = 0usize;
        for &goal in targets.iter().filter(|&&g| (g as usize) < n) {
            dist[goal as usize] = 0;
            ring[0].push(goal);
            pending += 1;
        }
        let mut d = 0u64;
        while pending > 0 {
            let slot = (d % size) as usize;
            while let Some(v) = ring[slot].pop() {
                pending -= 1;
                if dist[v as usize] != d {
                    continue; // settled nearer since it was pushed
                }
                into.each(self, v, |u, e| {
                    let nd = d + u64::from(e.steps);
                    if nd < dist[u as usize] {
                        dist[u as usize] = nd;
                        ring[(nd % size) as usize].push(u);
                        pending += 1;
                    }
                });
            }
            d += 1;
        }
        dist.into_iter()
            .map(|d| {
                if d == u64::MAX {
                    f64::INFINITY
                } else {
                    d as f64
                }
            })
            .collect()
    }
}

/// Heap item ordered by smallest distance first, then smallest vertex.
#[derive(PartialEq)]
struct MinItem(f64, u32);

impl Eq for MinItem {}

impl PartialOrd for MinItem {
    fn partial_cmp(&self, other: &Self) -> Option<Ordering> {
        Some(self.cmp(other))
    }
}

impl Ord for MinItem {
    fn cmp(&self, other: &Self) -> Ordering {
        other
            .0
            .total_cmp(&self.0)
            .then_with(|| other.1.cmp(&self.1))
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    fn line() -> Roadmap {
        // 0 – 1 – 2 on a line, both ways, each with a self-loop
        let edges = [vec![0, 1], vec![0, 1, 2], vec![1, 2]];
        Roadmap::new(2, vec![0.0, 0.0, 0.5, 0.0, 1.0, 0.0], &edges, 0.1).unwrap()
    }

    /// The step distances (a ring of buckets) are the shortest paths in steps: against
    /// Bellman–Ford on random roadmaps, directed and symmetric, with edges of 1 to 12 steps
    /// and several targets.
    #[test]
    fn step_distances_are_the_shortest_paths_in_steps() {
        use rand::{RngExt, SeedableRng};
        let mut rng = rand::rngs::ChaCha8Rng::seed_from_u64(5);
        for round in 0..40 {
            let n = rng.random_range(2..60);
            let vertices: Vec<f64> = (0..2 * n).map(|_| rng.random_range(0.0..1.0)).collect();
            let symmetric = round % 2 == 0;
            let mut lists = vec![Vec::new(); n];
            for _ in 0..rng.random_range(0..4 * n) {
                let (a, b) = (rng.random_range(0..n), rng.random_range(0..n));
                lists[a].push(b as u32);
                if symmetric {
                    lists[b].push(a as u32);
                }
            }
            let roadmap = Roadmap::new(2, vertices, &lists, 0.1)
                .unwrap()
                .with_edge_steps(|a, b, _| {
                    Ok::<u32, std::convert::Infallible>(1 + (a * 7 + b * 3) % 12)
                })
                .unwrap();
            let targets: Vec<u32> = (0..rng.random_range(1..4))
                .map(|_| rng.random_range(0..n as u32 + 2)) // some not vertices
                .collect();
            let mut expected = vec![f64::INFINITY; n];
            for &t in targets.iter().filter(|&&t| (t as usize) < n) {
                expected[t as usize] = 0.0;
            }
            for _ in 0..n {
                for v in 0..n as u32 {
                    for e in roadmap.neighbors(v) {
                        let via = expected[e.to as usize] + e.steps as f64;
                        if e.to != v && via < expected[v as usize] {
                            expected[v as usize] = via;
                        }
                    }
                }
            }
            assert_eq!(
                roadmap.distances_to_any(&targets, EdgeMetric::Steps),
                expected,
                "round {round}"
            );
        }
    }

    #[test]
    fn additions_keep_the_roadmap_and_time_new_edges_as_a_new_roadmap_would() {
        let old = line();
        let grown = old
            .with_additions(
                &[0.5, 0.5],
                &[(0, 2), (2, 0), (3, 3), (0, 3), (3, 0), (0, 1)],
            )
            .unwrap();
        assert_eq!(grown.len(), 4);
        assert_eq!(&grown.vertices()[..6], old.vertices());
        for v in 0..3 {
            for e in old.neighbors(v) {
                assert_eq!(grown.edge(v, e.to), Some(e), "old edge {v} → {}", e.to);
            }
        }
        // the same durations as a roadmap built with those edges from the start
        let fresh = Roadmap::new(
            2,
            grown.vertices().to_vec(),
            &[vec![0, 1, 2, 3], vec![0, 1, 2], vec![0, 1, 2], vec![0, 3]],
            0.1,
        )
        .unwrap();
        assert_eq!(grown, fresh);
        assert_eq!(grown.edge(0, 2).unwrap().steps, 10);
        assert!(grown.is_symmetric());
        // one way only: no longer symmetric
        assert!(!old.with_additions(&[], &[(0, 2)]).unwrap().is_symmetric());
    }

    #[test]
    fn additions_refuse_what_a_new_roadmap_refuses() {
        let old = line();
        assert!(matches!(
            old.with_additions(&[1.0], &[]),
            Err(RoadmapError::Shape { .. })
        ));
        assert!(matches!(
            old.with_additions(&[f64::NAN, 0.0], &[]),
            Err(RoadmapError::NonFinite(3))
        ));
        assert!(matches!(
            old.with_additions(&[], &[(0, 7)]),
            Err(RoadmapError::BadEdge { to: 7, .. })
        ));
        assert!(matches!(
            old.with_additions(&[], &[(9, 0)]),
            Err(RoadmapError::BadEdge { from: 9, .. })
        ));
    }
}
