//! Weights of the fused engine: plain row-major `f32` arrays copied out of the burn module,
//! with output columns padded to whole accumulator tiles.

use burn::nn::{LayerNorm, Linear};
use burn::tensor::Tensor;

use super::kernels::TILE;
use crate::attention::LAYER_NORM_EPSILON;
use crate::mlp::Mlp;

/// A dense layer `x · W + b` with `W: [inp, stride]` and `b: [stride]` (columns past `out` are 0).
#[derive(Debug, Clone)]
pub(crate) struct Dense {
    /// Inputs.
    pub inp: usize,
    /// Real outputs.
    pub out: usize,
    /// Outputs rounded up to a whole number of tiles: the row stride of the weight and output.
    pub stride: usize,
    /// `[inp, stride]` row-major.
    pub w: Vec<f32>,
    /// `[stride]`.
    pub b: Vec<f32>,
}

impl Dense {
    /// A layer from a row-major `[inp, out]` weight and an optional `[out]` bias.
    pub fn from_parts(w: &[f32], b: Option<&[f32]>, inp: usize, out: usize) -> Dense {
        let stride = out.div_ceil(TILE).max(1) * TILE;
        let mut padded = vec![0.0; inp * stride];
        for k in 0..inp {
            padded[k * stride..k * stride + out].copy_from_slice(&w[k * out..(k + 1) * out]);
        }
        let mut bias = vec![0.0; stride];
        if let Some(b) = b {
            bias[..out].copy_from_slice(b);
        }
        Dense {
            inp,
            out,
            stride,
            w: padded,
            b: bias,
        }
    }

    /// A copy of a burn linear layer.
    pub fn from_linear(l: &Linear) -> Dense {
        let [inp, out] = l.weight.val().dims();
        let w = values(l.weight.val());
        let b = l.bias.as_ref().map(|b| values(b.val()));
        Dense::from_parts(&w, b.as_deref(), inp, out)
    }
}

/// A feature-major dense layer `out[o, ..] = Σ_k wt[o, k] · xt[k, ..] + b[o]` on blocks
/// `[inp, LANES]` → `[outs, LANES]`: the weight is stored transposed, `[outs, inp]`.
#[derive(Debug, Clone)]
pub(crate) struct DenseFm {
    /// Outputs.
    pub outs: usize,
    /// Inputs.
    pub inp: usize,
    /// `[outs, inp]` row-major.
    pub wt: Vec<f32>,
    /// `[outs]`, if the layer has a bias.
    pub bias: Option<Vec<f32>>,
}

/// A LayerNorm's scale, shift and ε.
#[derive(Debug, Clone)]
pub(crate) struct Norm {
    /// γ.
    pub gamma: Vec<f32>,
    /// β (zeros when the layer has none).
    pub beta: Vec<f32>,
    /// ε.
    pub epsilon: f32,
}

impl Norm {
    /// A copy of a burn LayerNorm (built with [`LAYER_NORM_EPSILON`]).
    pub fn from_layer_norm(n: &LayerNorm) -> Norm {
        let gamma = values(n.gamma.val());
        let beta = n
            .beta
            .as_ref()
            .map(|b| values(b.val()))
            .unwrap_or_else(|| vec![0.0; gamma.len()]);
        Norm {
            gamma,
            beta,
            epsilon: LAYER_NORM_EPSILON as f32,
        }
    }
}

/// Every layer of an MLP.
pub(crate) fn dense_layers(m: &Mlp) -> Vec<Dense> {
    m.layers.iter().map(Dense::from_linear).collect()
}

/// A tensor's values, row-major.
pub(crate) fn values<const D: usize>(t: Tensor<D>) -> Vec<f32> {
    t.into_data()
        .convert::<f32>()
        .try_into_vec::<f32>()
        .expect("a float tensor converted to f32 reads back as f32")
}

/// `[rows, cols]` row-major matrix times `[cols, out]` → `[rows, out]` (small, set-up only).
pub(crate) fn matmul(a: &[f32], b: &[f32], rows: usize, cols: usize, out: usize) -> Vec<f32> {
    let mut c = vec![0.0; rows * out];
    for i in 0..rows {
        for k in 0..cols {
            let x = a[i * cols + k];
            for j in 0..out {
                c[i * out + j] += x * b[k * out + j];
            }
        }
    }
    c
}

/// Transpose of a `[rows, cols]` row-major matrix.
pub(crate) fn transpose(a: &[f32], rows: usize, cols: usize) -> Vec<f32> {
    let mut t = vec![0.0; rows * cols];
    for i in 0..rows {
        for j in 0..cols {
            t[j * rows + i] = a[i * cols + j];
        }
    }
    t
}
