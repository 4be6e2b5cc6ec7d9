//! Half a message-passing loop on the real edges: the split first layer's vertex terms added
//! per edge, the rest of the message MLP, and the max-merge into vertices or edges.

use super::TILE_MIN;
use super::encoder::SplitFirst;
use super::kernels::{Kernels, larger};
use super::layers::{CHUNK, Scratch, after_relu};
use super::weights::Dense;

/// The two endpoints of every real edge, in edge order.
#[derive(Clone, Copy)]
pub(super) struct Endpoints<'a> {
    /// Source vertex i of edge (i → j).
    pub(super) src: &'a [usize],
    /// Target vertex j of edge (i → j).
    pub(super) dst: &'a [usize],
}

/// Where [`merge_edge_mlp`] max-merges each edge's output row.
pub(super) enum MergeInto<'a> {
    /// Into the edge's source vertex: `[N, C]` vertex embeddings.
    Source(&'a mut [f32]),
    /// Into the edge itself: `[E, C]` edge embeddings.
    Edge(&'a mut [f32]),
}

/// What the first layer of a message MLP reads of each edge besides its endpoints' terms.
#[derive(Clone, Copy)]
pub(super) enum EdgeInput<'a> {
    /// Nothing (the edge update's MLP).
    None,
    /// The `[E, C]` edge embeddings, through the split first layer's `W_d`.
    Embeddings(&'a [f32]),
    /// The edge encoder's output, never stored: its first layer from the per-vertex table
    /// `terms` (as [`SplitFirst`] on the configurations), through a ReLU, then `fold`, its
    /// second layer multiplied into `W_d` (`[W₂·W_d | b₂·W_d]`).
    Encoded {
        /// `[N, 2C]` per-vertex terms of the edge encoder's first layer.
        terms: &'a [f32],
        /// The edge encoder's second layer folded into `W_d`.
        fold: &'a Dense,
    },
}

/// Half a message-passing loop: for every real edge (i → j), the message MLP on
/// `y_ij·W_d + P[j] + Q[i]` (the split first layer: `pq` holds `[P | Q]` per vertex,
/// `edge_input` what it reads of the edge), max-merged into `into`.
#[allow(clippy::too_many_arguments)]
#[inline(always)]
pub(super) fn merge_edge_mlp<K: Kernels>(
    first: &SplitFirst,
    rest: &[Dense],
    edge_input: EdgeInput<'_>,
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
            (Some(d), EdgeInput::Embeddings(y)) => {
                K::dense(&y[e0 * c..], c, m, d, &mut s.b);
                add_vertex_terms::<true>(&mut s.b, d.stride, pq, width, src, dst, relu_first);
                d.stride
            }
            (Some(_), EdgeInput::Encoded { terms, fold }) => {
                let hidden = fold.inp.div_ceil(TILE_MIN) * TILE_MIN;
                add_vertex_terms::<false>(&mut s.a, hidden, terms, fold.inp, src, dst, true);
                K::dense(&s.a, hidden, m, fold, &mut s.b);
                add_vertex_terms::<true>(&mut s.b, fold.stride, pq, width, src, dst, relu_first);
                fold.stride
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
pub(super) fn add_vertex_terms<const ADD: bool>(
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
