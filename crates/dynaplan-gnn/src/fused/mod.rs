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
//!   input block as in [`GnnTe::encode`].
//!
//! The engine is compiled three times, for AVX-512, AVX2 + FMA and the baseline instruction set,
//! and picks the best the CPU has at run time; on AVX-512 its dense layers run the intrinsic
//! kernels of `avx512.rs`, elsewhere the portable auto-vectorised ones of `kernels.rs`. Its outputs match [`GnnTe::encode`] and
//! [`GnnTe::score`] up to float rounding (tests compare them); training stays on burn.

mod avx512;
mod kernels;
mod weights;

#[cfg(target_arch = "x86_64")]
use kernels::Avx512Kernels;
use kernels::{
    Kernels, LANES, Portable, exp_nonpositive, lane_row, lane_row_mut, larger, layer_norm_fm, relu,
};
use weights::{Dense, DenseFm, Norm, dense_layers, matmul, transpose, values};

use crate::attention::ObstacleAttention;
use crate::input::GraphInput;
use crate::model::{GnnTe, GnnTeConfig};
use crate::temporal::temporal_encoding;

/// Score given to padding slots (as the burn model's mask).
const NEG: f32 = -1.0e9;
/// Rows streamed through the layers at a time.
const CHUNK: usize = 64;

/// One attention block's weights (the obstacle-dependent parts are folded per problem).
#[derive(Debug, Clone)]
struct AttentionWeights {
    wq: Vec<f32>,
    bq: Vec<f32>,
    wk: Vec<f32>,
    bk: Vec<f32>,
    wv: Vec<f32>,
    bv: Vec<f32>,
    key: Dense,
    value: Dense,
    norm_attention: Norm,
    feed_forward: Vec<Dense>,
    /// The same feed-forward layers, transposed for feature-major blocks.
    feed_forward_fm: Vec<DenseFm>,
    norm_output: Norm,
}

impl AttentionWeights {
    fn new(a: &ObstacleAttention) -> AttentionWeights {
        let bias = |l: &burn::nn::Linear, n: usize| {
            l.bias
                .as_ref()
                .map(|b| values(b.val()))
                .unwrap_or_else(|| vec![0.0; n])
        };
        let c = a.query.weight.val().dims()[0];
        let feed_forward = dense_layers(&a.feed_forward);
        let feed_forward_fm = feed_forward
            .iter()
            .map(|d| {
                let w: Vec<f32> = (0..d.inp)
                    .flat_map(|k| d.w[k * d.stride..k * d.stride + d.out].to_vec())
                    .collect();
                DenseFm {
                    outs: d.out,
                    inp: d.inp,
                    wt: transpose(&w, d.inp, d.out),
                    bias: Some(d.b[..d.out].to_vec()),
                }
            })
            .collect();
        AttentionWeights {
            wq: values(a.query.weight.val()),
            bq: bias(&a.query, c),
            wk: values(a.key.weight.val()),
            bk: bias(&a.key, c),
            wv: values(a.value.weight.val()),
            bv: bias(&a.value, c),
            key: Dense::from_linear(&a.key),
            value: Dense::from_linear(&a.value),
            norm_attention: Norm::from_layer_norm(&a.norm_attention),
            feed_forward,
            feed_forward_fm,
            norm_output: Norm::from_layer_norm(&a.norm_output),
        }
    }
}

/// An attention block folded with one problem's obstacle tokens, with every weight transposed
/// for feature-major blocks.
#[derive(Debug)]
struct FoldedAttention<'a> {
    /// `x → [x·W_q W_kᵀ + r | x·W_v + b_v | scores over 𝒪]`: `C` inputs, `2C + T` outputs.
    combined: DenseFm,
    /// Constant part of the self score.
    self_constant: f32,
    /// The obstacle values: `T` attention weights in, `C` out.
    values: DenseFm,
    weights: &'a AttentionWeights,
}

impl AttentionWeights {
    /// Folds the block with the encoded obstacle tokens `obstacles: [T, C]`.
    #[inline(always)]
    fn fold<K: Kernels>(&self, obstacles: &[f32], t: usize, c: usize) -> FoldedAttention<'_> {
        let scale = 1.0 / (c as f32).sqrt();
        let mut keys = vec![0.0; t * self.key.stride];
        K::dense(obstacles, c, t, &self.key, &mut keys);
        let mut vals = vec![0.0; t * self.value.stride];
        K::dense(obstacles, c, t, &self.value, &mut vals);
        let compact = |m: &[f32], stride: usize| -> Vec<f32> {
            (0..t)
                .flat_map(|i| m[i * stride..i * stride + c].to_vec())
                .collect()
        };
        let (keys, vals) = (
            compact(&keys, self.key.stride),
            compact(&vals, self.value.stride),
        );
        // W_q W_kᵀ: [C, C]; W_q K_𝒪ᵀ: [C, T]
        let qk = matmul(&self.wq, &transpose(&self.wk, c, c), c, c, c);
        let qo = matmul(&self.wq, &transpose(&keys, t, c), c, c, t);
        let width = 2 * c + t;
        let mut w = vec![0.0; c * width];
        for k in 0..c {
            for j in 0..c {
                w[k * width + j] = qk[k * c + j] * scale;
                w[k * width + c + j] = self.wv[k * c + j];
            }
            for j in 0..t {
                w[k * width + 2 * c + j] = qo[k * t + j] * scale;
            }
        }
        let mut b = vec![0.0; width];
        // r = W_q b_k + W_k b_q, scaled
        for k in 0..c {
            let dot = |m: &[f32], v: &[f32]| (0..c).map(|j| m[k * c + j] * v[j]).sum::<f32>();
            b[k] = (dot(&self.wq, &self.bk) + dot(&self.wk, &self.bq)) * scale;
            b[c + k] = self.bv[k];
        }
        for j in 0..t {
            b[2 * c + j] = (0..c).map(|k| self.bq[k] * keys[j * c + k]).sum::<f32>() * scale;
        }
        FoldedAttention {
            combined: DenseFm {
                outs: width,
                inp: c,
                wt: transpose(&w, c, width),
                bias: Some(b),
            },
            self_constant: (0..c).map(|k| self.bq[k] * self.bk[k]).sum::<f32>() * scale,
            values: DenseFm {
                outs: c,
                inp: t,
                wt: transpose(&vals, t, c),
                bias: None,
            },
            weights: self,
        }
    }
}

/// Scratch buffers for a block of [`CHUNK`] rows.
struct Scratch {
    a: Vec<f32>,
    b: Vec<f32>,
    c: Vec<f32>,
}

impl Scratch {
    fn new(width: usize) -> Scratch {
        Scratch {
            a: vec![0.0; CHUNK * width],
            b: vec![0.0; CHUNK * width],
            c: vec![0.0; CHUNK * width],
        }
    }
}

impl FoldedAttention<'_> {
    /// Applies the block in place to a feature-major block `xt: [C, LANES]`.
    #[inline(always)]
    fn apply<K: Kernels>(&self, xt: &mut [f32], c: usize, s: &mut Scratch) {
        let t = self.values.inp;
        let width = self.combined.outs;
        K::dense_fm(&self.combined, xt, &mut s.a);
        // self score of each lane
        let mut self_score = [self.self_constant; LANES];
        for k in 0..c {
            let (g, x) = (lane_row(&s.a, k), lane_row(xt, k));
            for l in 0..LANES {
                self_score[l] += g[l] * x[l];
            }
        }
        // softmax over [self, 𝒪_0 … 𝒪_{T−1}] lane by lane: probabilities over the scores
        let scores = &mut s.a[2 * c * LANES..width * LANES];
        let mut top = self_score;
        for k in 0..t {
            let row = lane_row(scores, k);
            for l in 0..LANES {
                top[l] = larger(top[l], row[l]);
            }
        }
        let mut total = [0.0f32; LANES];
        for k in 0..t {
            let row = lane_row_mut(scores, k);
            for l in 0..LANES {
                row[l] = exp_nonpositive(row[l] - top[l]);
                total[l] += row[l];
            }
        }
        let mut self_weight = [0.0f32; LANES];
        let mut inv = [0.0f32; LANES];
        for l in 0..LANES {
            let e = exp_nonpositive(self_score[l] - top[l]);
            inv[l] = 1.0 / (total[l] + e);
            self_weight[l] = e * inv[l];
        }
        for k in 0..t {
            let row = lane_row_mut(scores, k);
            for l in 0..LANES {
                row[l] *= inv[l];
            }
        }
        // h = LN(x + a_self·v_self + a_obs·V_𝒪)
        K::dense_fm(&self.values, &s.a[2 * c * LANES..], &mut s.b);
        for k in 0..c {
            let (v, att) = (lane_row(&s.a, c + k), lane_row(&s.b, k));
            let x = lane_row_mut(xt, k);
            for l in 0..LANES {
                x[l] += self_weight[l] * v[l] + att[l];
            }
        }
        layer_norm_fm(xt, c, &self.weights.norm_attention);
        // out = LN(h + FF(h)); `in_c` says which scratch buffer holds the current layer's input
        let mut in_c: Option<bool> = None;
        let layers = &self.weights.feed_forward_fm;
        for (i, layer) in layers.iter().enumerate() {
            let (input, output): (&[f32], &mut Vec<f32>) = match in_c {
                None => (xt, &mut s.b),
                Some(false) => (&s.b, &mut s.c),
                Some(true) => (&s.c, &mut s.b),
            };
            K::dense_fm(layer, input, output);
            if i + 1 < layers.len() {
                relu(&mut output[..layer.outs * LANES]);
            }
            in_c = Some(!in_c.unwrap_or(true));
        }
        let ff: &[f32] = match in_c {
            Some(false) => &s.b,
            Some(true) => &s.c,
            // no feed-forward layers: FF is the identity
            None => {
                s.b[..c * LANES].copy_from_slice(&xt[..c * LANES]);
                &s.b
            }
        };
        for k in 0..c {
            let f = lane_row(ff, k);
            let x = lane_row_mut(xt, k);
            for l in 0..LANES {
                x[l] += f[l];
            }
        }
        layer_norm_fm(xt, c, &self.weights.norm_output);
    }
}

/// An MLP (ReLU between layers) on `rows` rows of `x` (row stride `ldx`); the result lies in one
/// of the scratch buffers with the last layer's stride.
#[inline(always)]
fn mlp_rows<'s, K: Kernels>(
    layers: &[Dense],
    x: &[f32],
    ldx: usize,
    rows: usize,
    s: &'s mut Scratch,
) -> &'s [f32] {
    let (first, rest) = layers.split_first().expect("an MLP has a layer");
    K::dense(x, ldx, rows, first, &mut s.b);
    after_first::<K>(rest, first.stride, rows, &mut s.b, &mut s.c)
}

/// The layers after the first of an MLP, on the first layer's output in `cur` (row stride
/// `stride`): ReLU, layer, ReLU, layer, … Returns the buffer holding the result.
#[inline(always)]
fn after_first<'s, K: Kernels>(
    rest: &[Dense],
    stride: usize,
    rows: usize,
    cur: &'s mut Vec<f32>,
    other: &'s mut Vec<f32>,
) -> &'s [f32] {
    if !rest.is_empty() {
        relu(&mut cur[..rows * stride]);
    }
    after_relu::<K>(rest, stride, rows, cur, other)
}

/// [`after_first`] on an output that is already through its ReLU: layer, ReLU, layer, …
#[inline(always)]
fn after_relu<'s, K: Kernels>(
    rest: &[Dense],
    mut stride: usize,
    rows: usize,
    mut cur: &'s mut Vec<f32>,
    mut other: &'s mut Vec<f32>,
) -> &'s [f32] {
    for (i, d) in rest.iter().enumerate() {
        if i > 0 {
            relu(&mut cur[..rows * stride]);
        }
        K::dense(cur, stride, rows, d, other);
        std::mem::swap(&mut cur, &mut other);
        stride = d.stride;
    }
    cur
}

/// An MLP applied to every row of `[rows, inp]` → `[rows, C]` (compact, stride = out).
#[inline(always)]
fn mlp_all<K: Kernels>(
    layers: &[Dense],
    x: &[f32],
    inp: usize,
    rows: usize,
    s: &mut Scratch,
) -> Vec<f32> {
    let out = layers.last().map_or(inp, |d| d.out);
    let mut result = vec![0.0; rows * out];
    for r0 in (0..rows).step_by(CHUNK) {
        let n = CHUNK.min(rows - r0);
        let stride = layers.last().map_or(inp, |d| d.stride);
        let y = mlp_rows::<K>(layers, &x[r0 * inp..], inp, n, s);
        for r in 0..n {
            result[(r0 + r) * out..(r0 + r + 1) * out]
                .copy_from_slice(&y[r * stride..r * stride + out]);
        }
    }
    result
}

/// The output of the fused Stage 1, reused by every Stage 2 step of a plan.
#[derive(Debug, Clone)]
pub struct FusedEncoding {
    /// `[N, C]` vertex embeddings.
    pub x: Vec<f32>,
    /// `[E, C]` embeddings of the real edges, in slot order.
    pub y: Vec<f32>,
    /// `[T, C]` encoded obstacle tokens 𝒪 (with TE when it is on).
    pub obstacles: Vec<f32>,
    /// `[T, C]` temporal encoding.
    pub te: Vec<f32>,
    /// `[N, K]` real edge of each slot, `None` for padding.
    slot_edges: Vec<Option<usize>>,
    /// K.
    slots: usize,
}

/// Split first layer of a message MLP: `[x·(W_a + W_b) | x·(W_c − W_a) + b]` and `W_d` (if any).
#[derive(Debug, Clone)]
struct SplitFirst {
    from_vertices: Dense,
    from_edge: Option<Dense>,
}

impl SplitFirst {
    fn new(first: &Dense, c: usize, with_edge: bool) -> SplitFirst {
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
    /// Scorer's first layer on the edge embedding (with the bias).
    scorer_edge: Dense,
    /// Scorer's first layer on the window `[(2w+1)·C]`.
    scorer_window: Dense,
    scorer_rest: Vec<Dense>,
}

/// Which instruction set the engine runs with on this CPU.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
enum Isa {
    Avx512,
    Avx2,
    Baseline,
}

fn isa() -> Isa {
    #[cfg(target_arch = "x86_64")]
    {
        if std::arch::is_x86_feature_detected!("avx512f")
            && std::arch::is_x86_feature_detected!("fma")
        {
            return Isa::Avx512;
        }
        if std::arch::is_x86_feature_detected!("avx2") && std::arch::is_x86_feature_detected!("fma")
        {
            return Isa::Avx2;
        }
    }
    Isa::Baseline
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
        FusedGnnTe {
            config: config.clone(),
            obstacle_encoder: dense_layers(&model.obstacle_encoder),
            node_encoder: dense_layers(&model.node_encoder),
            edge_encoder: dense_layers(&model.edge_encoder),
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
            node_first: SplitFirst::new(&node[0], c, true),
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

    /// Stage 1 with `loops` message-passing rounds (as [`GnnTe::encode`]).
    pub fn encode(&self, input: &GraphInput, loops: usize) -> FusedEncoding {
        match isa() {
            #[cfg(target_arch = "x86_64")]
            // SAFETY: `isa()` checked that the CPU has AVX-512F and FMA.
            Isa::Avx512 => unsafe { self.encode_avx512(input, loops) },
            #[cfg(target_arch = "x86_64")]
            // SAFETY: `isa()` checked that the CPU has AVX2 and FMA.
            Isa::Avx2 => unsafe { self.encode_avx2(input, loops) },
            _ => self.encode_with::<Portable<false>>(input, loops),
        }
    }

    #[cfg(target_arch = "x86_64")]
    #[target_feature(enable = "avx512f,avx2,fma")]
    fn encode_avx512(&self, input: &GraphInput, loops: usize) -> FusedEncoding {
        self.encode_with::<Avx512Kernels>(input, loops)
    }

    #[cfg(target_arch = "x86_64")]
    #[target_feature(enable = "avx2,fma")]
    fn encode_avx2(&self, input: &GraphInput, loops: usize) -> FusedEncoding {
        self.encode_with::<Portable<true>>(input, loops)
    }

    #[inline(always)]
    fn encode_with<K: Kernels>(&self, input: &GraphInput, loops: usize) -> FusedEncoding {
        let cfg = &self.config;
        let (c, n, t, k) = (cfg.width, input.vertices, input.horizon, input.slots);
        let widest = self.widest(t);
        let mut s = Scratch::new(widest);
        let te = temporal_encoding(t, c, cfg.te_base);
        let mut obstacles = mlp_all::<K>(
            &self.obstacle_encoder,
            &input.tokens,
            input.token_size,
            t,
            &mut s,
        );
        if cfg.ablation.temporal_encoding {
            for (o, e) in obstacles.iter_mut().zip(&te) {
                *o += e;
            }
        }
        let mut x = mlp_all::<K>(
            &self.node_encoder,
            &input.node_features,
            4 * input.dof,
            n,
            &mut s,
        );
        let mut y = mlp_all::<K>(
            &self.edge_encoder,
            &input.edge_features,
            3 * input.dof,
            input.edges,
            &mut s,
        );
        for (blocks, rows) in [
            (&self.vertex_attention, &mut x),
            (&self.edge_attention, &mut y),
        ] {
            let folded: Vec<FoldedAttention> = blocks
                .iter()
                .map(|b| b.fold::<K>(&obstacles, t, c))
                .collect();
            if folded.is_empty() {
                continue;
            }
            let mut xt = vec![0.0f32; c * LANES];
            for chunk in rows.chunks_mut(LANES * c) {
                if chunk.len() < LANES * c {
                    // the last, partial block: its unused lanes start as zeros
                    xt.fill(0.0);
                }
                for (r, row) in chunk.chunks_exact(c).enumerate() {
                    for (v, &x) in xt[r..].iter_mut().step_by(LANES).zip(row) {
                        *v = x;
                    }
                }
                for f in &folded {
                    f.apply::<K>(&mut xt, c, &mut s);
                }
                for (r, row) in chunk.chunks_exact_mut(c).enumerate() {
                    for (x, &v) in row.iter_mut().zip(xt[r..].iter().step_by(LANES)) {
                        *x = v;
                    }
                }
            }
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
        let mut pq = vec![0.0; n * 2 * c];
        let edges = Endpoints {
            src: &src,
            dst: &dst,
        };
        for _ in 0..loops {
            // x_i = max(x_i, max_j f_x(x_j − x_i, x_j, x_i, y_ij))
            self.vertex_terms::<K>(&self.node_first, &x, n, &mut pq, &mut s);
            merge_edge_mlp::<K>(
                &self.node_first,
                &self.node_rest,
                Some(&y),
                &pq,
                edges,
                MergeInto::Source(&mut x),
                c,
                &mut s,
            );
            // y_ij = max(y_ij, f_y(x_j − x_i, x_j, x_i))
            self.vertex_terms::<K>(&self.edge_first, &x, n, &mut pq, &mut s);
            merge_edge_mlp::<K>(
                &self.edge_first,
                &self.edge_rest,
                None,
                &pq,
                edges,
                MergeInto::Edge(&mut y),
                c,
                &mut s,
            );
        }
        FusedEncoding {
            x,
            y,
            obstacles,
            te,
            slot_edges,
            slots: k,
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
        let c = self.config.width;
        let d = &split.from_vertices;
        pq.resize(n * d.out, 0.0);
        for r0 in (0..n).step_by(CHUNK) {
            let m = CHUNK.min(n - r0);
            K::dense(&x[r0 * c..], c, m, d, &mut s.a);
            for r in 0..m {
                pq[(r0 + r) * d.out..(r0 + r + 1) * d.out]
                    .copy_from_slice(&s.a[r * d.stride..r * d.stride + d.out]);
            }
        }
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

    /// Stage 2: scores of the `K` slots of vertex `v` at step `t` (as [`GnnTe::score`]);
    /// padding slots get a large negative score.
    pub fn score(&self, enc: &FusedEncoding, v: usize, t: usize) -> Vec<f32> {
        match isa() {
            #[cfg(target_arch = "x86_64")]
            // SAFETY: `isa()` checked that the CPU has AVX-512F and FMA.
            Isa::Avx512 => unsafe { self.score_avx512(enc, v, t) },
            #[cfg(target_arch = "x86_64")]
            // SAFETY: `isa()` checked that the CPU has AVX2 and FMA.
            Isa::Avx2 => unsafe { self.score_avx2(enc, v, t) },
            _ => self.score_with::<Portable<false>>(enc, v, t),
        }
    }

    #[cfg(target_arch = "x86_64")]
    #[target_feature(enable = "avx512f,avx2,fma")]
    fn score_avx512(&self, enc: &FusedEncoding, v: usize, t: usize) -> Vec<f32> {
        self.score_with::<Avx512Kernels>(enc, v, t)
    }

    #[cfg(target_arch = "x86_64")]
    #[target_feature(enable = "avx2,fma")]
    fn score_avx2(&self, enc: &FusedEncoding, v: usize, t: usize) -> Vec<f32> {
        self.score_with::<Portable<true>>(enc, v, t)
    }

    #[inline(always)]
    fn score_with<K: Kernels>(&self, enc: &FusedEncoding, v: usize, t: usize) -> Vec<f32> {
        let c = self.config.width;
        let k = enc.slots;
        let horizon = enc.obstacles.len() / c;
        let w = self.config.window as i64;
        let source = if self.config.ablation.local_obstacles {
            &enc.obstacles
        } else {
            &enc.te
        };
        let window: Vec<f32> = (-w..=w)
            .flat_map(|d| {
                let s = (t as i64 + d).clamp(0, horizon as i64 - 1) as usize;
                source[s * c..(s + 1) * c].iter().copied()
            })
            .collect();
        let mut from_window = vec![0.0; self.scorer_window.stride];
        K::dense(
            &window,
            window.len(),
            1,
            &self.scorer_window,
            &mut from_window,
        );
        let slots = &enc.slot_edges[v * k..(v + 1) * k];
        let real: Vec<(usize, usize)> = slots
            .iter()
            .enumerate()
            .filter_map(|(s, e)| e.map(|e| (s, e)))
            .collect();
        let rows: Vec<f32> = real
            .iter()
            .flat_map(|&(_, e)| enc.y[e * c..(e + 1) * c].iter().copied())
            .collect();
        let mut out = vec![NEG; k];
        let mut s = Scratch::new(self.widest(horizon));
        for (i0, chunk) in real.chunks(CHUNK).enumerate() {
            let m = chunk.len();
            let stride = self.scorer_edge.stride;
            K::dense(&rows[i0 * CHUNK * c..], c, m, &self.scorer_edge, &mut s.b);
            for r in 0..m {
                for (a, b) in s.b[r * stride..(r + 1) * stride]
                    .iter_mut()
                    .zip(&from_window)
                {
                    *a += b;
                }
            }
            let sc = after_first::<K>(&self.scorer_rest, stride, m, &mut s.b, &mut s.c);
            let ss = self.scorer_rest.last().map_or(stride, |d| d.stride);
            for (r, &(slot, _)) in chunk.iter().enumerate() {
                out[slot] = sc[r * ss];
            }
        }
        out
    }
}

/// Smallest scratch width.
const TILE_MIN: usize = kernels::TILE;

/// The two endpoints of every real edge, in edge order.
#[derive(Clone, Copy)]
struct Endpoints<'a> {
    /// Source vertex i of edge (i → j).
    src: &'a [usize],
    /// Target vertex j of edge (i → j).
    dst: &'a [usize],
}

/// Where [`merge_edge_mlp`] max-merges each edge's output row.
enum MergeInto<'a> {
    /// Into the edge's source vertex: `[N, C]` vertex embeddings.
    Source(&'a mut [f32]),
    /// Into the edge itself: `[E, C]` edge embeddings.
    Edge(&'a mut [f32]),
}

/// Half a message-passing loop: for every real edge (i → j), the message MLP on
/// `y_ij·W_d + P[j] + Q[i]` (the split first layer: `pq` holds `[P | Q]` per vertex,
/// `edge_input` the edge embeddings when the first layer reads them), max-merged into `into`.
#[allow(clippy::too_many_arguments)]
#[inline(always)]
fn merge_edge_mlp<K: Kernels>(
    first: &SplitFirst,
    rest: &[Dense],
    edge_input: Option<&[f32]>,
    pq: &[f32],
    edges: Endpoints<'_>,
    mut into: MergeInto<'_>,
    c: usize,
    s: &mut Scratch,
) {
    let width = first.from_vertices.out / 2;
    let count = edges.src.len();
    // the ReLU between the first layer and the next (none when the MLP has one layer)
    let relu_first = !rest.is_empty();
    for e0 in (0..count).step_by(CHUNK) {
        let m = CHUNK.min(count - e0);
        let (src, dst) = (&edges.src[e0..e0 + m], &edges.dst[e0..e0 + m]);
        let stride = match (&first.from_edge, edge_input) {
            (Some(d), Some(y)) => {
                K::dense(&y[e0 * c..], c, m, d, &mut s.b);
                add_vertex_terms::<true>(&mut s.b, d.stride, pq, width, src, dst, relu_first);
                d.stride
            }
            _ => {
                let stride = width.div_ceil(TILE_MIN) * TILE_MIN;
                add_vertex_terms::<false>(&mut s.b, stride, pq, width, src, dst, relu_first);
                stride
            }
        };
        let out = after_relu::<K>(rest, stride, m, &mut s.b, &mut s.c);
        let os = rest.last().map_or(stride, |d| d.stride);
        for r in 0..m {
            let target = match &mut into {
                MergeInto::Source(x) => &mut x[src[r] * c..][..c],
                MergeInto::Edge(y) => &mut y[(e0 + r) * c..][..c],
            };
            K::max_merge(target, &out[r * os..][..c]);
        }
    }
}

/// Each row of `buf` becomes `row + P[dst] + Q[src]` (`ADD`) or `P[dst] + Q[src]` (from the
/// `[N, 2·width]` table), through a ReLU when `relu`; columns past `width` up to `stride`
/// become 0.
#[inline(always)]
fn add_vertex_terms<const ADD: bool>(
    buf: &mut [f32],
    stride: usize,
    pq: &[f32],
    width: usize,
    src: &[usize],
    dst: &[usize],
    relu: bool,
) {
    let floor = if relu { 0.0 } else { f32::NEG_INFINITY };
    for (r, (&i, &j)) in src.iter().zip(dst).enumerate() {
        let row = &mut buf[r * stride..][..stride];
        let p = &pq[j * 2 * width..][..width];
        let q = &pq[i * 2 * width + width..][..width];
        for ((a, &p), &q) in row.iter_mut().zip(p).zip(q) {
            let base = if ADD { *a } else { 0.0 };
            *a = larger(base + p + q, floor);
        }
        if !ADD {
            row[width..].fill(0.0);
        }
    }
}

#[cfg(test)]
mod tests {
    use std::sync::Arc;

    use dynaplan_roadmap::{Connection, GeneratorConfig, ProblemGenerator};
    use dynaplan_robot::{ArmLibrary, Environment};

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
                &fused.score_with::<Portable<false>>(&plain, 4, 2),
                &fused.score(&best, 4, 2)
            ));
        }
    }
}
