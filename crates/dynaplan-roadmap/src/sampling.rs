//! Uniform sampling in a box of joint limits, and points a fixed distance away in a random
//! direction.

use rand::{Rng, RngExt};

/// Axis-aligned joint limits.
#[derive(Debug, Clone, PartialEq)]
pub struct JointBox {
    /// Lower limit per joint.
    pub lower: Vec<f64>,
    /// Upper limit per joint.
    pub upper: Vec<f64>,
}

impl JointBox {
    /// Limits from lower and upper bounds (`lower[i] ≤ upper[i]`).
    pub fn new(lower: Vec<f64>, upper: Vec<f64>) -> JointBox {
        JointBox { lower, upper }
    }

    /// The ego's limits in a world.
    pub fn of_chain(chain: &dynaplan_robot::KinematicChain) -> JointBox {
        JointBox::new(chain.lower_limits(), chain.upper_limits())
    }

    /// These limits narrowed to `[lo, hi]` on every joint (a joint whose limits miss the range
    /// keeps its own limits).
    pub fn intersect(&self, range: Option<[f64; 2]>) -> JointBox {
        let Some([lo, hi]) = range else {
            return self.clone();
        };
        let (lower, upper) = self
            .lower
            .iter()
            .zip(&self.upper)
            .map(|(&l, &u)| {
                let (a, b) = (l.max(lo), u.min(hi));
                if a <= b { (a, b) } else { (l, u) }
            })
            .unzip();
        JointBox { lower, upper }
    }

    /// Number of joints.
    pub fn dof(&self) -> usize {
        self.lower.len()
    }

    /// Whether `q` lies inside the limits.
    pub fn contains(&self, q: &[f64]) -> bool {
        q.len() == self.dof()
            && q.iter()
                .zip(self.lower.iter().zip(&self.upper))
                .all(|(x, (lo, hi))| *x >= *lo && *x <= *hi)
    }

    /// A configuration drawn uniformly inside the limits.
    pub fn sample(&self, rng: &mut impl Rng) -> Vec<f64> {
        self.lower
            .iter()
            .zip(&self.upper)
            .map(|(lo, hi)| lo + (hi - lo) * rng.random::<f64>())
            .collect()
    }

    /// A configuration exactly `distance` from `from` in a uniformly random direction, inside
    /// the limits; `None` if `tries` directions all leave them.
    pub fn sample_at_distance(
        &self,
        from: &[f64],
        distance: f64,
        tries: usize,
        rng: &mut impl Rng,
    ) -> Option<Vec<f64>> {
        for _ in 0..tries {
            let dir = random_direction(self.dof(), rng);
            let to: Vec<f64> = from
                .iter()
                .zip(&dir)
                .map(|(a, d)| a + distance * d)
                .collect();
            if self.contains(&to) {
                return Some(to);
            }
        }
        None
    }
}

/// A unit vector drawn uniformly on the sphere in `n` dimensions (normalised Gaussians).
pub fn random_direction(n: usize, rng: &mut impl Rng) -> Vec<f64> {
    loop {
        let v: Vec<f64> = (0..n).map(|_| standard_normal(rng)).collect();
        let norm = v.iter().map(|x| x * x).sum::<f64>().sqrt();
        if norm > 1e-9 {
            return v.into_iter().map(|x| x / norm).collect();
        }
    }
}

/// A standard normal draw (Box–Muller).
fn standard_normal(rng: &mut impl Rng) -> f64 {
    let u1: f64 = 1.0 - rng.random::<f64>(); // (0, 1]
    let u2: f64 = rng.random::<f64>();
    (-2.0 * u1.ln()).sqrt() * (std::f64::consts::TAU * u2).cos()
}

#[cfg(test)]
mod tests {
    use super::*;
    use rand::SeedableRng;
    use rand::rngs::ChaCha8Rng;

    #[test]
    fn samples_stay_inside_and_distance_is_exact() {
        let b = JointBox::new(vec![0.0, -1.0, 2.0], vec![3.0, 1.0, 2.5]);
        let mut rng = ChaCha8Rng::seed_from_u64(1);
        for _ in 0..1000 {
            let q = b.sample(&mut rng);
            assert!(b.contains(&q));
            if let Some(p) = b.sample_at_distance(&q, 0.3, 100, &mut rng) {
                assert!(b.contains(&p));
                let d: f64 = q
                    .iter()
                    .zip(&p)
                    .map(|(a, b)| (a - b) * (a - b))
                    .sum::<f64>()
                    .sqrt();
                assert!((d - 0.3).abs() < 1e-12);
            }
        }
    }

    #[test]
    fn same_seed_same_samples() {
        let b = JointBox::new(vec![0.0; 7], vec![1.0; 7]);
        let draw = |s| {
            let mut rng = ChaCha8Rng::seed_from_u64(s);
            (0..10).map(|_| b.sample(&mut rng)).collect::<Vec<_>>()
        };
        assert_eq!(draw(5), draw(5));
        assert_ne!(draw(5), draw(6));
    }
}
