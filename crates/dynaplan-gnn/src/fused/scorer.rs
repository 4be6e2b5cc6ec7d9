//! Stage 2 of the fused engine: the scores of one vertex's edges at one step, from their edge
//! embeddings and the obstacle window around the step.
//!
//! A plan scores tens of steps on one encoding, so a step allocates nothing but the scores it
//! returns: its buffers live per thread between steps ([`StepBuffers`]).

use std::cell::RefCell;

use super::attention::attend_rows;
use super::kernels::Kernels;
use super::layers::{CHUNK, Scratch, after_first};
use super::{FusedEncoding, FusedGnnTe, NEG};

/// Stage 2's working memory, kept per thread from one step to the next.
#[derive(Default)]
struct StepBuffers {
    window: Vec<f32>,
    from_window: Vec<f32>,
    real: Vec<(usize, usize)>,
    rows: Vec<f32>,
    xt: Vec<f32>,
    /// The scratch and the width it was made for.
    scratch: Option<(usize, Scratch)>,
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
        let slots = &enc.slot_edges[v * k..(v + 1) * k];
        b.real.clear();
        b.real.extend(
            slots
                .iter()
                .enumerate()
                .filter_map(|(s, e)| e.map(|e| (s, e))),
        );
        b.rows.clear();
        for &(_, e) in &b.real {
            b.rows.extend_from_slice(&enc.y[e * c..(e + 1) * c]);
        }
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
        attend_rows::<K>(
            &self.edge_attention,
            &enc.late_edge_folds,
            &mut b.rows,
            c,
            s,
            &mut b.xt,
        );
        let mut out = vec![NEG; k];
        for (i0, chunk) in b.real.chunks(CHUNK).enumerate() {
            let m = chunk.len();
            let stride = self.scorer_edge.stride;
            K::dense(&b.rows[i0 * CHUNK * c..], c, m, &self.scorer_edge, &mut s.b);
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
}
