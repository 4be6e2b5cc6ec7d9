//! Dense layers streamed over blocks of [`CHUNK`] rows through scratch buffers, so that a
//! whole MLP runs on a block while it stays in cache.

use super::kernels::{Kernels, relu};
use super::weights::Dense;

/// Rows streamed through the layers at a time.
pub(super) const CHUNK: usize = 64;

/// Scratch buffers for a block of [`CHUNK`] rows.
pub(super) struct Scratch {
    pub(super) a: Vec<f32>,
    pub(super) b: Vec<f32>,
    pub(super) c: Vec<f32>,
}

impl Scratch {
    pub(super) fn new(width: usize) -> Scratch {
        Scratch {
            a: vec![0.0; CHUNK * width],
            b: vec![0.0; CHUNK * width],
            c: vec![0.0; CHUNK * width],
        }
    }
}

/// An MLP (ReLU between layers) on `rows` rows of `x` (row stride `ldx`); the result lies in one
/// of the scratch buffers with the last layer's stride.
#[inline(always)]
pub(super) fn mlp_rows<'s, K: Kernels>(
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
pub(super) fn after_first<'s, K: Kernels>(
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
pub(super) fn after_relu<'s, K: Kernels>(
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
pub(super) fn mlp_all<K: Kernels>(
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
