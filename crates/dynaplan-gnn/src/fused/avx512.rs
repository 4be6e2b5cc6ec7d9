//! AVX-512 register-blocked kernels for the fused engine's two dense-layer shapes, written with
//! intrinsics: left to the auto-vectoriser, these tiles come out with accumulators on the stack
//! and row pointers reloaded every step.
//!
//! * [`dense`]: row-major `[rows, inp] · [inp, stride]`, tiles of 8 rows × 32 columns (16
//!   accumulators, the inputs broadcast from the rows);
//! * [`dense_fm`]: feature-major `[outs, inp] · [inp, LANES]`, tiles of 4 outputs × 64 lanes
//!   (16 accumulators, the weights broadcast).
//!
//! Both check their slice bounds once up front and then index without checks.

#![cfg(target_arch = "x86_64")]

use std::arch::x86_64::{
    __m512, _mm512_fmadd_ps, _mm512_loadu_ps, _mm512_max_ps, _mm512_set1_ps, _mm512_setzero_ps,
    _mm512_storeu_ps,
};

use super::kernels::{LANES, TILE};
use super::weights::{Dense, DenseFm};

/// Rows of a row-major tile.
const ROWS: usize = 8;
/// Outputs of a feature-major tile.
const OUTS: usize = 4;
/// 512-bit registers in one lane row of a feature-major block.
const LANE_VECTORS: usize = LANES / TILE;

/// `out[r, ..stride] = x[r, ..inp] · W + b` for `rows` rows (as the portable kernel).
///
/// # Safety
/// The CPU must have AVX-512F.
#[target_feature(enable = "avx512f")]
pub(crate) unsafe fn dense(x: &[f32], ldx: usize, rows: usize, d: &Dense, out: &mut [f32]) {
    if rows == 0 {
        return;
    }
    assert!(
        d.stride.is_multiple_of(TILE) && d.w.len() >= d.inp * d.stride && d.b.len() >= d.stride
    );
    assert!(x.len() >= (rows - 1) * ldx + d.inp && out.len() >= rows * d.stride);
    let mut r = 0;
    // SAFETY (all tiles): the asserts above bound every row, column and weight they touch.
    while r + ROWS <= rows {
        unsafe {
            dense_rows::<ROWS>(
                x.as_ptr().add(r * ldx),
                ldx,
                d,
                out.as_mut_ptr().add(r * d.stride),
            )
        };
        r += ROWS;
    }
    while r < rows {
        unsafe {
            dense_rows::<1>(
                x.as_ptr().add(r * ldx),
                ldx,
                d,
                out.as_mut_ptr().add(r * d.stride),
            )
        };
        r += 1;
    }
}

/// [`dense`] on `R` rows from `x`: column tiles of 32, then of 16.
#[target_feature(enable = "avx512f")]
#[inline]
unsafe fn dense_rows<const R: usize>(x: *const f32, ldx: usize, d: &Dense, out: *mut f32) {
    let rows: [*const f32; R] = std::array::from_fn(|r| unsafe { x.add(r * ldx) });
    let w = d.w.as_ptr();
    let mut c0 = 0;
    while c0 + 2 * TILE <= d.stride {
        let mut acc = [[unsafe { _mm512_loadu_ps(d.b.as_ptr().add(c0)) }, unsafe {
            _mm512_loadu_ps(d.b.as_ptr().add(c0 + TILE))
        }]; R];
        for k in 0..d.inp {
            let (w0, w1) = unsafe {
                let row = w.add(k * d.stride + c0);
                (_mm512_loadu_ps(row), _mm512_loadu_ps(row.add(TILE)))
            };
            for r in 0..R {
                let a = _mm512_set1_ps(unsafe { *rows[r].add(k) });
                acc[r][0] = _mm512_fmadd_ps(a, w0, acc[r][0]);
                acc[r][1] = _mm512_fmadd_ps(a, w1, acc[r][1]);
            }
        }
        for (r, acc) in acc.iter().enumerate() {
            unsafe {
                _mm512_storeu_ps(out.add(r * d.stride + c0), acc[0]);
                _mm512_storeu_ps(out.add(r * d.stride + c0 + TILE), acc[1]);
            }
        }
        c0 += 2 * TILE;
    }
    if c0 < d.stride {
        let mut acc = [unsafe { _mm512_loadu_ps(d.b.as_ptr().add(c0)) }; R];
        for k in 0..d.inp {
            let w0 = unsafe { _mm512_loadu_ps(w.add(k * d.stride + c0)) };
            for r in 0..R {
                let a = _mm512_set1_ps(unsafe { *rows[r].add(k) });
                acc[r] = _mm512_fmadd_ps(a, w0, acc[r]);
            }
        }
        for (r, acc) in acc.iter().enumerate() {
            unsafe { _mm512_storeu_ps(out.add(r * d.stride + c0), *acc) };
        }
    }
}

/// The feature-major layer `l` on `xt: [inp, LANES]` → `out: [outs, LANES]` (as the portable
/// kernel).
///
/// # Safety
/// The CPU must have AVX-512F.
#[target_feature(enable = "avx512f")]
pub(crate) unsafe fn dense_fm(l: &DenseFm, xt: &[f32], out: &mut [f32]) {
    let (wt, bias, outs, inp) = (&l.wt[..], l.bias.as_deref(), l.outs, l.inp);
    assert!(wt.len() >= outs * inp && xt.len() >= inp * LANES && out.len() >= outs * LANES);
    assert!(bias.is_none_or(|b| b.len() >= outs));
    let mut o = 0;
    // SAFETY (all tiles): the asserts above bound every weight, lane and output they touch.
    while o + OUTS <= outs {
        unsafe { dense_fm_outputs::<OUTS>(wt, bias, o, inp, xt, out) };
        o += OUTS;
    }
    while o < outs {
        unsafe { dense_fm_outputs::<1>(wt, bias, o, inp, xt, out) };
        o += 1;
    }
}

/// [`dense_fm`] for the `R` outputs from `o0`, all 64 lanes at once.
#[target_feature(enable = "avx512f")]
#[inline]
unsafe fn dense_fm_outputs<const R: usize>(
    wt: &[f32],
    bias: Option<&[f32]>,
    o0: usize,
    inp: usize,
    xt: &[f32],
    out: &mut [f32],
) {
    let w: [*const f32; R] = std::array::from_fn(|r| unsafe { wt.as_ptr().add((o0 + r) * inp) });
    let mut acc: [[__m512; LANE_VECTORS]; R] = std::array::from_fn(|r| {
        [bias.map_or(_mm512_setzero_ps(), |b| _mm512_set1_ps(b[o0 + r])); LANE_VECTORS]
    });
    let x = xt.as_ptr();
    for k in 0..inp {
        let xv: [__m512; LANE_VECTORS] =
            std::array::from_fn(|v| unsafe { _mm512_loadu_ps(x.add(k * LANES + v * TILE)) });
        for r in 0..R {
            let a = _mm512_set1_ps(unsafe { *w[r].add(k) });
            for v in 0..LANE_VECTORS {
                acc[r][v] = _mm512_fmadd_ps(a, xv[v], acc[r][v]);
            }
        }
    }
    let o = out.as_mut_ptr();
    for (r, acc) in acc.iter().enumerate() {
        for (v, acc) in acc.iter().enumerate() {
            unsafe { _mm512_storeu_ps(o.add((o0 + r) * LANES + v * TILE), *acc) };
        }
    }
}

/// `target = max(target, from)` elementwise, 16 lanes at a time (as the portable kernel; an
/// in-place `if b > a` compiles to a masked store, which stalls the loads after it).
///
/// # Safety
/// The CPU must have AVX-512F.
#[target_feature(enable = "avx512f")]
pub(crate) unsafe fn max_merge(target: &mut [f32], from: &[f32]) {
    let n = target.len().min(from.len());
    let (t, f) = (target.as_mut_ptr(), from.as_ptr());
    let mut i = 0;
    while i + TILE <= n {
        // SAFETY: i + TILE ≤ n, the length of both slices.
        unsafe {
            let m = _mm512_max_ps(_mm512_loadu_ps(t.add(i)), _mm512_loadu_ps(f.add(i)));
            _mm512_storeu_ps(t.add(i), m);
        }
        i += TILE;
    }
    for j in i..n {
        target[j] = target[j].max(from[j]);
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::fused::kernels;

    fn has_avx512() -> bool {
        std::arch::is_x86_feature_detected!("avx512f")
    }

    fn values(n: usize, seed: usize) -> Vec<f32> {
        (0..n)
            .map(|i| (((i * 7 + seed) % 23) as f32 - 11.0) / 7.0)
            .collect()
    }

    #[test]
    fn dense_matches_the_portable_kernel_on_ragged_shapes() {
        if !has_avx512() {
            return;
        }
        // 13 rows (one 8-row tile and 5 single rows), 6 inputs, 40 outputs (a 32- and a 16-column
        // tile, padded), rows read with a stride wider than the inputs
        let (rows, inp, out, ldx) = (13, 6, 40, 9);
        let d = Dense::from_parts(&values(inp * out, 1), Some(&values(out, 2)), inp, out);
        let x = values(rows * ldx, 3);
        let mut want = vec![f32::NAN; rows * d.stride];
        let mut got = vec![f32::NAN; rows * d.stride];
        kernels::dense::<true>(&x, ldx, rows, &d, &mut want);
        // SAFETY: checked above that the CPU has AVX-512F.
        unsafe { dense(&x, ldx, rows, &d, &mut got) };
        assert!(got.iter().zip(&want).all(|(a, b)| (a - b).abs() < 1e-5));
    }

    #[test]
    fn dense_fm_matches_the_portable_kernel_with_and_without_bias() {
        if !has_avx512() {
            return;
        }
        // 7 outputs: one 4-output tile and 3 single outputs
        let (outs, inp) = (7, 5);
        let xt = values(inp * LANES, 6);
        for bias in [None, Some(values(outs, 5))] {
            let l = DenseFm {
                outs,
                inp,
                wt: values(outs * inp, 4),
                bias,
            };
            let mut want = vec![f32::NAN; outs * LANES];
            let mut got = vec![f32::NAN; outs * LANES];
            kernels::dense_fm::<true>(&l, &xt, &mut want);
            // SAFETY: checked above that the CPU has AVX-512F.
            unsafe { dense_fm(&l, &xt, &mut got) };
            assert!(got.iter().zip(&want).all(|(a, b)| (a - b).abs() < 1e-5));
        }
    }

    #[test]
    fn max_merge_takes_the_larger_value_everywhere_including_the_tail() {
        if !has_avx512() {
            return;
        }
        let mut target = values(37, 7);
        let from = values(37, 8);
        let want: Vec<f32> = target.iter().zip(&from).map(|(a, b)| a.max(*b)).collect();
        // SAFETY: checked above that the CPU has AVX-512F.
        unsafe { max_merge(&mut target, &from) };
        assert_eq!(target, want);
    }
}
