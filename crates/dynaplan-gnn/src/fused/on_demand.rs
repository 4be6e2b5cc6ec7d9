//! Stage 1 on demand: for a network whose Stage 1 has no edge work and no node messages (zero
//! loops, late edge attention), every vertex's encoding depends on that vertex and the obstacles
//! alone, so only the problem-wide part is computed up front and each vertex's rows the first
//! time a Stage 2 step reads them (the scored vertex and the targets of its edges).
//!
//! A plan reads a few vertices' neighbourhoods (on the held-out hard kuka7 problems a
//! depth-first plan of the fast model ranks edges at about 3 vertices and reads about 100 of
//! the 1,002 vertices), so the encode of the whole roadmap, and the `[N, K]` neighbour table it
//! needs, are mostly work no step reads. The scores are those of the whole encode
//! ([`FusedGnnTe::encode`] then [`FusedGnnTe::score`]) up to float rounding (tested).

use std::sync::Arc;

use dynaplan_core::{Problem, Roadmap};

use super::attention::{FoldedAttention, attend_rows};
use super::dispatch::{WithKernels, dispatch};
use super::encoder::{ObstacleContext, append_terms};
use super::kernels::Kernels;
use super::layers::{CHUNK, Scratch, mlp_rows};
use super::scorer::{ScoredEdge, StepTables, return_step_buffers, scratch_for, take_step_buffers};
use super::{FusedGnnTe, next_encoding_id};
use crate::input::{GraphInputError, obstacle_tokens, push_node_features};

/// Why a network cannot encode on demand.
#[derive(Debug, Clone, PartialEq, Eq, thiserror::Error)]
#[non_exhaustive]
pub enum OnDemandError {
    /// The network's Stage 1 reads edges or passes messages
    /// ([`FusedGnnTe::encodes_per_vertex`] is false).
    #[error("only a network without node messages and with late edge attention encodes on demand")]
    NotPerVertex,
    /// The problem gives no network input.
    #[error(transparent)]
    Input(#[from] GraphInputError),
}

/// A problem's Stage 1, computed vertex by vertex as Stage 2 reads it
/// ([`FusedGnnTe::encode_on_demand`], [`FusedGnnTe::score_on_demand`]).
#[derive(Debug, Clone)]
pub struct OnDemandEncoding {
    roadmap: Arc<Roadmap>,
    /// The network's width `C`.
    width: usize,
    /// The goal configuration (every vertex's features read it).
    goal: Vec<f64>,
    /// Row of each roadmap vertex in the tables below (`u32::MAX`: not encoded yet).
    rows: Vec<u32>,
    /// `[rows, C]` vertex embeddings.
    x: Vec<f32>,
    /// `[rows, 2C]` per-vertex terms of the edge encoder's first layer.
    encoder_terms: Vec<f32>,
    /// `[rows, 2C]` per-vertex terms of the edge update.
    last_update: Vec<f32>,
    /// The vertex attention blocks folded with the problem's obstacles.
    vertex_folds: Vec<FoldedAttention>,
    /// The edge attention blocks folded with them, applied to the edges Stage 2 scores.
    late_edge_folds: Vec<FoldedAttention>,
    /// `[T, L]` what Stage 2 reads for each step of its window.
    local: Vec<f32>,
    /// This encode's number, unique in the process (as [`super::FusedEncoding`]'s).
    id: u64,
    /// Vertices of the current step still to encode, and their node features.
    pending: Vec<u32>,
    features: Vec<f32>,
}

impl OnDemandEncoding {
    /// How many vertices have been encoded so far.
    pub fn vertices_encoded(&self) -> usize {
        self.x.len() / self.width
    }

    /// `[C]`: the embedding of roadmap vertex `v`, if it has been encoded.
    pub fn vertex_embedding(&self, v: u32) -> Option<&[f32]> {
        let row = *self.rows.get(v as usize)?;
        let c = self.width;
        (row != u32::MAX).then(|| &self.x[row as usize * c..(row as usize + 1) * c])
    }

    /// The row of vertex `v` (encoded).
    fn row(&self, v: u32) -> usize {
        self.rows[v as usize] as usize
    }
}

impl FusedGnnTe {
    /// Whether an encode with `loops` loops is per vertex, so that it can be done on demand
    /// ([`Self::encode_on_demand`]): no loops, late edge attention and the edge encoder folded
    /// per vertex.
    pub fn encodes_per_vertex(&self, loops: usize) -> bool {
        loops == 0 && !self.reads_edge_features(loops)
    }

    /// The problem-wide part of Stage 1 (obstacles, attention folds, the window's input); the
    /// vertices are encoded by [`Self::score_on_demand`] as it reads them. An error for a
    /// network that is not per vertex at zero loops, or a problem without obstacle observations.
    pub fn encode_on_demand(&self, problem: &Problem) -> Result<OnDemandEncoding, OnDemandError> {
        if !self.encodes_per_vertex(0) {
            return Err(OnDemandError::NotPerVertex);
        }
        let (tokens, token_size) = obstacle_tokens(problem)?;
        Ok(dispatch(EncodeOnDemand {
            net: self,
            problem,
            tokens: &tokens,
            token_size,
        }))
    }

    /// Encodes `vertices` now where not encoded yet (to do the work before the first step, or
    /// to measure it); vertices the roadmap does not have are skipped.
    pub fn encode_vertices(&self, enc: &mut OnDemandEncoding, vertices: &[u32]) {
        dispatch(EncodeVertices {
            net: self,
            encoding: enc,
            vertices,
        })
    }

    /// Stage 2 at roadmap vertex `v`, step `t`: the scores of `v`'s roadmap edges in the
    /// roadmap's order ([`Roadmap::neighbors`]), encoding first the vertices they read that are
    /// not encoded yet. Empty for a vertex the roadmap does not have. `enc` must have been made
    /// by this network ([`Self::encode_on_demand`]), as a [`super::FusedEncoding`] for
    /// [`Self::score`].
    pub fn score_on_demand(&self, enc: &mut OnDemandEncoding, v: u32, t: usize) -> Vec<f32> {
        if v as usize >= enc.rows.len() {
            return Vec::new();
        }
        dispatch(ScoreOnDemand {
            net: self,
            encoding: enc,
            v,
            t,
        })
    }

    #[inline(always)]
    fn encode_on_demand_with<K: Kernels>(
        &self,
        problem: &Problem,
        tokens: &[f32],
        token_size: usize,
    ) -> OnDemandEncoding {
        let horizon = problem.horizon();
        let mut s = Scratch::new(self.widest(horizon));
        let ObstacleContext {
            vertex_folds,
            edge_folds,
            local,
            ..
        } = self.obstacle_context::<K>(tokens, token_size, horizon, &mut s);
        let roadmap = problem.roadmap_arc().clone();
        OnDemandEncoding {
            goal: roadmap.vertex(problem.goal()).to_vec(),
            rows: vec![u32::MAX; roadmap.len()],
            roadmap,
            width: self.config.width,
            x: Vec::new(),
            encoder_terms: Vec::new(),
            last_update: Vec::new(),
            vertex_folds,
            late_edge_folds: edge_folds,
            local,
            id: next_encoding_id(),
            pending: Vec::new(),
            features: Vec::new(),
        }
    }

    #[inline(always)]
    fn score_on_demand_with<K: Kernels>(
        &self,
        enc: &mut OnDemandEncoding,
        v: u32,
        t: usize,
    ) -> Vec<f32> {
        let mut b = take_step_buffers();
        let horizon = enc.local.len() / self.config.local_width().max(1);
        let s = scratch_for(&mut b.scratch, self.widest(horizon));
        self.encode_neighbourhood::<K>(enc, v, s, &mut b.xt);
        let roadmap = enc.roadmap.clone();
        let edges = roadmap.neighbors(v);
        let fill = |real: &mut Vec<ScoredEdge>| {
            real.extend(edges.iter().enumerate().map(|(i, e)| ScoredEdge {
                out: i,
                edge: 0,
                target: enc.row(e.to),
            }))
        };
        let tables = StepTables {
            id: enc.id,
            local: &enc.local,
            late_edge_folds: &enc.late_edge_folds,
            encoder_terms: &enc.encoder_terms,
            y: &[],
            last_update: &enc.last_update,
        };
        let scores = self.score_into::<K>(&tables, enc.row(v), edges.len(), fill, t, &mut b);
        return_step_buffers(b);
        scores
    }

    /// Encodes `v` and the targets of its edges where not encoded yet.
    #[inline(always)]
    fn encode_neighbourhood<K: Kernels>(
        &self,
        enc: &mut OnDemandEncoding,
        v: u32,
        s: &mut Scratch,
        xt: &mut Vec<f32>,
    ) {
        let roadmap = enc.roadmap.clone();
        let read = std::iter::once(v).chain(roadmap.neighbors(v).iter().map(|e| e.to));
        self.encode_pending::<K>(enc, read, s, xt);
    }

    /// Encodes the vertices of `read` not encoded yet, [`CHUNK`] rows at a time: node features,
    /// node encoder, vertex attention, and the per-vertex terms Stage 2 reads.
    #[inline(always)]
    fn encode_pending<K: Kernels>(
        &self,
        enc: &mut OnDemandEncoding,
        read: impl Iterator<Item = u32>,
        s: &mut Scratch,
        xt: &mut Vec<f32>,
    ) {
        let Some(fold) = &self.edge_fold else {
            return; // not per vertex: `encode_on_demand` made no encoding
        };
        let c = self.config.width;
        let d = enc.roadmap.dof();
        let next = enc.x.len() / c;
        enc.pending.clear();
        for u in read {
            let Some(row) = enc.rows.get_mut(u as usize) else {
                continue;
            };
            if *row == u32::MAX {
                *row = (next + enc.pending.len()) as u32;
                enc.pending.push(u);
            }
        }
        let roadmap = enc.roadmap.clone();
        for chunk in enc.pending.chunks(CHUNK) {
            let m = chunk.len();
            enc.features.clear();
            for &u in chunk {
                push_node_features(roadmap.vertex(u), &enc.goal, &mut enc.features);
            }
            let stride = self.node_encoder.last().map_or(4 * d, |l| l.stride);
            let out = mlp_rows::<K>(&self.node_encoder, &enc.features, 4 * d, m, s);
            let base = enc.x.len();
            for r in 0..m {
                enc.x.extend_from_slice(&out[r * stride..r * stride + c]);
            }
            let fresh = &mut enc.x[base..];
            attend_rows::<K>(&self.vertex_attention, &enc.vertex_folds, fresh, c, s, xt);
            append_terms::<K>(
                &self.edge_first,
                &enc.x[base..],
                c,
                m,
                &mut enc.last_update,
                s,
            );
            append_terms::<K>(
                &fold.split,
                &enc.features,
                4 * d,
                m,
                &mut enc.encoder_terms,
                s,
            );
        }
    }
}

/// [`FusedGnnTe::encode_on_demand`] as work for [`dispatch`].
struct EncodeOnDemand<'a> {
    net: &'a FusedGnnTe,
    problem: &'a Problem,
    tokens: &'a [f32],
    token_size: usize,
}

impl WithKernels for EncodeOnDemand<'_> {
    type Output = OnDemandEncoding;
    #[inline(always)]
    fn run<K: Kernels>(self) -> OnDemandEncoding {
        self.net
            .encode_on_demand_with::<K>(self.problem, self.tokens, self.token_size)
    }
}

/// [`FusedGnnTe::encode_vertices`] as work for [`dispatch`].
struct EncodeVertices<'a> {
    net: &'a FusedGnnTe,
    encoding: &'a mut OnDemandEncoding,
    vertices: &'a [u32],
}

impl WithKernels for EncodeVertices<'_> {
    type Output = ();
    #[inline(always)]
    fn run<K: Kernels>(self) {
        let horizon = self.encoding.local.len() / self.net.config.local_width().max(1);
        let mut s = Scratch::new(self.net.widest(horizon));
        let read = self.vertices.iter().copied();
        self.net
            .encode_pending::<K>(self.encoding, read, &mut s, &mut Vec::new());
    }
}

/// [`FusedGnnTe::score_on_demand`] as work for [`dispatch`].
struct ScoreOnDemand<'a> {
    net: &'a FusedGnnTe,
    encoding: &'a mut OnDemandEncoding,
    v: u32,
    t: usize,
}

impl WithKernels for ScoreOnDemand<'_> {
    type Output = Vec<f32>;
    #[inline(always)]
    fn run<K: Kernels>(self) -> Vec<f32> {
        self.net
            .score_on_demand_with::<K>(self.encoding, self.v, self.t)
    }
}
