//! Edges between sampled configurations: k nearest neighbours (a k-d tree) or every pair within
//! a radius, made symmetric, with a self-loop at every vertex.

use std::num::NonZeroUsize;

use kiddo::{ImmutableKdTree, SquaredEuclidean};
use serde::{Deserialize, Serialize};

/// How vertices are connected.
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
#[serde(rename_all = "snake_case", tag = "kind")]
#[non_exhaustive]
pub enum Connection {
    /// Each vertex to its `k` nearest others (Euclidean in configuration space), then made
    /// symmetric.
    Knn {
        /// Neighbours per vertex before symmetrisation.
        k: usize,
    },
    /// Every pair closer than `radius`.
    RDisc {
        /// Connection radius in configuration-space units.
        radius: f64,
    },
}

impl Connection {
    /// Refuses a `k` of zero or above [`MAX_VERTICES`](dynaplan_robot::limits::MAX_VERTICES)
    /// and a radius that is not a positive finite number, with the reason.
    pub fn validate(&self) -> Result<(), String> {
        match *self {
            Connection::Knn { k } if k == 0 || k > dynaplan_robot::limits::MAX_VERTICES => {
                Err(format!(
                    "k = {k} must be at least 1 and at most {}",
                    dynaplan_robot::limits::MAX_VERTICES
                ))
            }
            Connection::RDisc { radius } if !(radius.is_finite() && radius > 0.0) => Err(format!(
                "the connection radius {radius} must be a positive number"
            )),
            _ => Ok(()),
        }
    }
}

impl Default for Connection {
    fn default() -> Self {
        Connection::Knn { k: 50 }
    }
}

/// Largest dimension served by the k-d tree; above it an exact brute-force search is used.
pub const MAX_TREE_DOF: usize = 12;

/// Adjacency lists (sorted, no duplicates, self-loop included) for flattened `dof`-dimensional
/// `vertices` under `connection`.
pub fn connect(dof: usize, vertices: &[f64], connection: Connection) -> Vec<Vec<u32>> {
    let n = vertices.len().checked_div(dof).unwrap_or(0);
    let adj: Vec<Vec<u32>> = match dof {
        1 => by_tree::<1>(vertices, connection),
        2 => by_tree::<2>(vertices, connection),
        3 => by_tree::<3>(vertices, connection),
        4 => by_tree::<4>(vertices, connection),
        5 => by_tree::<5>(vertices, connection),
        6 => by_tree::<6>(vertices, connection),
        7 => by_tree::<7>(vertices, connection),
        8 => by_tree::<8>(vertices, connection),
        9 => by_tree::<9>(vertices, connection),
        10 => by_tree::<10>(vertices, connection),
        11 => by_tree::<11>(vertices, connection),
        12 => by_tree::<12>(vertices, connection),
        _ => brute_force(dof, vertices, connection),
    };
    symmetrize(n, &adj)
}

/// Adds the reverse of every edge and a self-loop at every vertex; sorts and dedups.
fn symmetrize(n: usize, adj: &[Vec<u32>]) -> Vec<Vec<u32>> {
    let mut sym: Vec<Vec<u32>> = (0..n).map(|v| vec![v as u32]).collect();
    for (v, list) in adj.iter().enumerate() {
        for &u in list.iter() {
            if u as usize != v {
                sym[v].push(u);
                sym[u as usize].push(v as u32);
            }
        }
    }
    for list in &mut sym {
        list.sort_unstable();
        list.dedup();
    }
    sym
}

fn by_tree<const K: usize>(vertices: &[f64], connection: Connection) -> Vec<Vec<u32>> {
    let points: Vec<[f64; K]> = vertices
        .chunks_exact(K)
        .map(|c| {
            let mut p = [0.0; K];
            p.copy_from_slice(c);
            p
        })
        .collect();
    let n = points.len();
    if n < 2 {
        return vec![Vec::new(); n];
    }
    let tree: ImmutableKdTree<f64, K> = match ImmutableKdTree::new_from_slice(&points) {
        Ok(t) => t,
        // the tree refuses some degenerate inputs; the exact search serves them all
        Err(_) => return brute_force(K, vertices, connection),
    };
    points
        .iter()
        .enumerate()
        .map(|(i, p)| {
            let items: Vec<(f64, usize)> = match connection {
                Connection::Knn { k } => {
                    let want = NonZeroUsize::new((k + 1).min(n)).expect("n ≥ 2");
                    tree.query(p)
                        .nearest_n::<SquaredEuclidean<f64>>(want)
                        .execute()
                        .into_iter()
                        .map(|r| (r.distance, r.item as usize))
                        .collect()
                }
                Connection::RDisc { radius } => tree
                    .query(p)
                    .within::<SquaredEuclidean<f64>>(radius * radius)
                    .execute()
                    .into_iter()
                    .map(|r| (r.distance, r.item as usize))
                    .collect(),
            };
            select(i, items, connection)
        })
        .collect()
}

fn brute_force(dof: usize, vertices: &[f64], connection: Connection) -> Vec<Vec<u32>> {
    let n = vertices.len() / dof;
    (0..n)
        .map(|i| {
            let a = &vertices[i * dof..(i + 1) * dof];
            let items: Vec<(f64, usize)> = (0..n)
                .map(|j| {
                    let b = &vertices[j * dof..(j + 1) * dof];
                    (a.iter().zip(b).map(|(x, y)| (x - y) * (x - y)).sum(), j)
                })
                .collect();
            select(i, items, connection)
        })
        .collect()
}

/// The neighbours of `i` among `(squared distance, index)` candidates: the `k` nearest others
/// (ties by index), or all others within the radius.
fn select(i: usize, mut items: Vec<(f64, usize)>, connection: Connection) -> Vec<u32> {
    items.retain(|&(_, j)| j != i);
    items.sort_by(|a, b| a.0.total_cmp(&b.0).then(a.1.cmp(&b.1)));
    match connection {
        Connection::Knn { k } => items.truncate(k),
        Connection::RDisc { radius } => items.retain(|&(d, _)| d <= radius * radius),
    }
    items.into_iter().map(|(_, j)| j as u32).collect()
}

#[cfg(test)]
mod tests {
    use super::*;

    fn grid(n: usize, dof: usize, seed: u64) -> Vec<f64> {
        // a simple deterministic LCG, enough for a test
        let mut s = seed;
        (0..n * dof)
            .map(|_| {
                s = s
                    .wrapping_mul(6364136223846793005)
                    .wrapping_add(1442695040888963407);
                (s >> 11) as f64 / (1u64 << 53) as f64
            })
            .collect()
    }

    #[test]
    fn tree_and_brute_force_agree() {
        for dof in [2, 4, 7] {
            let v = grid(300, dof, dof as u64);
            for c in [Connection::Knn { k: 10 }, Connection::RDisc { radius: 0.3 }] {
                let tree = connect(dof, &v, c);
                let brute = symmetrize(300, &brute_force(dof, &v, c));
                assert_eq!(tree, brute, "dof {dof}, {c:?}");
            }
        }
    }

    #[test]
    fn knn_is_symmetric_with_self_loops_and_at_least_k() {
        let v = grid(200, 3, 9);
        let adj = connect(3, &v, Connection::Knn { k: 8 });
        for (i, l) in adj.iter().enumerate() {
            assert!(l.contains(&(i as u32)));
            assert!(l.len() > 8, "vertex {i} has {} edges", l.len());
            for &j in l {
                assert!(adj[j as usize].contains(&(i as u32)));
            }
        }
    }

    #[test]
    fn tiny_inputs() {
        assert_eq!(
            connect(2, &[], Connection::default()),
            Vec::<Vec<u32>>::new()
        );
        assert_eq!(
            connect(2, &[0.0, 0.0], Connection::default()),
            vec![vec![0]]
        );
        assert_eq!(
            connect(1, &[0.0, 1.0], Connection::Knn { k: 50 }),
            vec![vec![0, 1], vec![0, 1]]
        );
    }
}
