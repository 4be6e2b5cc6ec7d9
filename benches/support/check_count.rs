//! A criterion measurement whose unit is the collision check: what a planner costs, counted
//! exactly instead of timed. Benchmarks add each plan's count to [`COLLISION_CHECKS`].

use std::sync::atomic::{AtomicU64, Ordering};

use criterion::Throughput;
use criterion::measurement::{Measurement, ValueFormatter};

/// Collision checks made by the benchmarked code so far (added by the benchmark routine).
pub static COLLISION_CHECKS: AtomicU64 = AtomicU64::new(0);

/// Adds `n` collision checks to the running total.
pub fn record(n: u64) {
    COLLISION_CHECKS.fetch_add(n, Ordering::Relaxed);
}

/// Measures the collision checks made between `start` and `end`.
pub struct CollisionChecks;

impl Measurement for CollisionChecks {
    type Intermediate = u64;
    type Value = u64;

    fn start(&self) -> u64 {
        COLLISION_CHECKS.load(Ordering::Relaxed)
    }
    fn end(&self, i: u64) -> u64 {
        COLLISION_CHECKS.load(Ordering::Relaxed) - i
    }
    fn add(&self, a: &u64, b: &u64) -> u64 {
        a + b
    }
    fn zero(&self) -> u64 {
        0
    }
    fn to_f64(&self, v: &u64) -> f64 {
        *v as f64
    }
    fn formatter(&self) -> &dyn ValueFormatter {
        &ChecksFormatter
    }
}

struct ChecksFormatter;

impl ValueFormatter for ChecksFormatter {
    fn scale_values(&self, typical: f64, values: &mut [f64]) -> &'static str {
        if typical >= 1e4 {
            values.iter_mut().for_each(|v| *v /= 1e3);
            "K checks"
        } else {
            "checks"
        }
    }
    fn scale_throughputs(
        &self,
        _typical: f64,
        _t: &Throughput,
        _values: &mut [f64],
    ) -> &'static str {
        "checks"
    }
    fn scale_for_machines(&self, _values: &mut [f64]) -> &'static str {
        "checks"
    }
}
