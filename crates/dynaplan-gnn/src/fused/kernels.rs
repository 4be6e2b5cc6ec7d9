//! The fused engine's kernels: dense layers on row-major and on feature-major blocks, ReLU,
//! LayerNorm across lanes, and a vectorisable `exp` for the softmax.
//!
//! Every kernel is `#[inline(always)]` so that it is compiled again inside each of the
//! engine's CPU-feature entry points (AVX-512, AVX2 + FMA, baseline) and vectorised for that
//! instruction set. `FMA` selects fused multiply-adds (only where the CPU has them: without
//! hardware FMA, `mul_add` is a slow library call).

// Index loops over fixed-size tiles are what the vectoriser turns into register code.
#![allow(clippy::needless_range_loop)]

use super::weights::{Dense, DenseFm, Norm};

/// Columns of one accumulator tile (one AVX-512 register of f32).
pub(crate) const TILE: usize = 16;
/// Rows of one accumulator tile: 8 rows × 16 columns keep 8 independent FMA chains in flight.
const ROWS: usize = 8;

/// The dense-layer kernels of one instruction set: the engine is generic over them, so that each
/// of its entry points runs the best kernels its CPU features allow.
pub(crate) trait Kernels {
    /// Row-major dense layer (as [`dense`]).
    fn dense(x: &[f32], ldx: usize, rows: usize, d: &Dense, out: &mut [f32]);
    /// Feature-major dense layer (as [`dense_fm`]).
    fn dense_fm(l: &DenseFm, xt: &[f32], out: &mut [f32]);
    /// `target = max(target, from)` elementwise (message aggregation).
    fn max_merge(target: &mut [f32], from: &[f32]);
}

/// The auto-vectorised kernels of this file, with fused multiply-adds when `FMA`.
pub(crate) struct Portable<const FMA: bool>;

impl<const FMA: bool> Kernels for Portable<FMA> {
    #[inline(always)]
    fn dense(x: &[f32], ldx: usize, rows: usize, d: &Dense, out: &mut [f32]) {
        dense::<FMA>(x, ldx, rows, d, out);
    }

    #[inline(always)]
    fn dense_fm(l: &DenseFm, xt: &[f32], out: &mut [f32]) {
        dense_fm::<FMA>(l, xt, out);
    }

    #[inline(always)]
    fn max_merge(target: &mut [f32], from: &[f32]) {
        for (a, &b) in target.iter_mut().zip(from) {
            *a = a.max(b);
        }
    }
}

/// The AVX-512 intrinsic kernels ([`super::avx512`]). Only code that has checked that the CPU
/// has AVX-512F may name this type.
#[cfg(target_arch = "x86_64")]
pub(crate) struct Avx512Kernels;

#[cfg(target_arch = "x86_64")]
impl Kernels for Avx512Kernels {
    #[inline(always)]
    fn dense(x: &[f32], ldx: usize, rows: usize, d: &Dense, out: &mut [f32]) {
        // SAFETY: this type is only named after `isa()` found AVX-512F.
        unsafe { super::avx512::dense(x, ldx, rows, d, out) }
    }

    #[inline(always)]
    fn dense_fm(l: &DenseFm, xt: &[f32], out: &mut [f32]) {
        // SAFETY: this type is only named after `isa()` found AVX-512F.
        unsafe { super::avx512::dense_fm(l, xt, out) }
    }

    #[inline(always)]
    fn max_merge(target: &mut [f32], from: &[f32]) {
        // SAFETY: this type is only named after `isa()` found AVX-512F.
        unsafe { super::avx512::max_merge(target, from) }
    }
}

/// `acc + a·w`, fused where the CPU has FMA.
#[inline(always)]
fn madd<const FMA: bool>(a: f32, w: f32, acc: f32) -> f32 {
    if FMA { a.mul_add(w, acc) } else { acc + a * w }
}

/// `out[r, ..stride] = x[r, ..inp] · W + b` for `rows` rows (`x` with row stride `ldx`, `out`
/// with row stride `d.stride`; the padding columns of `out` come out as zeros).
#[inline(always)]
pub(crate) fn dense<const FMA: bool>(
    x: &[f32],
    ldx: usize,
    rows: usize,
    d: &Dense,
    out: &mut [f32],
) {
    let mut r = 0;
    while r + ROWS <= rows {
        dense_tile::<ROWS, FMA>(&x[r * ldx..], ldx, d, &mut out[r * d.stride..]);
        r += ROWS;
    }
    while r < rows {
        dense_tile::<1, FMA>(&x[r * ldx..], ldx, d, &mut out[r * d.stride..]);
        r += 1;
    }
}

/// [`dense`] on exactly `R` rows: column tiles of 32 (16 accumulators), then of 16.
#[inline(always)]
fn dense_tile<const R: usize, const FMA: bool>(x: &[f32], ldx: usize, d: &Dense, out: &mut [f32]) {
    // `[..inp]` gives every row the length `inp` exactly, so `rows[r][k]` needs no bounds check
    let rows: [&[f32]; R] = std::array::from_fn(|r| &x[r * ldx..][..d.inp]);
    let mut c0 = 0;
    while c0 + 2 * TILE <= d.stride {
        dense_columns::<R, { 2 * TILE }, FMA>(&rows, d, c0, out);
        c0 += 2 * TILE;
    }
    if c0 < d.stride {
        dense_columns::<R, TILE, FMA>(&rows, d, c0, out);
    }
}

/// The `W` output columns from `c0` of `R` rows.
#[inline(always)]
fn dense_columns<const R: usize, const W: usize, const FMA: bool>(
    rows: &[&[f32]; R],
    d: &Dense,
    c0: usize,
    out: &mut [f32],
) {
    let mut bias = [0.0f32; W];
    bias.copy_from_slice(&d.b[c0..][..W]);
    let mut acc = [bias; R];
    for k in 0..d.inp {
        let mut w = [0.0f32; W];
        w.copy_from_slice(&d.w[k * d.stride + c0..][..W]);
        for r in 0..R {
            let a = rows[r][k];
            for j in 0..W {
                acc[r][j] = madd::<FMA>(a, w[j], acc[r][j]);
            }
        }
    }
    for (r, acc) in acc.iter().enumerate() {
        out[r * d.stride + c0..][..W].copy_from_slice(acc);
    }
}

/// Lanes of a feature-major block: `[features, LANES]`, one lane per row (edge or vertex).
pub(crate) const LANES: usize = 64;

/// Feature-major dense layer: `out[o, ..] = Σ_k wt[o, k] · xt[k, ..] + b[o]` on `[inp, LANES]`
/// → `[outs, LANES]` (`wt: [outs, inp]` is the transposed weight). Every operation is across
/// lanes, so nothing is reduced within a vector.
#[inline(always)]
pub(crate) fn dense_fm<const FMA: bool>(l: &DenseFm, xt: &[f32], out: &mut [f32]) {
    let (wt, bias, outs, inp) = (&l.wt[..], l.bias.as_deref(), l.outs, l.inp);
    let mut o = 0;
    while o + ROWS <= outs {
        dense_fm_tile::<ROWS, FMA>(wt, bias, o, inp, xt, out);
        o += ROWS;
    }
    while o < outs {
        dense_fm_tile::<1, FMA>(wt, bias, o, inp, xt, out);
        o += 1;
    }
}

/// [`dense_fm`] for the `R` outputs from `o0`, 32 lanes at a time (16 accumulators).
#[inline(always)]
fn dense_fm_tile<const R: usize, const FMA: bool>(
    wt: &[f32],
    bias: Option<&[f32]>,
    o0: usize,
    inp: usize,
    xt: &[f32],
    out: &mut [f32],
) {
    const W: usize = 2 * TILE;
    let w: [&[f32]; R] = std::array::from_fn(|r| &wt[(o0 + r) * inp..][..inp]);
    for l0 in (0..LANES).step_by(W) {
        let mut acc: [[f32; W]; R] = std::array::from_fn(|r| [bias.map_or(0.0, |b| b[o0 + r]); W]);
        for k in 0..inp {
            let mut xv = [0.0f32; W];
            xv.copy_from_slice(&xt[k * LANES + l0..][..W]);
            for r in 0..R {
                let a = w[r][k];
                for j in 0..W {
                    acc[r][j] = madd::<FMA>(a, xv[j], acc[r][j]);
                }
            }
        }
        for (r, acc) in acc.iter().enumerate() {
            out[(o0 + r) * LANES + l0..][..W].copy_from_slice(acc);
        }
    }
}

/// One feature row of a feature-major block.
#[inline(always)]
pub(crate) fn lane_row(x: &[f32], k: usize) -> &[f32; LANES] {
    x[k * LANES..][..LANES]
        .try_into()
        .expect("a lane row has LANES values")
}

/// One feature row of a feature-major block, mutable.
#[inline(always)]
pub(crate) fn lane_row_mut(x: &mut [f32], k: usize) -> &mut [f32; LANES] {
    (&mut x[k * LANES..][..LANES])
        .try_into()
        .expect("a lane row has LANES values")
}

/// LayerNorm over the `c` features of every lane of a feature-major block, in place.
#[inline(always)]
pub(crate) fn layer_norm_fm(xt: &mut [f32], c: usize, n: &Norm) {
    let mut mean = [0.0f32; LANES];
    for k in 0..c {
        let row = lane_row(xt, k);
        for l in 0..LANES {
            mean[l] += row[l];
        }
    }
    for m in &mut mean {
        *m /= c as f32;
    }
    let mut var = [0.0f32; LANES];
    for k in 0..c {
        let row = lane_row_mut(xt, k);
        for l in 0..LANES {
            row[l] -= mean[l];
            var[l] += row[l] * row[l];
        }
    }
    let mut inv = [0.0f32; LANES];
    for l in 0..LANES {
        inv[l] = 1.0 / (var[l] / c as f32 + n.epsilon).sqrt();
    }
    for k in 0..c {
        let (g, b) = (n.gamma[k], n.beta[k]);
        let row = lane_row_mut(xt, k);
        for l in 0..LANES {
            row[l] = row[l] * inv[l] * g + b;
        }
    }
}

/// `x = max(x, 0)` elementwise.
#[inline(always)]
pub(crate) fn relu(x: &mut [f32]) {
    for v in x {
        *v = larger(*v, 0.0);
    }
}

/// The larger of `a` and `b`, one `maxps` (`f32::max` also orders NaNs, which costs a compare
/// and a blend per vector; the network never produces NaN from finite weights and inputs).
#[inline(always)]
pub(crate) fn larger(a: f32, b: f32) -> f32 {
    if a > b { a } else { b }
}

/// `e^x` for `x ≤ 0` (softmax inputs after subtracting the maximum), relative error below
/// 3·10⁻⁷ (2 ulp); branch-free so that it vectorises. Inputs below −87 give about 0.
#[inline(always)]
pub(crate) fn exp_nonpositive(x: f32) -> f32 {
    const LOG2E: f32 = std::f32::consts::LOG2_E;
    // ln 2 split in two (Cody–Waite): n·LN2_HI is exact for the n that occur here
    const LN2_HI: f32 = 0.693_145_75;
    const LN2_LO: f32 = 1.428_606_8e-6;
    // round to nearest by the 1.5·2²³ trick (no call to `round`)
    const MAGIC: f32 = 12_582_912.0;
    let x = x.max(-87.0);
    let shifted = x * LOG2E + MAGIC;
    let n = shifted - MAGIC;
    let f = (x - n * LN2_HI) - n * LN2_LO; // |f| ≤ ln2 / 2
    // e^f by its Taylor series to degree 6 (error < 1.3·10⁻⁷ on |f| ≤ 0.347)
    let p = 1.0
        + f * (1.0
            + f * (0.5
                + f * (1.0 / 6.0 + f * (1.0 / 24.0 + f * (1.0 / 120.0 + f * (1.0 / 720.0))))));
    // the integer n sits in the low mantissa bits of `shifted`: 2ⁿ without a float → int cast
    let n_int = shifted.to_bits().wrapping_sub(MAGIC.to_bits());
    let scale = f32::from_bits(n_int.wrapping_add(127) << 23);
    p * scale
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn exp_matches_std_on_its_range() {
        let mut worst = 0.0f64;
        for i in 0..=87_000 {
            let x = -(i as f32) / 1000.0;
            let got = exp_nonpositive(x) as f64;
            let want = (x as f64).exp();
            worst = worst.max(((got - want) / want).abs());
        }
        assert!(worst < 3e-7, "worst relative error {worst}");
        assert!(exp_nonpositive(-1000.0) < 1e-37);
    }

    #[test]
    fn dense_matches_a_plain_product_with_and_without_fma() {
        // 11 rows (one 8-row tile and 3 single rows), 5 inputs, 19 outputs (two tiles, padded)
        let (rows, inp, out) = (11, 5, 19);
        let w: Vec<f32> = (0..inp * out)
            .map(|i| ((i * 7 % 13) as f32 - 6.0) / 5.0)
            .collect();
        let b: Vec<f32> = (0..out).map(|i| i as f32 / 10.0).collect();
        let d = Dense::from_parts(&w, Some(&b), inp, out);
        let x: Vec<f32> = (0..rows * inp)
            .map(|i| ((i * 5 % 11) as f32 - 5.0) / 3.0)
            .collect();
        for fma in [false, true] {
            let mut got = vec![f32::NAN; rows * d.stride];
            if fma {
                dense::<true>(&x, inp, rows, &d, &mut got);
            } else {
                dense::<false>(&x, inp, rows, &d, &mut got);
            }
            for r in 0..rows {
                for j in 0..d.stride {
                    let want = if j < out {
                        b[j] + (0..inp)
                            .map(|k| x[r * inp + k] * w[k * out + j])
                            .sum::<f32>()
                    } else {
                        0.0
                    };
                    assert!(
                        (got[r * d.stride + j] - want).abs() < 1e-5,
                        "row {r} col {j}"
                    );
                }
            }
        }
    }
}
