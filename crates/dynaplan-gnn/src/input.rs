//! A problem as the network sees it: vertex and edge features, a fixed-width neighbour table,
//! and the obstacle token sequence.
//!
//! Shapes (N vertices, K the largest out-degree, T the horizon, d the ego's DoF, o the token
//! size):
//!
//! * node features `[N, 4d]`: `[v, v_goal, v − v_goal, (v − v_goal)²]`;
//! * neighbour table `[N, K]`: the targets of each vertex's edges in roadmap order (self-loop
//!   included), padded with the vertex itself; `valid[N, K]` marks the real slots;
//! * edge features `[E, 3d]` of the E real edges only: `[v_j − v_i, v_j, v_i]`, and
//!   `slot_edges[N·K]`, the real edge in each slot (`E` for padding), so that the costly
//!   per-edge stages run on real edges and only message passing sees the padded table;
//! * obstacle tokens `[T, o]`: the obstacle links' world positions at each step.

use dynaplan_core::Problem;

/// The network's input, as plain arrays.
#[derive(Debug, Clone, PartialEq)]
pub struct GraphInput {
    /// Vertices `N`.
    pub vertices: usize,
    /// Slots per vertex `K` (the largest out-degree).
    pub slots: usize,
    /// Ego degrees of freedom `d`.
    pub dof: usize,
    /// Horizon `T`.
    pub horizon: usize,
    /// Token size `o`.
    pub token_size: usize,
    /// `[N, 4d]` node features.
    pub node_features: Vec<f32>,
    /// `[N, K]` neighbour table (padding: the vertex itself).
    pub neighbors: Vec<i64>,
    /// `[N, K]` whether a slot is a real edge.
    pub valid: Vec<bool>,
    /// `[E, 3d]` features of the real edges, in slot order.
    pub edge_features: Vec<f32>,
    /// `[N·K]`: index of the real edge in each slot, `E` (one past the last) for padding.
    pub slot_edges: Vec<i64>,
    /// `E`, the number of real edges.
    pub edges: usize,
    /// `[T, o]` obstacle tokens.
    pub tokens: Vec<f32>,
}

/// Why a problem gives no network input.
#[derive(Debug, Clone, PartialEq, Eq, thiserror::Error)]
#[non_exhaustive]
pub enum GraphInputError {
    /// The problem carries no obstacle observations (made with `Problem::new` and a checker
    /// alone); `Problem::in_world` or `Problem::with_observations` gives them.
    #[error("the problem has no obstacle observations for the learned planner to read")]
    NoObservations,
}

impl GraphInput {
    /// The input for `problem` (its goal vertex marks the goal features).
    pub fn from_problem(problem: &Problem) -> Result<GraphInput, GraphInputError> {
        let r = problem.roadmap();
        let observations = problem
            .observations()
            .ok_or(GraphInputError::NoObservations)?;
        let (n, d) = (r.len(), r.dof());
        let k = r.max_degree().max(1);
        let goal = r.vertex(problem.goal());
        let mut node_features = Vec::with_capacity(n * 4 * d);
        for v in 0..n as u32 {
            let q = r.vertex(v);
            node_features.extend(q.iter().map(|&x| x as f32));
            node_features.extend(goal.iter().map(|&x| x as f32));
            node_features.extend(q.iter().zip(goal).map(|(a, b)| (a - b) as f32));
            node_features.extend(q.iter().zip(goal).map(|(a, b)| ((a - b) * (a - b)) as f32));
        }
        let mut neighbors = vec![0i64; n * k];
        let mut valid = vec![false; n * k];
        let mut edge_features = Vec::with_capacity(r.edge_count() * 3 * d);
        let mut slot_edges = vec![r.edge_count() as i64; n * k];
        let mut real = 0usize;
        for v in 0..n {
            let qi = r.vertex(v as u32);
            let edges = r.neighbors(v as u32);
            for s in 0..k {
                let slot = v * k + s;
                match edges.get(s) {
                    Some(e) => {
                        neighbors[slot] = e.to as i64;
                        valid[slot] = true;
                        let qj = r.vertex(e.to);
                        edge_features.extend(qj.iter().zip(qi).map(|(b, a)| (b - a) as f32));
                        edge_features.extend(qj.iter().map(|&x| x as f32));
                        edge_features.extend(qi.iter().map(|&x| x as f32));
                        slot_edges[slot] = real as i64;
                        real += 1;
                    }
                    None => neighbors[slot] = v as i64,
                }
            }
        }
        let horizon = problem.horizon();
        let token_size = observations.token_size();
        let mut tokens = Vec::with_capacity(horizon * token_size);
        for t in 0..horizon {
            tokens.extend_from_slice(observations.obstacle_tokens(t));
        }
        Ok(GraphInput {
            vertices: n,
            slots: k,
            dof: d,
            horizon,
            token_size,
            node_features,
            neighbors,
            valid,
            edge_features,
            slot_edges,
            edges: real,
            tokens,
        })
    }

    /// The same input with `slots ≥ self.slots` slots per vertex (more padding): inputs of several
    /// problems padded to one slot count batch together; the network's output does not change.
    pub fn padded_to(&self, slots: usize) -> GraphInput {
        let (n, k) = (self.vertices, self.slots);
        let slots = slots.max(k);
        let mut out = GraphInput {
            slots,
            neighbors: Vec::with_capacity(n * slots),
            valid: Vec::with_capacity(n * slots),
            slot_edges: Vec::with_capacity(n * slots),
            ..self.clone()
        };
        for v in 0..n {
            let row = v * k..(v + 1) * k;
            out.neighbors
                .extend_from_slice(&self.neighbors[row.clone()]);
            out.neighbors
                .extend(std::iter::repeat_n(v as i64, slots - k));
            out.valid.extend_from_slice(&self.valid[row.clone()]);
            out.valid.extend(std::iter::repeat_n(false, slots - k));
            out.slot_edges.extend_from_slice(&self.slot_edges[row]);
            out.slot_edges
                .extend(std::iter::repeat_n(self.edges as i64, slots - k));
        }
        out
    }

    /// The slot of edge `from → to` in the neighbour table, if the edge exists.
    pub fn slot_of(&self, from: u32, to: u32) -> Option<usize> {
        let row = &self.neighbors[from as usize * self.slots..(from as usize + 1) * self.slots];
        let valid = &self.valid[from as usize * self.slots..(from as usize + 1) * self.slots];
        row.iter()
            .zip(valid)
            .position(|(&u, &ok)| ok && u == to as i64)
    }
}
