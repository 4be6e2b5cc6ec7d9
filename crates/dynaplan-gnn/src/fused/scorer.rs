//! Stage 2 of the fused engine: the scores of one vertex's edges at one step, from their edge
//! embeddings and the obstacle window around the step.

use super::attention::attend_rows;
use super::kernels::Kernels;
use super::layers::{CHUNK, Scratch, after_first};
use super::{FusedEncoding, FusedGnnTe, NEG};

impl FusedGnnTe {
    #[inline(always)]
    pub(super) fn score_with<K: Kernels>(
        &self,
        enc: &FusedEncoding,
        v: usize,
        t: usize,
    ) -> Vec<f32> {
        let c = self.config.width;
        let k = enc.slots;
        let l = self.config.local_width();
        let horizon = enc.local.len() / l;
        let w = self.config.window as i64;
        let window: Vec<f32> = (-w..=w)
            .flat_map(|d| {
                let s = (t as i64 + d).clamp(0, horizon as i64 - 1) as usize;
                enc.local[s * l..(s + 1) * l].iter().copied()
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
        let mut rows: Vec<f32> = real
            .iter()
            .flat_map(|&(_, e)| enc.y[e * c..(e + 1) * c].iter().copied())
            .collect();
        let mut out = vec![NEG; k];
        let mut s = Scratch::new(self.widest(horizon));
        attend_rows::<K>(
            &self.edge_attention,
            &enc.late_edge_folds,
            &mut rows,
            c,
            &mut s,
        );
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
