//! The paper's metrics over a problem set, plus wall time.
//!
//! * success rate: fraction of problems with a valid plan; its standard deviation is over
//!   `groups` random groups of the problems (as the paper reports it);
//! * path time ratio: mean over the planner's successes of its duration / SIPP's optimum;
//! * collision checks, edge checks, expanded states, wall time: means over the problems every
//!   listed planner solved (the paper's rule), so that planners are compared on the same
//!   problems.
//!
//! A figure with nothing to average over is `None` (`null` in JSON).

use std::collections::BTreeMap;

use rand::SeedableRng;
use rand::rngs::ChaCha8Rng;
use rand::seq::SliceRandom;
use serde::Serialize;

use crate::run::Run;

/// One planner's figures.
#[derive(Debug, Clone, PartialEq, Serialize, serde::Deserialize)]
pub struct PlannerSummary {
    /// Fraction of problems solved with a valid plan.
    pub success_rate: f64,
    /// Standard deviation of the success rate over the groups.
    pub success_rate_std: Option<f64>,
    /// Mean over successes of duration / optimal duration.
    pub path_time_ratio: Option<f64>,
    /// Mean collision checks on the common successes.
    pub collision_checks: Option<f64>,
    /// Mean edge checks (motion validations) on the common successes.
    pub edge_checks: Option<f64>,
    /// Mean collision checks in the paper's unit for the learned planner and Dijkstra-H
    /// (`1 + ⌊d / 0.5⌋` per edge attempt) on the common successes.
    #[serde(default)]
    pub paper_checks: Option<f64>,
    /// Mean interval checks (continuous-time model) on the common successes.
    #[serde(default)]
    pub interval_checks: Option<f64>,
    /// Mean distance queries of those interval checks on the common successes.
    #[serde(default)]
    pub distance_queries: Option<f64>,
    /// Mean decisions (moves plus waited steps) of the planner's own successful plans.
    #[serde(default)]
    pub decisions: Option<f64>,
    /// Mean expanded states on the common successes.
    pub expanded_states: Option<f64>,
    /// Mean wall time in milliseconds on the common successes.
    pub wall_ms: Option<f64>,
    /// Median wall time in milliseconds over all problems.
    pub wall_ms_median: Option<f64>,
    /// Median collision checks over all problems.
    pub collision_checks_median: Option<f64>,
    /// Mean collision checks over all problems (successes and failures).
    pub collision_checks_all: Option<f64>,
    /// Mean collision checks over the problems this planner solved.
    pub collision_checks_own: Option<f64>,
    /// Mean wall time in milliseconds over the problems this planner solved.
    pub wall_ms_own: Option<f64>,
    /// Plans returned that failed validation (should be 0).
    pub invalid_plans: usize,
    /// Valid plans a sub-step check found colliding between two steps (`None`: not checked).
    #[serde(default)]
    pub collide_between: Option<usize>,
}

/// The evaluation of planners on a problem set.
#[derive(Debug, Clone, PartialEq, Serialize, serde::Deserialize)]
pub struct EvalReport {
    /// Environment of the set.
    pub env: String,
    /// Number of problems.
    pub problems: usize,
    /// Problems every planner solved.
    pub common_successes: usize,
    /// Groups the success-rate deviation is computed over.
    pub groups: usize,
    /// Figures per planner name.
    pub planners: BTreeMap<String, PlannerSummary>,
    /// Planner names in the order they were given.
    pub order: Vec<String>,
}

fn mean(xs: impl IntoIterator<Item = f64>) -> Option<f64> {
    let (mut s, mut n) = (0.0, 0usize);
    for x in xs {
        s += x;
        n += 1;
    }
    (n > 0).then(|| s / n as f64)
}

fn median(mut xs: Vec<f64>) -> Option<f64> {
    if xs.is_empty() {
        return None;
    }
    xs.sort_by(f64::total_cmp);
    let n = xs.len();
    Some(if n % 2 == 1 {
        xs[n / 2]
    } else {
        (xs[n / 2 - 1] + xs[n / 2]) / 2.0
    })
}

/// Sample standard deviation (`None` for fewer than two values).
fn std_dev(xs: &[f64]) -> Option<f64> {
    if xs.len() < 2 {
        return None;
    }
    let m = xs.iter().sum::<f64>() / xs.len() as f64;
    Some((xs.iter().map(|x| (x - m) * (x - m)).sum::<f64>() / (xs.len() - 1) as f64).sqrt())
}

/// The optimal duration of every problem of `problems` (steps from its start time): the SIPP
/// arrival stored with the problem, else that of a planner called `sipp` among `names` that was
/// run on it (`runs[p][i]`), else unknown. What [`summarise`] takes as `optimal`.
pub fn optimal_durations(
    problems: &[dynaplan_scenario::ProblemSpec],
    names: &[String],
    runs: &[Vec<Run>],
) -> Vec<Option<usize>> {
    let sipp = names.iter().position(|n| n == "sipp");
    problems
        .iter()
        .enumerate()
        .map(|(i, spec)| {
            spec.sipp_arrival
                .map(|t| t.saturating_sub(spec.start_time))
                .or_else(|| sipp.and_then(|p| runs.get(p)?.get(i)?.duration()))
        })
        .collect()
}

/// Summarises `runs[p][i]` (planner `p`, problem `i`) for the planners `names`.
/// `optimal[i]` is the optimal duration of problem `i` (SIPP's), if known; the groups are drawn
/// with `seed`.
pub fn summarise(
    env: &str,
    names: &[String],
    runs: &[Vec<Run>],
    optimal: &[Option<usize>],
    groups: usize,
    seed: u64,
) -> EvalReport {
    let n = optimal.len();
    let common: Vec<usize> = (0..n)
        .filter(|&i| runs.iter().all(|r| r[i].success()))
        .collect();
    let mut order: Vec<usize> = (0..n).collect();
    order.shuffle(&mut ChaCha8Rng::seed_from_u64(seed));
    let groups = groups.max(1);
    let mut planners = BTreeMap::new();
    for (name, r) in names.iter().zip(runs) {
        let group_rates: Vec<f64> = (0..groups)
            .filter_map(|g| {
                let members: Vec<usize> = order.iter().copied().skip(g).step_by(groups).collect();
                (!members.is_empty()).then(|| {
                    members.iter().filter(|&&i| r[i].success()).count() as f64
                        / members.len() as f64
                })
            })
            .collect();
        let on_common = |f: &dyn Fn(&Run) -> f64| mean(common.iter().map(|&i| f(&r[i])));
        planners.insert(
            name.clone(),
            PlannerSummary {
                success_rate: if n == 0 {
                    0.0
                } else {
                    r.iter().filter(|x| x.success()).count() as f64 / n as f64
                },
                success_rate_std: std_dev(&group_rates),
                path_time_ratio: mean((0..n).filter_map(|i| r[i].path_time_ratio(optimal[i]))),
                collision_checks: on_common(&|x| x.stats.collision_checks as f64),
                edge_checks: on_common(&|x| x.stats.edge_checks as f64),
                paper_checks: on_common(&|x| x.stats.paper_checks as f64),
                interval_checks: on_common(&|x| x.stats.interval_checks as f64),
                distance_queries: on_common(&|x| x.stats.distance_queries as f64),
                decisions: mean(r.iter().filter_map(|x| x.decisions().map(|d| d as f64))),
                expanded_states: on_common(&|x| x.stats.expanded_states as f64),
                wall_ms: on_common(&|x| x.stats.wall_ms),
                wall_ms_median: median(r.iter().map(|x| x.stats.wall_ms).collect()),
                collision_checks_median: median(
                    r.iter().map(|x| x.stats.collision_checks as f64).collect(),
                ),
                collision_checks_all: mean(r.iter().map(|x| x.stats.collision_checks as f64)),
                collision_checks_own: mean(
                    r.iter()
                        .filter(|x| x.success())
                        .map(|x| x.stats.collision_checks as f64),
                ),
                wall_ms_own: mean(r.iter().filter(|x| x.success()).map(|x| x.stats.wall_ms)),
                invalid_plans: r.iter().filter(|x| x.invalid_plan()).count(),
                collide_between: r.iter().any(|x| x.collides_between().is_some()).then(|| {
                    r.iter()
                        .filter(|x| x.collides_between() == Some(true))
                        .count()
                }),
            },
        );
    }
    EvalReport {
        env: env.to_string(),
        problems: n,
        common_successes: common.len(),
        groups,
        planners,
        order: names.to_vec(),
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use dynaplan_core::PlanStats;

    fn run(success: bool, duration: usize, checks: u64) -> Run {
        let stats = PlanStats {
            collision_checks: checks,
            ..PlanStats::default()
        };
        if success {
            Run::solved(duration, duration / 10, stats)
        } else {
            Run::failed(dynaplan_core::PlanFailure::NoPath, stats)
        }
    }

    #[test]
    fn common_successes_and_ratios() {
        let names = vec!["a".to_string(), "b".to_string()];
        let runs = vec![
            vec![run(true, 10, 100), run(true, 20, 200), run(true, 30, 300)],
            vec![run(true, 12, 10), run(false, 0, 5), run(true, 30, 30)],
        ];
        let optimal = vec![Some(10), Some(20), Some(30)];
        let r = summarise("x", &names, &runs, &optimal, 1, 0);
        assert_eq!(r.common_successes, 2);
        let a = &r.planners["a"];
        let b = &r.planners["b"];
        assert_eq!(a.collision_checks, Some(200.0)); // problems 0 and 2
        assert_eq!(b.collision_checks, Some(20.0));
        assert_eq!(a.path_time_ratio, Some(1.0));
        assert!((b.path_time_ratio.unwrap() - 1.1).abs() < 1e-12);
        assert!((b.success_rate - 2.0 / 3.0).abs() < 1e-12);
        assert_eq!(b.success_rate_std, None); // one group
        assert_eq!(b.collision_checks_own, Some(20.0)); // problems 0 and 2, b's own
        assert_eq!(b.collision_checks_all, Some(15.0));
        assert_eq!(b.decisions, Some(2.0)); // b's own successes: 12 / 10 and 30 / 10 steps
        assert_eq!(a.decisions, Some(2.0));
    }

    #[test]
    fn nothing_to_average_is_none() {
        let names = vec!["a".to_string()];
        let runs = vec![vec![run(false, 0, 1)]];
        let r = summarise("x", &names, &runs, &[Some(5)], 5, 0);
        assert_eq!(r.planners["a"].collision_checks, None);
        assert_eq!(r.planners["a"].path_time_ratio, None);
        assert_eq!(r.planners["a"].success_rate, 0.0);
    }
}
