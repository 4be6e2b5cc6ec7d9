//! The attention blocks of the fused engine: weights copied out of burn, folded once per problem
//! with the encoded obstacle tokens, and applied to feature-major blocks of rows.

use super::kernels::{
    Kernels, LANES, exp_nonpositive, lane_row, lane_row_mut, larger, layer_norm_fm, relu,
};
use super::layers::Scratch;
use super::weights::{Dense, DenseFm, Norm, dense_layers, matmul, transpose, values};
use crate::attention::ObstacleAttention;

/// One attention block's weights (the obstacle-dependent parts are folded per problem).
#[derive(Debug, Clone)]
pub(super) struct AttentionWeights {
    bq: Vec<f32>,
    wv: Vec<f32>,
    bv: Vec<f32>,
    key: Dense,
    value: Dense,
    /// `W_qᵀ` as a layer: the obstacle keys through it give `(W_q K_𝒪ᵀ)ᵀ`, `[T, C]`.
    query_transposed: Dense,
    /// `W_q W_kᵀ`, `[C, C]`: the self score's quadratic form (no obstacle in it).
    query_key: Vec<f32>,
    /// `W_q b_k + W_k b_q`, `[C]`: the self score's linear term.
    query_key_bias: Vec<f32>,
    /// `b_q · b_k`: the self score's constant.
    bias_product: f32,
    norm_attention: Norm,
    pub(super) feed_forward: Vec<Dense>,
    /// The same feed-forward layers, transposed for feature-major blocks.
    feed_forward_fm: Vec<DenseFm>,
    norm_output: Norm,
}

impl AttentionWeights {
    pub(super) fn new(a: &ObstacleAttention) -> AttentionWeights {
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
        let (wq, bq) = (values(a.query.weight.val()), bias(&a.query, c));
        let (wk, bk) = (values(a.key.weight.val()), bias(&a.key, c));
        let dot = |m: &[f32], k: usize, v: &[f32]| (0..c).map(|j| m[k * c + j] * v[j]).sum::<f32>();
        AttentionWeights {
            query_transposed: Dense::from_parts(&transpose(&wq, c, c), None, c, c),
            query_key: matmul(&wq, &transpose(&wk, c, c), c, c, c),
            query_key_bias: (0..c)
                .map(|k| dot(&wq, k, &bk) + dot(&wk, k, &bq))
                .collect(),
            bias_product: (0..c).map(|k| bq[k] * bk[k]).sum(),
            bq,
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
/// for feature-major blocks (applied together with the block's [`AttentionWeights`]).
#[derive(Debug, Clone)]
pub(super) struct FoldedAttention {
    /// `x → [x·W_q W_kᵀ + r | x·W_v + b_v | scores over 𝒪]`: `C` inputs, `2C + T` outputs.
    combined: DenseFm,
    /// Constant part of the self score.
    self_constant: f32,
    /// The obstacle values: `T` attention weights in, `C` out.
    values: DenseFm,
}

impl AttentionWeights {
    /// Folds the block with the encoded obstacle tokens `obstacles: [T, C]`.
    #[inline(always)]
    pub(super) fn fold<K: Kernels>(
        &self,
        obstacles: &[f32],
        t: usize,
        c: usize,
    ) -> FoldedAttention {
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
        let qk = &self.query_key;
        // (W_q K_𝒪ᵀ)ᵀ: [T, stride]
        let mut qo = vec![0.0; t * self.query_transposed.stride];
        K::dense(&keys, c, t, &self.query_transposed, &mut qo);
        let qo_stride = self.query_transposed.stride;
        let width = 2 * c + t;
        let mut w = vec![0.0; c * width];
        for k in 0..c {
            for j in 0..c {
                w[k * width + j] = qk[k * c + j] * scale;
                w[k * width + c + j] = self.wv[k * c + j];
            }
            for j in 0..t {
                w[k * width + 2 * c + j] = qo[j * qo_stride + k] * scale;
            }
        }
        let mut b = vec![0.0; width];
        // r = W_q b_k + W_k b_q, scaled
        for k in 0..c {
            b[k] = self.query_key_bias[k] * scale;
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
            self_constant: self.bias_product * scale,
            values: DenseFm {
                outs: c,
                inp: t,
                wt: transpose(&vals, t, c),
                bias: None,
            },
        }
    }
}

impl FoldedAttention {
    /// Applies the block (folded from `weights`) in place to a feature-major block
    /// `xt: [C, LANES]`.
    #[inline(always)]
    pub(super) fn apply<K: Kernels>(
        &self,
        weights: &AttentionWeights,
        xt: &mut [f32],
        c: usize,
        s: &mut Scratch,
    ) {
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
        layer_norm_fm(xt, c, &weights.norm_attention);
        // out = LN(h + FF(h)); `in_c` says which scratch buffer holds the current layer's input
        let mut in_c: Option<bool> = None;
        let layers = &weights.feed_forward_fm;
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
        layer_norm_fm(xt, c, &weights.norm_output);
    }
}

/// Applies the attention blocks `blocks` (folded as `folds`) in place to every row of
/// `rows: [R, C]`, `LANES` rows at a time in feature-major blocks (`xt` holds the block).
#[inline(always)]
pub(super) fn attend_rows<K: Kernels>(
    blocks: &[AttentionWeights],
    folds: &[FoldedAttention],
    rows: &mut [f32],
    c: usize,
    s: &mut Scratch,
    xt: &mut Vec<f32>,
) {
    if folds.is_empty() {
        return;
    }
    xt.clear();
    xt.resize(c * LANES, 0.0);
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
        for (f, w) in folds.iter().zip(blocks) {
            f.apply::<K>(w, xt, c, s);
        }
        for (r, row) in chunk.chunks_exact_mut(c).enumerate() {
            for (x, &v) in row.iter_mut().zip(xt[r..].iter().step_by(LANES)) {
                *x = v;
            }
        }
    }
}
