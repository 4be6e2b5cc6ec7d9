//! Stage 1 of the fused engine: the encoders, the attention blocks over the obstacle sequence,
//! and message passing on the real edges.

use super::attention::{AttentionWeights, FoldedAttention, attend_rows};
use super::edges::{EdgeInput, Endpoints, MergeInto, merge_edge_mlp};
use super::kernels::Kernels;
use super::layers::{CHUNK, Scratch, mlp_all};
use super::weights::Dense;
use super::{FusedEncoding, FusedGnnTe};
use crate::input::GraphInput;
use crate::model::LocalInput;
use crate::temporal::temporal_encoding;

/// What Stage 1 computes once per problem whatever part of the roadmap it encodes: the encoded
/// obstacle tokens, the attention blocks folded with them, and what Stage 2 reads per step.
pub(super) struct ObstacleContext {
    /// `[T, C]` encoded obstacle tokens 𝒪 (with TE when it is on).
    pub(super) obstacles: Vec<f32>,
    /// `[T, C]` temporal encoding.
    pub(super) te: Vec<f32>,
    /// The vertex attention blocks folded with 𝒪.
    pub(super) vertex_folds: Vec<FoldedAttention>,
    /// The edge attention blocks folded with 𝒪.
    pub(super) edge_folds: Vec<FoldedAttention>,
    /// `[T, L]` what Stage 2 reads for each step of its window.
    pub(super) local: Vec<f32>,
}

/// Split first layer of a message MLP: `[x·(W_a + W_b) | x·(W_c − W_a) + b]` and `W_d` (if any).
#[derive(Debug, Clone)]
pub(super) struct SplitFirst {
    pub(super) from_vertices: Dense,
    pub(super) from_edge: Option<Dense>,
}

impl SplitFirst {
    pub(super) fn new(first: &Dense, c: usize, with_edge: bool) -> SplitFirst {
        let out = first.out;
        let row = |k: usize, j: usize| first.w[k * first.stride + j];
        let mut w = vec![0.0; c * 2 * out];
        for k in 0..c {
            for j in 0..out {
                w[k * 2 * out + j] = row(k, j) + row(c + k, j);
                w[k * 2 * out + out + j] = row(2 * c + k, j) - row(k, j);
            }
        }
        let mut b = vec![0.0; 2 * out];
        b[out..].copy_from_slice(&first.b[..out]);
        let from_edge = with_edge.then(|| {
            let wd: Vec<f32> = (0..c)
                .flat_map(|k| (0..out).map(move |j| (k, j)))
                .map(|(k, j)| row(3 * c + k, j))
                .collect();
            Dense::from_parts(&wd, None, c, out)
        });
        SplitFirst {
            from_vertices: Dense::from_parts(&w, Some(&b), c, 2 * out),
            from_edge,
        }
    }
}

/// The edge encoder rewritten for encodes that never store its output: its first layer split
/// by endpoint (its input is `[q_j − q_i, q_j, q_i]`), its second folded into the node
/// messages' `W_d`.
#[derive(Debug, Clone)]
pub(super) struct EdgeFold {
    /// The first layer as per-vertex terms of the configurations.
    pub(super) split: SplitFirst,
    /// `[W₂·W_d | b₂·W_d]`: the second layer through the node messages' edge block.
    pub(super) fold: Dense,
}

impl EdgeFold {
    /// `None` unless the edge encoder has two layers and the node messages read edges.
    pub(super) fn new(encoder: &[Dense], node_first: &SplitFirst, dof: usize) -> Option<EdgeFold> {
        let ([first, second], Some(wd)) = (encoder, &node_first.from_edge) else {
            return None;
        };
        let (c, out) = (second.inp, wd.out);
        let mut w = vec![0.0; second.inp * out];
        let mut b = vec![0.0; out];
        for j in 0..out {
            for m in 0..second.out {
                let wd_mj = wd.w[m * wd.stride + j];
                for k in 0..c {
                    w[k * out + j] += second.w[k * second.stride + m] * wd_mj;
                }
                b[j] += second.b[m] * wd_mj;
            }
        }
        Some(EdgeFold {
            split: SplitFirst::new(first, dof, false),
            fold: Dense::from_parts(&w, Some(&b), c, out),
        })
    }
}

impl FusedGnnTe {
    /// The problem-wide part of Stage 1 from the `[T, o]` obstacle tokens.
    #[inline(always)]
    pub(super) fn obstacle_context<K: Kernels>(
        &self,
        tokens: &[f32],
        token_size: usize,
        t: usize,
        s: &mut Scratch,
    ) -> ObstacleContext {
        let cfg = &self.config;
        let c = cfg.width;
        let te = temporal_encoding(t, c, cfg.te_base);
        let mut obstacles = mlp_all::<K>(&self.obstacle_encoder, tokens, token_size, t, s);
        if cfg.ablation.temporal_encoding {
            for (o, e) in obstacles.iter_mut().zip(&te) {
                *o += e;
            }
        }
        let fold = |blocks: &[AttentionWeights]| -> Vec<FoldedAttention> {
            blocks
                .iter()
                .map(|b| b.fold::<K>(&obstacles, t, c))
                .collect()
        };
        let vertex_folds = fold(&self.vertex_attention);
        let edge_folds = fold(&self.edge_attention);
        let local = match (cfg.ablation.local_obstacles, cfg.ablation.local_input) {
            (false, _) => te.clone(),
            (true, LocalInput::Encoded) => obstacles.clone(),
            (true, LocalInput::Raw) => {
                let mut raw = tokens.to_vec();
                if cfg.ablation.temporal_encoding {
                    let token_te = temporal_encoding(t, token_size, cfg.te_base);
                    for (o, e) in raw.iter_mut().zip(&token_te) {
                        *o += e;
                    }
                }
                raw
            }
        };
        ObstacleContext {
            obstacles,
            te,
            vertex_folds,
            edge_folds,
            local,
        }
    }

    #[inline(always)]
    pub(super) fn encode_with<K: Kernels>(
        &self,
        input: &GraphInput,
        loops: usize,
    ) -> FusedEncoding {
        let cfg = &self.config;
        let (c, n, t, k) = (cfg.width, input.vertices, input.horizon, input.slots);
        let widest = self.widest(t);
        let mut s = Scratch::new(widest);
        let ObstacleContext {
            obstacles,
            te,
            vertex_folds,
            edge_folds,
            local,
        } = self.obstacle_context::<K>(&input.tokens, input.token_size, t, &mut s);
        let mut x = mlp_all::<K>(
            &self.node_encoder,
            &input.node_features,
            4 * input.dof,
            n,
            &mut s,
        );
        let late = cfg.ablation.late_edge_attention;
        // At most one loop with late edge attention: the edge encoder's output is read in Stage 1
        // only through the node messages' W_d (or not at all), so it is never stored
        // (`EdgeInput::Encoded`); Stage 2 computes the embeddings of the edges it scores.
        let unstored = !self.reads_edge_features(loops);
        let mut y = if unstored {
            Vec::new()
        } else {
            mlp_all::<K>(
                &self.edge_encoder,
                &input.edge_feature_rows(),
                3 * input.dof,
                input.edges,
                &mut s,
            )
        };
        let mut xt = Vec::new();
        attend_rows::<K>(
            &self.vertex_attention,
            &vertex_folds,
            &mut x,
            c,
            &mut s,
            &mut xt,
        );
        if !late {
            attend_rows::<K>(
                &self.edge_attention,
                &edge_folds,
                &mut y,
                c,
                &mut s,
                &mut xt,
            );
        }
        // the real edges' endpoints
        let mut src = vec![0usize; input.edges];
        let mut dst = vec![0usize; input.edges];
        let mut slot_edges = vec![None; n * k];
        for (slot, _) in input.valid.iter().enumerate().filter(|(_, ok)| **ok) {
            let e = input.slot_edges[slot] as usize;
            src[e] = slot / k;
            dst[e] = input.neighbors[slot] as usize;
            slot_edges[slot] = Some(e);
        }
        let encoder_terms = match (&self.edge_fold, unstored) {
            (Some(f), true) => {
                let mut terms = Vec::new();
                let q = &input.node_features;
                append_terms::<K>(&f.split, q, 4 * input.dof, n, &mut terms, &mut s);
                terms
            }
            _ => Vec::new(),
        };
        let mut pq = vec![0.0; n * 2 * c];
        let edges = Endpoints {
            src: &src,
            dst: &dst,
        };
        for l in 0..loops {
            // x_i = max(x_i, max_j f_x(x_j − x_i, x_j, x_i, y_ij))
            self.vertex_terms::<K>(&self.node_first, &x, n, &mut pq, &mut s);
            let edge_input = match &self.edge_fold {
                Some(f) if unstored => EdgeInput::Encoded {
                    terms: &encoder_terms,
                    fold: &f.fold,
                },
                _ => EdgeInput::Embeddings(&y),
            };
            merge_edge_mlp::<K>(
                &self.node_first,
                &self.node_rest,
                edge_input,
                &pq,
                edges,
                MergeInto::Source(&mut x),
                c,
                &mut s,
            );
            // y_ij = max(y_ij, f_y(x_j − x_i, x_j, x_i)); the last loop's is left to Stage 2,
            // which needs it only for the edges it scores
            if l + 1 < loops {
                self.vertex_terms::<K>(&self.edge_first, &x, n, &mut pq, &mut s);
                merge_edge_mlp::<K>(
                    &self.edge_first,
                    &self.edge_rest,
                    EdgeInput::None,
                    &pq,
                    edges,
                    MergeInto::Edge(&mut y),
                    c,
                    &mut s,
                );
            }
        }
        // the last edge update (with no loops the only one), left to Stage 2
        let mut last_update = Vec::new();
        self.vertex_terms::<K>(&self.edge_first, &x, n, &mut last_update, &mut s);
        FusedEncoding {
            x,
            y,
            encoder_terms,
            last_update,
            obstacles,
            te,
            local,
            late_edge_folds: if late { edge_folds } else { Vec::new() },
            slot_edges,
            targets: input.neighbors.iter().map(|&j| j as usize).collect(),
            slots: k,
            id: super::next_encoding_id(),
        }
    }

    /// `[N, 2·out]`: each vertex's `[x·(W_a + W_b) | x·(W_c − W_a) + b]`, compact.
    #[inline(always)]
    fn vertex_terms<K: Kernels>(
        &self,
        split: &SplitFirst,
        x: &[f32],
        n: usize,
        pq: &mut Vec<f32>,
        s: &mut Scratch,
    ) {
        pq.clear();
        append_terms::<K>(split, x, self.config.width, n, pq, s);
    }
}

/// Appends to `pq` the split first layer's `[P | Q]` terms of `n` rows `ldx` apart of `x`
/// (their first `split`-input values read), compact.
#[inline(always)]
pub(super) fn append_terms<K: Kernels>(
    split: &SplitFirst,
    x: &[f32],
    ldx: usize,
    n: usize,
    pq: &mut Vec<f32>,
    s: &mut Scratch,
) {
    let d = &split.from_vertices;
    pq.reserve(n * d.out);
    for r0 in (0..n).step_by(CHUNK) {
        let m = CHUNK.min(n - r0);
        K::dense(&x[r0 * ldx..], ldx, m, d, &mut s.a);
        for r in 0..m {
            pq.extend_from_slice(&s.a[r * d.stride..r * d.stride + d.out]);
        }
    }
}
