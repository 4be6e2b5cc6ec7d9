//! Stage 2 of the fused engine: the scores of one vertex's edges at one step, from their edge
//! embeddings and the obstacle window around the step.
//!
//! A plan scores tens of steps on one encoding, so a step allocates nothing but the scores it
//! returns: its buffers live per thread between steps ([`StepBuffers`]). Only the obstacle
//! window depends on the step: a vertex's edge rows through late attention and the scorer's
//! first layer do not, so they are kept for the last vertex scored, and a wait (the same
//! vertex at the next step) costs the window's layer and the scorer's last layers alone.

use std::cell::RefCell;

use super::attention::{FoldedAttention, attend_rows};
use super::edges::add_vertex_terms;
use super::kernels::Kernels;
use super::layers::{CHUNK, Scratch, after_first, after_relu};
use super::{FusedEncoding, FusedGnnTe, NEG, TILE_MIN};

/// Stage 2's working memory, kept per thread from one step to the next.
#[derive(Default)]
pub(super) struct StepBuffers {
    window: Vec<f32>,
    from_window: Vec<f32>,
    real: Vec<ScoredEdge>,
    rows: Vec<f32>,
    pub(super) xt: Vec<f32>,
    /// Source and target vertices of a block of scored edges.
    ends: (Vec<usize>, Vec<usize>),
    /// The scratch and the width it was made for.
    pub(super) scratch: Option<(usize, Scratch)>,
    /// `(encoding, vertex row)` whose scorer first-layer edge terms `edge_terms` holds.
    kept: Option<(u64, usize)>,
    /// `[real, stride]`: the scorer's first layer on the kept vertex's final edge rows.
    edge_terms: Vec<f32>,
}

/// The scratch in `slot` for rows up to `widest` wide (made again if it was made for another
/// width).
pub(super) fn scratch_for(slot: &mut Option<(usize, Scratch)>, widest: usize) -> &mut Scratch {
    if slot.as_ref().is_some_and(|(width, _)| *width != widest) {
        *slot = None;
    }
    &mut slot.get_or_insert_with(|| (widest, Scratch::new(widest))).1
}

/// What a Stage 2 step reads of an encoding (whole or on demand); the per-vertex tables are
/// indexed by the rows [`ScoredEdge::target`] and the scored vertex's row name.
pub(super) struct StepTables<'a> {
    /// The encoding's number ([`FusedEncoding::id`]).
    pub(super) id: u64,
    /// `[T, L]` what the window reads per step.
    pub(super) local: &'a [f32],
    /// The edge attention blocks folded with the problem's obstacles (late edge attention).
    pub(super) late_edge_folds: &'a [FoldedAttention],
    /// `[rows, 2C]` per-vertex terms of the edge encoder's first layer (empty when `y` is
    /// stored).
    pub(super) encoder_terms: &'a [f32],
    /// `[E, C]` stored edge embeddings (empty when not stored).
    pub(super) y: &'a [f32],
    /// `[rows, 2C]` per-vertex terms of the last edge update.
    pub(super) last_update: &'a [f32],
}

/// One edge a Stage 2 step scores.
#[derive(Debug, Clone, Copy)]
pub(super) struct ScoredEdge {
    /// Its place in the returned scores.
    pub(super) out: usize,
    /// Its row of the stored edge embeddings (unread when none are stored).
    pub(super) edge: usize,
    /// Its target's row of the per-vertex tables.
    pub(super) target: usize,
}

impl FusedEncoding {
    /// What a Stage 2 step reads of this encoding.
    fn tables(&self) -> StepTables<'_> {
        StepTables {
            id: self.id,
            local: &self.local,
            late_edge_folds: &self.late_edge_folds,
            encoder_terms: &self.encoder_terms,
            y: &self.y,
            last_update: &self.last_update,
        }
    }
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
        let mut buffers = take_step_buffers();
        let fill = |real: &mut Vec<ScoredEdge>| table_slots(enc, v, real);
        let scores = self.score_into::<K>(&enc.tables(), v, enc.slots, fill, t, &mut buffers);
        return_step_buffers(buffers);
        scores
    }

    /// Scores `outputs` values for the vertex of row `v` at step `t`: the edges `fill` lists
    /// (asked only when the vertex's edge terms are not kept from the last step), `NEG` where
    /// none is listed.
    #[inline(always)]
    pub(super) fn score_into<K: Kernels>(
        &self,
        tables: &StepTables<'_>,
        v: usize,
        outputs: usize,
        fill: impl FnOnce(&mut Vec<ScoredEdge>),
        t: usize,
        b: &mut StepBuffers,
    ) -> Vec<f32> {
        let c = self.config.width;
        let l = self.config.local_width();
        let horizon = tables.local.len() / l;
        let w = self.config.window as i64;
        b.window.clear();
        for d in -w..=w {
            let s = (t as i64 + d).clamp(0, horizon as i64 - 1) as usize;
            b.window
                .extend_from_slice(&tables.local[s * l..(s + 1) * l]);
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
        let s = scratch_for(&mut b.scratch, widest);
        let stride = self.scorer_edge.stride;
        if b.kept != Some((tables.id, v)) {
            b.real.clear();
            fill(&mut b.real);
            self.final_rows::<K>(tables, v, &b.real, &mut b.rows, &mut b.ends, s);
            attend_rows::<K>(
                &self.edge_attention,
                tables.late_edge_folds,
                &mut b.rows,
                c,
                s,
                &mut b.xt,
            );
            b.edge_terms.clear();
            // room for any vertex's edges, so that a warm step never grows it
            b.edge_terms.reserve(outputs.max(b.real.len()) * stride);
            for (i0, chunk) in b.real.chunks(CHUNK).enumerate() {
                let m = chunk.len();
                K::dense(&b.rows[i0 * CHUNK * c..], c, m, &self.scorer_edge, &mut s.b);
                b.edge_terms.extend_from_slice(&s.b[..m * stride]);
            }
            b.kept = Some((tables.id, v));
        }
        let mut out = vec![NEG; outputs];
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
            for (r, e) in chunk.iter().enumerate() {
                if let Some(o) = out.get_mut(e.out) {
                    *o = sc[r * ss];
                }
            }
        }
        out
    }

    /// `[K, C]`: the final embeddings of vertex `v`'s slots, zero rows for padding.
    #[inline(always)]
    pub(super) fn slot_embeddings<K: Kernels>(&self, enc: &FusedEncoding, v: usize) -> Vec<f32> {
        let (c, k) = (self.config.width, enc.slots);
        let mut real = Vec::new();
        table_slots(enc, v, &mut real);
        let mut rows = Vec::new();
        let mut s = Scratch::new(self.widest(enc.te.len() / c.max(1)));
        let tables = enc.tables();
        self.final_rows::<K>(
            &tables,
            v,
            &real,
            &mut rows,
            &mut Default::default(),
            &mut s,
        );
        let mut out = vec![0.0; k * c];
        for (r, e) in real.iter().enumerate() {
            out[e.out * c..(e.out + 1) * c].copy_from_slice(&rows[r * c..(r + 1) * c]);
        }
        out
    }

    /// The final embeddings (before late edge attention) of the edges `real` out of the vertex
    /// of row `v` into `rows`, `[real, C]`: the stored ones, or the edge encoder's output when
    /// none is stored, then the last loop's edge update `y = max(y, f_y(…))`, which Stage 1
    /// leaves to the edges Stage 2 scores.
    #[inline(always)]
    fn final_rows<K: Kernels>(
        &self,
        tables: &StepTables<'_>,
        v: usize,
        real: &[ScoredEdge],
        rows: &mut Vec<f32>,
        ends: &mut (Vec<usize>, Vec<usize>),
        s: &mut Scratch,
    ) {
        let c = self.config.width;
        let (src, dst) = ends;
        rows.clear();
        for chunk in real.chunks(CHUNK) {
            let m = chunk.len();
            src.clear();
            src.resize(m, v);
            dst.clear();
            dst.extend(chunk.iter().map(|e| e.target));
            let base = rows.len();
            match (
                tables.encoder_terms.is_empty(),
                self.edge_encoder.as_slice(),
            ) {
                (false, [_, second]) => {
                    let hidden = second.inp.div_ceil(TILE_MIN) * TILE_MIN;
                    add_vertex_terms::<false>(
                        &mut s.a,
                        hidden,
                        tables.encoder_terms,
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
                    for e in chunk {
                        rows.extend_from_slice(&tables.y[e.edge * c..(e.edge + 1) * c]);
                    }
                }
            }
            if !tables.last_update.is_empty() {
                let width = self.edge_first.from_vertices.out / 2;
                let stride = width.div_ceil(TILE_MIN) * TILE_MIN;
                let relu_first = !self.edge_rest.is_empty();
                add_vertex_terms::<false>(
                    &mut s.b,
                    stride,
                    tables.last_update,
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

/// Stage 2's buffers of this thread, moved out (give them back with [`return_step_buffers`]).
pub(super) fn take_step_buffers() -> StepBuffers {
    STEP.with(|b| b.take())
}

/// Gives this thread's Stage 2 buffers back.
pub(super) fn return_step_buffers(buffers: StepBuffers) {
    STEP.with(|b| b.replace(buffers));
}

/// The real edges of vertex `v`'s slots in a whole encoding into `out`.
fn table_slots(enc: &FusedEncoding, v: usize, out: &mut Vec<ScoredEdge>) {
    let k = enc.slots;
    out.extend(
        enc.slot_edges[v * k..(v + 1) * k]
            .iter()
            .enumerate()
            .filter_map(|(slot, e)| {
                e.map(|edge| ScoredEdge {
                    out: slot,
                    edge,
                    target: enc.targets[v * k + slot],
                })
            }),
    );
}
