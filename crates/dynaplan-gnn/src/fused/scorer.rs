//! Stage 2 of the fused engine: the scores of one vertex's edges at one step, from their edge
//! embeddings and the obstacle window around the step.
//!
//! A plan scores tens of steps on one encoding, so a step allocates nothing but the scores it
//! returns: its buffers live per thread between steps ([`StepBuffers`]). Only the obstacle
//! window depends on the step: a vertex's edge rows through late attention and the scorer's
//! first layer do not, so they are kept for the last vertex scored, and a wait (the same
//! vertex at the next step) costs the window's layer and the scorer's last layers alone.

use std::cell::RefCell;

use super::attention::attend_rows;
use super::edges::add_vertex_terms;
use super::kernels::Kernels;
use super::layers::{CHUNK, Scratch, after_first, after_relu};
use super::{FusedEncoding, FusedGnnTe, NEG, TILE_MIN};

/// Stage 2's working memory, kept per thread from one step to the next.
#[derive(Default)]
struct StepBuffers {
    window: Vec<f32>,
    from_window: Vec<f32>,
    real: Vec<(usize, usize)>,
    rows: Vec<f32>,
    xt: Vec<f32>,
    /// Source and target vertices of a block of scored edges.
    ends: (Vec<usize>, Vec<usize>),
    /// The scratch and the width it was made for.
    scratch: Option<(usize, Scratch)>,
    /// `(encoding, vertex)` whose scorer first-layer edge terms `edge_terms` holds.
    kept: Option<(u64, usize)>,
    /// `[real, stride]`: the scorer's first layer on the kept vertex's final edge rows.
    edge_terms: Vec<f32>,
}

thread_local! {
    static STEP: RefCell<StepBuffers> = RefCell::new(StepBuffers::default());
}

impl FusedGnnTe {
    #[inline(always)]
    pub(super) fn score_with<K: Kernels>(
        &self,
        enc: &FusedEncoding,
        v: usize,
        t: usize,
    ) -> Vec<f32> {
        // the buffers are moved out and back rather than used inside `with`'s closure, so that
        // the step runs here, in the function compiled for this CPU's instruction set
        let mut buffers = STEP.with(|b| b.take());
        let scores = self.score_into::<K>(enc, v, t, &mut buffers);
        STEP.with(|b| b.replace(buffers));
        scores
    }

    #[inline(always)]
    fn score_into<K: Kernels>(
        &self,
        enc: &FusedEncoding,
        v: usize,
        t: usize,
        b: &mut StepBuffers,
    ) -> Vec<f32> {
        let c = self.config.width;
        let k = enc.slots;
        let l = self.config.local_width();
        let horizon = enc.local.len() / l;
        let w = self.config.window as i64;
        b.window.clear();
        for d in -w..=w {
            let s = (t as i64 + d).clamp(0, horizon as i64 - 1) as usize;
            b.window.extend_from_slice(&enc.local[s * l..(s + 1) * l]);
        }
        b.from_window.clear();
        b.from_window.resize(self.scorer_window.stride, 0.0);
        K::dense(
            &b.window,
            b.window.len(),
            1,
            &self.scorer_window,
            &mut b.from_window,
        );
        let widest = self.widest(horizon);
        if b.scratch
            .as_ref()
            .is_some_and(|(width, _)| *width != widest)
        {
            b.scratch = None;
        }
        let (_, s) = b
            .scratch
            .get_or_insert_with(|| (widest, Scratch::new(widest)));
        let stride = self.scorer_edge.stride;
        if b.kept != Some((enc.id, v)) {
            real_slots(enc, v, &mut b.real);
            self.final_rows::<K>(enc, v, &b.real, &mut b.rows, &mut b.ends, s);
            attend_rows::<K>(
                &self.edge_attention,
                &enc.late_edge_folds,
                &mut b.rows,
                c,
                s,
                &mut b.xt,
            );
            b.edge_terms.clear();
            // room for any vertex's slots, so that a warm step never grows it
            b.edge_terms.reserve(k * stride);
            for (i0, chunk) in b.real.chunks(CHUNK).enumerate() {
                let m = chunk.len();
                K::dense(&b.rows[i0 * CHUNK * c..], c, m, &self.scorer_edge, &mut s.b);
                b.edge_terms.extend_from_slice(&s.b[..m * stride]);
            }
            b.kept = Some((enc.id, v));
        }
        let mut out = vec![NEG; k];
        for (i0, chunk) in b.real.chunks(CHUNK).enumerate() {
            let m = chunk.len();
            let kept = &b.edge_terms[i0 * CHUNK * stride..(i0 * CHUNK + m) * stride];
            s.b[..m * stride].copy_from_slice(kept);
            for r in 0..m {
                for (a, w) in s.b[r * stride..(r + 1) * stride]
                    .iter_mut()
                    .zip(&b.from_window)
                {
                    *a += w;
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

    /// `[K, C]`: the final embeddings of vertex `v`'s slots, zero rows for padding.
    #[inline(always)]
    pub(super) fn slot_embeddings<K: Kernels>(&self, enc: &FusedEncoding, v: usize) -> Vec<f32> {
        let (c, k) = (self.config.width, enc.slots);
        let mut real = Vec::new();
        real_slots(enc, v, &mut real);
        let mut rows = Vec::new();
        let mut s = Scratch::new(self.widest(enc.te.len() / c.max(1)));
        self.final_rows::<K>(enc, v, &real, &mut rows, &mut Default::default(), &mut s);
        let mut out = vec![0.0; k * c];
        for (r, &(slot, _)) in real.iter().enumerate() {
            out[slot * c..(slot + 1) * c].copy_from_slice(&rows[r * c..(r + 1) * c]);
        }
        out
    }

    /// The final embeddings (before late edge attention) of the edges `real` (slot, edge) of
    /// vertex `v` into `rows`, `[real, C]`: the stored ones, or the edge encoder's output when
    /// none is stored, then the last loop's edge update `y = max(y, f_y(…))`, which Stage 1
    /// leaves to the edges Stage 2 scores.
    #[inline(always)]
    fn final_rows<K: Kernels>(
        &self,
        enc: &FusedEncoding,
        v: usize,
        real: &[(usize, usize)],
        rows: &mut Vec<f32>,
        ends: &mut (Vec<usize>, Vec<usize>),
        s: &mut Scratch,
    ) {
        let (c, k) = (self.config.width, enc.slots);
        let (src, dst) = ends;
        rows.clear();
        for chunk in real.chunks(CHUNK) {
            let m = chunk.len();
            src.clear();
            src.resize(m, v);
            dst.clear();
            dst.extend(chunk.iter().map(|&(slot, _)| enc.targets[v * k + slot]));
            let base = rows.len();
            match (enc.encoder_terms.is_empty(), self.edge_encoder.as_slice()) {
                (false, [_, second]) => {
                    let hidden = second.inp.div_ceil(TILE_MIN) * TILE_MIN;
                    add_vertex_terms::<false>(
                        &mut s.a,
                        hidden,
                        &enc.encoder_terms,
                        second.inp,
                        src,
                        dst,
                        true,
                    );
                    K::dense(&s.a, hidden, m, second, &mut s.b);
                    for r in 0..m {
                        rows.extend_from_slice(&s.b[r * second.stride..][..c]);
                    }
                }
                _ => {
                    for &(_, e) in chunk {
                        rows.extend_from_slice(&enc.y[e * c..(e + 1) * c]);
                    }
                }
            }
            if !enc.last_update.is_empty() {
                let width = self.edge_first.from_vertices.out / 2;
                let stride = width.div_ceil(TILE_MIN) * TILE_MIN;
                let relu_first = !self.edge_rest.is_empty();
                add_vertex_terms::<false>(
                    &mut s.b,
                    stride,
                    &enc.last_update,
                    width,
                    src,
                    dst,
                    relu_first,
                );
                let out = after_relu::<K>(&self.edge_rest, stride, m, &mut s.b, &mut s.c);
                let os = self.edge_rest.last().map_or(stride, |d| d.stride);
                for r in 0..m {
                    K::max_merge(&mut rows[base + r * c..][..c], &out[r * os..][..c]);
                }
            }
        }
    }
}

/// The (slot, edge) pairs of vertex `v`'s real edges into `out`.
fn real_slots(enc: &FusedEncoding, v: usize, out: &mut Vec<(usize, usize)>) {
    let k = enc.slots;
    out.clear();
    out.extend(
        enc.slot_edges[v * k..(v + 1) * k]
            .iter()
            .enumerate()
            .filter_map(|(s, e)| e.map(|e| (s, e))),
    );
}
