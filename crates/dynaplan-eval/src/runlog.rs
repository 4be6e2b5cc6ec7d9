//! Every run of an evaluation, kept so that evaluations of a set's slices (one per cluster job)
//! merge into the evaluation of the whole set.

use serde::{Deserialize, Serialize};

use crate::metrics::{EvalReport, summarise};
use crate::run::Run;

/// The runs of some planners on the problems `first..first + optimal.len()` of a set of
/// `total` problems.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct RunLog {
    /// Environment of the set.
    pub env: String,
    /// The planners, in order.
    pub planners: Vec<String>,
    /// Problems in the whole set.
    pub total: usize,
    /// Index of the first problem evaluated here.
    pub first: usize,
    /// Optimal arrival of each problem evaluated here, if known.
    pub optimal: Vec<Option<usize>>,
    /// `runs[p][i]`: planner `p` on problem `first + i`.
    pub runs: Vec<Vec<Run>>,
}

impl RunLog {
    /// Joins logs of contiguous slices of one set (in any order) into one; refuses logs of
    /// other sets or planners, gaps and overlaps.
    pub fn merge(mut parts: Vec<RunLog>) -> Result<RunLog, String> {
        // an empty slice (an empty shard) sorts before the slice that starts where it does
        parts.sort_by_key(|p| (p.first, p.optimal.len()));
        let mut merged = parts.first().cloned().ok_or("no run log to merge")?;
        if merged.first != 0 {
            return Err(format!("problems 0..{} are missing", merged.first));
        }
        for part in &parts[1..] {
            if part.env != merged.env
                || part.planners != merged.planners
                || part.total != merged.total
            {
                return Err(format!(
                    "the log of problems from {} is of another set or other planners",
                    part.first
                ));
            }
            let end = merged.first + merged.optimal.len();
            if part.first > end {
                return Err(format!("problems {end}..{} are missing", part.first));
            }
            if part.first < end {
                let overlap_end = end.min(part.first + part.optimal.len());
                return Err(format!(
                    "problems {}..{overlap_end} are given twice",
                    part.first
                ));
            }
            merged.optimal.extend_from_slice(&part.optimal);
            for (into, from) in merged.runs.iter_mut().zip(&part.runs) {
                into.extend_from_slice(from);
            }
        }
        let end = merged.optimal.len();
        if end != merged.total {
            return Err(format!("problems {end}..{} are missing", merged.total));
        }
        Ok(merged)
    }

    /// The runs of `planners` alone, in that order (their common successes then count only
    /// these planners, as an evaluation of them alone would); refuses a planner the log lacks.
    pub fn select(&self, planners: &[String]) -> Result<RunLog, String> {
        let runs = planners
            .iter()
            .map(|name| {
                self.planners
                    .iter()
                    .position(|p| p == name)
                    .map(|i| self.runs[i].clone())
                    .ok_or_else(|| {
                        format!(
                            "the run log has no planner `{name}` (it has {})",
                            self.planners.join(", ")
                        )
                    })
            })
            .collect::<Result<Vec<_>, String>>()?;
        Ok(RunLog {
            planners: planners.to_vec(),
            runs,
            ..self.clone()
        })
    }

    /// The paper's metrics over these runs (`groups` random groups from `seed`).
    pub fn summarise(&self, groups: usize, seed: u64) -> EvalReport {
        summarise(
            &self.env,
            &self.planners,
            &self.runs,
            &self.optimal,
            groups,
            seed,
        )
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    fn part(first: usize, len: usize) -> RunLog {
        RunLog {
            env: "2arms".into(),
            planners: vec![],
            total: 10,
            first,
            optimal: vec![None; len],
            runs: vec![],
        }
    }

    #[test]
    fn overlapping_logs_name_the_overlap_in_order() {
        let err = RunLog::merge(vec![part(0, 6), part(4, 6)]).unwrap_err();
        assert_eq!(err, "problems 4..6 are given twice");
        let err = RunLog::merge(vec![part(0, 3), part(5, 5)]).unwrap_err();
        assert_eq!(err, "problems 3..5 are missing");
        assert_eq!(
            RunLog::merge(vec![part(4, 6), part(0, 4)]).unwrap().first,
            0
        );
        // empty shards merge wherever they start
        let merged = RunLog::merge(vec![part(4, 6), part(10, 0), part(4, 0), part(0, 4)]);
        assert_eq!(merged.unwrap().optimal.len(), 10);
    }
}
