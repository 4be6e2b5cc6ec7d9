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
    /// `[E, 3d]` features of the real edges, in slot order; empty in an input built for an
    /// encode that never reads them ([`GraphInput::for_encode`]; [`GraphInput::edge_feature_rows`]
    /// gives them either way).
    pub edge_features: Vec<f32>,
    /// `[N·K]`: index of the real edge in each slot, `E` (one past the last) for padding.
    pub slot_edges: Vec<i64>,
    /// `E`, the number of real edges.
    pub edges: usize,
    /// `[T, o]` obstacle tokens.
    pub tokens: Vec<f32>,
    /// The roadmap vertices the rows stand for, when the input shows part of the roadmap
    /// ([`GraphInput::from_problem_within`]); `None`: row `i` is vertex `i`.
    pub subset: Option<VertexSubset>,
}

/// Which roadmap vertices an input shows: the roadmap vertex of each row and back.
#[derive(Debug, Clone, PartialEq, Eq)]
pub struct VertexSubset {
    /// The roadmap vertex of each input row, increasing.
    pub ids: Vec<u32>,
    /// The input row of each roadmap vertex (`u32::MAX`: not shown).
    rows: Vec<u32>,
}

impl VertexSubset {
    /// The input row of roadmap vertex `v`, if shown.
    pub fn row(&self, v: u32) -> Option<usize> {
        match self.rows.get(v as usize) {
            Some(&r) if r != u32::MAX => Some(r as usize),
            _ => None,
        }
    }
}

/// Why a problem gives no network input.
#[derive(Debug, Clone, PartialEq, Eq, thiserror::Error)]
#[non_exhaustive]
pub enum GraphInputError {
    /// The problem carries no obstacle observations (made with `Problem::new` and a checker
    /// alone); `Problem::in_world` or `Problem::with_observations` gives them.
    #[error("the problem has no obstacle observations for the learned planner to read")]
    NoObservations,
    /// A vertex subset with the wrong number of entries, or without the goal.
    #[error(
        "a vertex subset needs one entry per roadmap vertex ({vertices}; it has {entries}) and \
         must keep the goal"
    )]
    BadSubset {
        /// Entries given.
        entries: usize,
        /// Vertices of the roadmap.
        vertices: usize,
    },
}

impl GraphInput {
    /// The input for `problem` (its goal vertex marks the goal features).
    pub fn from_problem(problem: &Problem) -> Result<GraphInput, GraphInputError> {
        GraphInput::for_encode(problem, None, true)
    }

    /// [`Self::from_problem`], or with `keep` [`Self::from_problem_within`], with the edge
    /// features only when `edge_features` holds: an encode that never reads them (the fused
    /// engine's, [`crate::FusedGnnTe::reads_edge_features`]) saves writing `[E, 3d]` values.
    pub fn for_encode(
        problem: &Problem,
        keep: Option<&[bool]>,
        edge_features: bool,
    ) -> Result<GraphInput, GraphInputError> {
        let subset = keep.map(|keep| subset_of(problem, keep)).transpose()?;
        GraphInput::build(problem, subset, edge_features)
    }

    /// The input for the part of `problem`'s roadmap where `keep[v]` holds, with the edges
    /// between kept vertices only; [`GraphInput::subset`] maps its rows to roadmap vertices.
    /// `keep` must hold for the goal (its features are read) and have one entry per vertex.
    pub fn from_problem_within(
        problem: &Problem,
        keep: &[bool],
    ) -> Result<GraphInput, GraphInputError> {
        GraphInput::for_encode(problem, Some(keep), true)
    }

    /// `[E, 3d]`: the edge features, stored or (in an input built without them) derived from
    /// the vertices' configurations in the node features.
    pub fn edge_feature_rows(&self) -> std::borrow::Cow<'_, [f32]> {
        let d = self.dof;
        if self.edge_features.len() == self.edges * 3 * d {
            return std::borrow::Cow::Borrowed(&self.edge_features);
        }
        let q = |row: usize| &self.node_features[row * 4 * d..row * 4 * d + d];
        let mut out = Vec::with_capacity(self.edges * 3 * d);
        for (slot, _) in self.valid.iter().enumerate().filter(|(_, ok)| **ok) {
            let (qi, qj) = (q(slot / self.slots), q(self.neighbors[slot] as usize));
            out.extend(qj.iter().zip(qi).map(|(b, a)| b - a));
            out.extend_from_slice(qj);
            out.extend_from_slice(qi);
        }
        std::borrow::Cow::Owned(out)
    }

    fn build(
        problem: &Problem,
        subset: Option<VertexSubset>,
        with_edge_features: bool,
    ) -> Result<GraphInput, GraphInputError> {
        let (tokens, token_size) = obstacle_tokens(problem)?;
        let r = problem.roadmap();
        let d = r.dof();
        let n = subset.as_ref().map_or(r.len(), |s| s.ids.len());
        // roadmap vertex of input row i, and input row of roadmap vertex v
        let id = |i: usize| subset.as_ref().map_or(i as u32, |s| s.ids[i]);
        let row = |v: u32| subset.as_ref().map_or(Some(v as usize), |s| s.row(v));
        // the edges row `v` shows: (target row, target vertex)
        let shown = |v: usize| {
            r.neighbors(id(v))
                .iter()
                .filter_map(move |e| Some((row(e.to)?, e.to)))
        };
        let k = match &subset {
            None => r.max_degree(),
            Some(_) => (0..n).map(|v| shown(v).count()).max().unwrap_or(0),
        }
        .max(1);
        let goal = r.vertex(problem.goal());
        let mut node_features = Vec::with_capacity(n * 4 * d);
        for v in 0..n {
            push_node_features(r.vertex(id(v)), goal, &mut node_features);
        }
        let mut neighbors = vec![0i64; n * k];
        let mut valid = vec![false; n * k];
        let mut edge_features =
            Vec::with_capacity(if with_edge_features { n * k * 3 * d } else { 0 });
        let mut slot_edges = vec![0i64; n * k];
        let mut real = 0usize;
        for v in 0..n {
            let qi = r.vertex(id(v));
            let mut edges = shown(v);
            for s in 0..k {
                let slot = v * k + s;
                match edges.next() {
                    Some((to_row, to)) => {
                        neighbors[slot] = to_row as i64;
                        valid[slot] = true;
                        if with_edge_features {
                            let qj = r.vertex(to);
                            edge_features.extend(qj.iter().zip(qi).map(|(b, a)| (b - a) as f32));
                            edge_features.extend(qj.iter().map(|&x| x as f32));
                            edge_features.extend(qi.iter().map(|&x| x as f32));
                        }
                        slot_edges[slot] = real as i64;
                        real += 1;
                    }
                    None => {
                        neighbors[slot] = v as i64;
                        slot_edges[slot] = -1;
                    }
                }
            }
        }
        // padding slots point one past the last real edge
        for e in slot_edges.iter_mut().filter(|e| **e < 0) {
            *e = real as i64;
        }
        let horizon = problem.horizon();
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
            subset,
        })
    }

    /// The input row of roadmap vertex `v`, if the input shows it.
    pub fn row_of(&self, v: u32) -> Option<usize> {
        match &self.subset {
            None => ((v as usize) < self.vertices).then_some(v as usize),
            Some(s) => s.row(v),
        }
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

    /// The slot of edge `from → to` (roadmap vertices) in the neighbour table, if the input shows
    /// the edge.
    pub fn slot_of(&self, from: u32, to: u32) -> Option<usize> {
        let (from, to) = (self.row_of(from)?, self.row_of(to)?);
        let row = &self.neighbors[from * self.slots..(from + 1) * self.slots];
        let valid = &self.valid[from * self.slots..(from + 1) * self.slots];
        row.iter()
            .zip(valid)
            .position(|(&u, &ok)| ok && u == to as i64)
    }
}

/// Appends the node features of configuration `q` with goal `goal`: `[q, goal, q − goal,
/// (q − goal)²]`, `4d` values.
pub(crate) fn push_node_features(q: &[f64], goal: &[f64], out: &mut Vec<f32>) {
    out.extend(q.iter().map(|&x| x as f32));
    out.extend(goal.iter().map(|&x| x as f32));
    out.extend(q.iter().zip(goal).map(|(a, b)| (a - b) as f32));
    out.extend(q.iter().zip(goal).map(|(a, b)| ((a - b) * (a - b)) as f32));
}

/// `[T, o]`: `problem`'s obstacle tokens over its horizon, and the token size `o`.
pub(crate) fn obstacle_tokens(problem: &Problem) -> Result<(Vec<f32>, usize), GraphInputError> {
    let observations = problem
        .observations()
        .ok_or(GraphInputError::NoObservations)?;
    let (horizon, token_size) = (problem.horizon(), observations.token_size());
    let mut tokens = Vec::with_capacity(horizon * token_size);
    for t in 0..horizon {
        tokens.extend_from_slice(observations.obstacle_tokens(t));
    }
    Ok((tokens, token_size))
}

/// The subset of `problem`'s roadmap where `keep[v]` holds (it must hold for the goal).
fn subset_of(problem: &Problem, keep: &[bool]) -> Result<VertexSubset, GraphInputError> {
    let n = problem.roadmap().len();
    if keep.len() != n || !keep[problem.goal() as usize] {
        return Err(GraphInputError::BadSubset {
            entries: keep.len(),
            vertices: n,
        });
    }
    let ids: Vec<u32> = (0..n as u32).filter(|&v| keep[v as usize]).collect();
    let mut rows = vec![u32::MAX; n];
    for (i, &v) in ids.iter().enumerate() {
        rows[v as usize] = i as u32;
    }
    Ok(VertexSubset { ids, rows })
}
