//! The configuration space's own geometry, the seam every layer shares: the distance between two
//! configurations, the straight joint-space line between them, and how many steps a motion along
//! it takes at a speed. Worlds check motions on it, roadmaps time their edges with it, the
//! validator and trajectories re-trace plans along it.
//!
//! A motion from `qa` to `qb` takes `Δ = ceil(‖qb − qa‖₂ / speed)` steps; its pose `k = 0..=Δ` is
//! `qa + k/Δ · (qb − qa)`, at step `t₀ + k`.

/// Relative slack on `‖qb − qa‖ / speed` before rounding up, so that an edge exactly `n` steps
/// long (such as the reference's 39/19 rad at 1/19 rad per step) is not made `n + 1` by rounding.
const STEP_SLACK: f64 = 1e-9;

/// Steps needed to cover configuration-space distance `distance` at `speed` per step:
/// `ceil(distance / speed)`, with a relative slack of 1e-9 against rounding.
pub fn steps_for_distance(distance: f64, speed: f64) -> usize {
    let x = distance / speed;
    (x - STEP_SLACK * x.max(1.0)).ceil().max(0.0) as usize
}

/// Writes interpolated pose `k` of a `steps`-step motion from `from` to `to` into `out`
/// (`from` when `steps == 0`).
#[inline]
pub fn interpolate_into(from: &[f64], to: &[f64], k: usize, steps: usize, out: &mut [f64]) {
    if steps == 0 {
        out.copy_from_slice(from);
    } else {
        let s = k as f64 / steps as f64;
        for ((o, a), b) in out.iter_mut().zip(from).zip(to) {
            *o = a + s * (b - a);
        }
    }
}

/// Euclidean distance between two configurations of equal length.
pub fn distance(a: &[f64], b: &[f64]) -> f64 {
    a.iter()
        .zip(b)
        .map(|(x, y)| (x - y) * (x - y))
        .sum::<f64>()
        .sqrt()
}

/// `steps` configurations evenly spaced from `from` to `to`, both included.
pub fn straight_line(from: &[f64], to: &[f64], steps: usize) -> Vec<Vec<f64>> {
    (0..steps)
        .map(|k| {
            let s = if steps <= 1 {
                0.0
            } else {
                k as f64 / (steps - 1) as f64
            };
            from.iter().zip(to).map(|(a, b)| a + s * (b - a)).collect()
        })
        .collect()
}
