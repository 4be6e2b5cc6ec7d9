//! A fused CPU engine for GNN-TE inference: the same network as [`GnnTe`], with its weights
//! copied out of the burn module and both stages computed by hand-fused kernels.
//!
//! Why: on these shapes (tens of thousands of edge rows, width 32, a 40-step obstacle sequence)
//! a tensor library spends most of its time writing and re-reading whole `[E, C]` intermediates
//! between small operations. The engine instead streams blocks of 64 rows through every layer
//! while they stay in cache, and folds what can be folded once per problem:
//!
//! * attention scores: `q·k_t = x·(W_q K_𝒪ᵀ) + b_q·K_𝒪ᵀ` for the obstacle keys and
//!   `q·k_self = rowdot(x·W_q W_kᵀ + r, x) + c` for the self key, so one `[C, 2C + T]` layer
//!   (`[W_q W_kᵀ | W_v | W_q K_𝒪ᵀ]`) yields the self score, the self value and all obstacle
//!   scores of a row;
//! * message passing on the real edges only (no padded slots), with the first layers split by
//!   input block as in [`GnnTe::encode`];
//! * edge embeddings on demand: the last loop's edge update, which only Stage 2 reads, is done
//!   for the `K` edges a step scores rather than for every edge, and with late edge attention
//!   at one loop the edge encoder's output is never stored at all (its first layer split by
//!   endpoint, its second multiplied into the node messages' edge block);
//! * Stage 1 on demand (`on_demand.rs`): with late edge attention and no node messages each
//!   vertex's encoding depends on it and the obstacles alone, so only the problem-wide part is
//!   computed up front and each vertex when a Stage 2 step first reads it.
//!
//! The engine is compiled three times, for AVX-512, AVX2 + FMA and the baseline instruction set,
//! and picks the best the CPU has at run time; on AVX-512 its dense layers run the intrinsic
//! kernels of `avx512.rs`, elsewhere the portable auto-vectorised ones of `kernels.rs`
//! (`dispatch.rs` picks). Its outputs match [`GnnTe::encode`] and
//! [`GnnTe::score`] up to float rounding (tests compare them); training stays on burn.

mod attention;
mod avx512;
mod dispatch;
mod edges;
mod encoder;
mod kernels;
mod layers;
mod on_demand;
mod scorer;
mod weights;

use attention::AttentionWeights;
use dispatch::{WithKernels, dispatch};
use encoder::{EdgeFold, SplitFirst};
use kernels::Kernels;
use weights::{Dense, dense_layers};

pub use on_demand::{OnDemandEncoding, OnDemandError};

use crate::input::GraphInput;
use crate::model::{GnnTe, GnnTeConfig};

/// Score given to padding slots (as the burn model's mask).
const NEG: f32 = -1.0e9;
/// Smallest scratch width.
const TILE_MIN: usize = kernels::TILE;

/// The output of the fused Stage 1, reused by every Stage 2 step of a plan.
#[derive(Debug, Clone)]
pub struct FusedEncoding {
    /// `[N, C]` vertex embeddings.
    pub x: Vec<f32>,
    /// `[E, C]` embeddings of the real edges, in slot order, before the last loop's edge
    /// update (Stage 2 applies it to the edges it scores; [`FusedGnnTe::edge_embeddings`]);
    /// empty when the edge encoder's output is never stored (late edge attention, one loop).
    y: Vec<f32>,
    /// `[N, 2C]` per-vertex terms of the edge encoder's first layer when `y` is not stored.
    encoder_terms: Vec<f32>,
    /// `[N, 2C]` per-vertex terms of the last edge update (with no loops the only one).
    last_update: Vec<f32>,
    /// `[T, C]` encoded obstacle tokens 𝒪 (with TE when it is on).
    pub obstacles: Vec<f32>,
    /// `[T, C]` temporal encoding.
    pub te: Vec<f32>,
    /// `[T, L]` what Stage 2 reads for each step of its window (as [`crate::Encoding::local`]).
    pub local: Vec<f32>,
    /// The edge attention blocks folded with this problem's obstacles, applied by Stage 2 to the
    /// edges it scores (with late edge attention; empty otherwise).
    late_edge_folds: Vec<attention::FoldedAttention>,
    /// `[N, K]` real edge of each slot, `None` for padding.
    slot_edges: Vec<Option<usize>>,
    /// `[N, K]` the vertex each slot leads to.
    targets: Vec<usize>,
    /// K.
    slots: usize,
    /// This encode's number, unique in the process (Stage 2's per-thread memory of the last
    /// vertex it scored is keyed by it; a clone keeps it, as it holds the same numbers).
    id: u64,
}

/// The number of the next encode ([`FusedEncoding::id`]).
static NEXT_ENCODING: std::sync::atomic::AtomicU64 = std::sync::atomic::AtomicU64::new(0);

/// A number no earlier encode of this process has.
fn next_encoding_id() -> u64 {
    NEXT_ENCODING.fetch_add(1, std::sync::atomic::Ordering::Relaxed)
}

/// GNN-TE with its weights copied out of burn, run by fused CPU kernels.
#[derive(Debug, Clone)]
pub struct FusedGnnTe {
    config: GnnTeConfig,
    obstacle_encoder: Vec<Dense>,
    node_encoder: Vec<Dense>,
    edge_encoder: Vec<Dense>,
    vertex_attention: Vec<AttentionWeights>,
    edge_attention: Vec<AttentionWeights>,
    node_first: SplitFirst,
    node_rest: Vec<Dense>,
    edge_first: SplitFirst,
    edge_rest: Vec<Dense>,
    /// The edge encoder for encodes that do not store its output.
    edge_fold: Option<EdgeFold>,
    /// Scorer's first layer on the edge embedding (with the bias).
    scorer_edge: Dense,
    /// Scorer's first layer on the window `[(2w+1)·C]`.
    scorer_window: Dense,
    scorer_rest: Vec<Dense>,
}

impl FusedGnnTe {
    /// Copies the weights of `model` (built from `config`).
    pub fn new(model: &GnnTe, config: &GnnTeConfig) -> FusedGnnTe {
        let c = config.width;
        let node = dense_layers(&model.node_message);
        let edge = dense_layers(&model.edge_update);
        let scorer = dense_layers(&model.scorer);
        let first = &scorer[0];
        let take_rows = |from: usize, to: usize, bias: bool| {
            let w: Vec<f32> = (from..to)
                .flat_map(|k| first.w[k * first.stride..k * first.stride + first.out].to_vec())
                .collect();
            Dense::from_parts(
                &w,
                bias.then_some(&first.b[..first.out]),
                to - from,
                first.out,
            )
        };
        let node_first = SplitFirst::new(&node[0], c, true);
        let edge_encoder = dense_layers(&model.edge_encoder);
        FusedGnnTe {
            config: config.clone(),
            obstacle_encoder: dense_layers(&model.obstacle_encoder),
            node_encoder: dense_layers(&model.node_encoder),
            edge_fold: EdgeFold::new(&edge_encoder, &node_first, config.dof),
            edge_encoder,
            vertex_attention: model
                .vertex_attention
                .iter()
                .map(AttentionWeights::new)
                .collect(),
            edge_attention: model
                .edge_attention
                .iter()
                .map(AttentionWeights::new)
                .collect(),
            node_first,
            node_rest: node[1..].to_vec(),
            edge_first: SplitFirst::new(&edge[0], c, false),
            edge_rest: edge[1..].to_vec(),
            scorer_edge: take_rows(0, c, true),
            scorer_window: take_rows(c, first.inp, false),
            scorer_rest: scorer[1..].to_vec(),
        }
    }

    /// The network's configuration.
    pub fn config(&self) -> &GnnTeConfig {
        &self.config
    }

    /// Whether an encode with `loops` loops reads the input's edge features: not with late edge
    /// attention at one loop or none, whose edge encodings Stage 2 makes from the vertices'
    /// ([`GraphInput::for_encode`] can then leave them out).
    pub fn reads_edge_features(&self, loops: usize) -> bool {
        !(self.config.ablation.late_edge_attention && loops <= 1 && self.edge_fold.is_some())
    }

    /// Stage 1 with `loops` message-passing rounds (as [`GnnTe::encode`]).
    pub fn encode(&self, input: &GraphInput, loops: usize) -> FusedEncoding {
        dispatch(Encode {
            net: self,
            input,
            loops,
        })
    }

    /// Stage 2: scores of the `K` slots of vertex `v` at step `t` (as [`GnnTe::score`]);
    /// padding slots get a large negative score.
    pub fn score(&self, enc: &FusedEncoding, v: usize, t: usize) -> Vec<f32> {
        dispatch(Score {
            net: self,
            encoding: enc,
            v,
            t,
        })
    }

    /// `[K, C]`: the final embeddings of the `K` slots of vertex `v` (zero rows for padding),
    /// before Stage 2's late edge attention (as [`GnnTe::encode`]'s `y` at `v`).
    pub fn edge_embeddings(&self, enc: &FusedEncoding, v: usize) -> Vec<f32> {
        dispatch(EdgeRows {
            net: self,
            encoding: enc,
            v,
        })
    }

    /// The widest row any scratch buffer holds for horizon `t`.
    fn widest(&self, t: usize) -> usize {
        let all = self
            .obstacle_encoder
            .iter()
            .chain(&self.node_encoder)
            .chain(&self.edge_encoder)
            .chain(&self.node_rest)
            .chain(&self.edge_rest)
            .chain(&self.scorer_rest)
            .chain([
                &self.node_first.from_vertices,
                &self.edge_first.from_vertices,
                &self.scorer_edge,
            ])
            .chain(
                self.vertex_attention
                    .iter()
                    .chain(&self.edge_attention)
                    .flat_map(|a| &a.feed_forward),
            )
            .map(|d| d.stride)
            .max()
            .unwrap_or(TILE_MIN);
        all.max((2 * self.config.width + t).div_ceil(TILE_MIN) * TILE_MIN)
            .max(t)
    }
}

/// Stage 1 as work for [`dispatch`].
struct Encode<'a> {
    net: &'a FusedGnnTe,
    input: &'a GraphInput,
    loops: usize,
}

impl WithKernels for Encode<'_> {
    type Output = FusedEncoding;
    #[inline(always)]
    fn run<K: Kernels>(self) -> FusedEncoding {
        self.net.encode_with::<K>(self.input, self.loops)
    }
}

/// The final edge embeddings at vertex `v`, as work for [`dispatch`].
struct EdgeRows<'a> {
    net: &'a FusedGnnTe,
    encoding: &'a FusedEncoding,
    v: usize,
}

impl WithKernels for EdgeRows<'_> {
    type Output = Vec<f32>;
    #[inline(always)]
    fn run<K: Kernels>(self) -> Vec<f32> {
        self.net.slot_embeddings::<K>(self.encoding, self.v)
    }
}

/// Stage 2 at vertex `v`, step `t`, as work for [`dispatch`].
struct Score<'a> {
    net: &'a FusedGnnTe,
    encoding: &'a FusedEncoding,
    v: usize,
    t: usize,
}

impl WithKernels for Score<'_> {
    type Output = Vec<f32>;
    #[inline(always)]
    fn run<K: Kernels>(self) -> Vec<f32> {
        self.net.score_with::<K>(self.encoding, self.v, self.t)
    }
}

#[cfg(test)]
mod tests {
    use std::sync::Arc;

    use dynaplan_roadmap::Connection;
    use dynaplan_scenario::{ArmLibrary, Environment, GeneratorConfig, ProblemGenerator};

    use super::kernels::Portable;
    use super::*;
    use crate::backend::ComputeBackend;

    #[test]
    fn every_instruction_set_path_computes_the_same_network() {
        let lib = Arc::new(ArmLibrary::new());
        let env = Environment::load("2arms", &lib).unwrap();
        let config = GeneratorConfig {
            samples: 50,
            connection: Connection::Knn { k: 6 },
            ..GeneratorConfig::default()
        };
        let g = ProblemGenerator::new(env, config, lib).unwrap();
        let p = g
            .generate_one(3, &dynaplan_eval::acceptance(false))
            .unwrap()
            .1
            .problem;
        let input = GraphInput::from_problem(&p).unwrap();
        let config = GnnTeConfig::for_problem(&p).unwrap();
        let model = config.init(&ComputeBackend::Flex.device());
        let fused = FusedGnnTe::new(&model, &config);
        let best = fused.encode(&input, 3);
        let close = |a: &[f32], b: &[f32]| {
            a.len() == b.len()
                && a.iter()
                    .zip(b)
                    .all(|(x, y)| (x - y).abs() <= 1e-4 * (1.0 + y.abs()))
        };
        for plain in [
            fused.encode_with::<Portable<false>>(&input, 3),
            fused.encode_with::<Portable<true>>(&input, 3),
        ] {
            assert!(close(&plain.x, &best.x) && close(&plain.y, &best.y));
            assert!(close(
                &fused.slot_embeddings::<Portable<false>>(&plain, 4),
                &fused.edge_embeddings(&best, 4)
            ));
            assert!(close(
                &fused.score_with::<Portable<false>>(&plain, 4, 2),
                &fused.score(&best, 4, 2)
            ));
        }
    }
}
