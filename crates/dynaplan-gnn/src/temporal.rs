//! The sinusoidal temporal encoding TE(t) added to every encoded obstacle token.
//!
//! `TE(t)[2i] = sin(t / ω^(2i/d))`, `TE(t)[2i+1] = cos(t / ω^(2i/d))` with `ω = 10000` by
//! default (the transformer's positional encoding, indexed by the time step).

/// TE(t) for `t = 0..steps` as a row-major `[steps, dim]` table.
pub fn temporal_encoding(steps: usize, dim: usize, base: f64) -> Vec<f32> {
    let mut out = vec![0.0f32; steps * dim];
    for t in 0..steps {
        for j in 0..dim {
            let i2 = (j / 2 * 2) as f64;
            let angle = t as f64 / base.powf(i2 / dim as f64);
            out[t * dim + j] = if j % 2 == 0 { angle.sin() } else { angle.cos() } as f32;
        }
    }
    out
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn values_follow_the_formula() {
        let te = temporal_encoding(40, 32, 10000.0);
        // t = 0: sin 0 = 0, cos 0 = 1
        for (j, &v) in te[..32].iter().enumerate() {
            assert_eq!(v, if j % 2 == 0 { 0.0 } else { 1.0 });
        }
        // t = 7, pair i = 3 (columns 6, 7): angle = 7 / 10000^(6/32)
        let a = 7.0f64 / 10000f64.powf(6.0 / 32.0);
        assert!((te[7 * 32 + 6] as f64 - a.sin()).abs() < 1e-6);
        assert!((te[7 * 32 + 7] as f64 - a.cos()).abs() < 1e-6);
        // the first pair has period 2π in t; columns are bounded by 1
        assert!(te.iter().all(|v| v.abs() <= 1.0));
        // distinct steps get distinct codes
        assert_ne!(&te[32..64], &te[64..96]);
    }
}
