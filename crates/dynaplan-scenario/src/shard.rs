//! Shards: a problem set split into `count` contiguous slices, so that a cluster's job array can
//! generate (or evaluate) one slice per job, and the slices merge back into the set one job
//! would have made.
//!
//! Problem `i` of a set depends only on the set's seed and `i`, so generating the slices
//! `range()` of shards `0..count` and concatenating them in shard order gives exactly the
//! unsharded set.

use std::ops::Range;

use serde::{Deserialize, Serialize};

use crate::file::{ProblemSet, SetHeader};
use crate::problem_spec::ProblemSpec;

/// Slice `index` of `count` of a set of `total` problems.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Serialize, Deserialize)]
pub struct Shard {
    /// Which slice, from 0.
    pub index: usize,
    /// How many slices the set is split into.
    pub count: usize,
    /// Problems in the whole set.
    pub total: usize,
}

impl Shard {
    /// Parses `I/N` (0 ≤ I < N) for a set of `total` problems.
    pub fn parse(spec: &str, total: usize) -> Result<Shard, String> {
        let bad = || format!("shard `{spec}` is not of the form I/N with 0 ≤ I < N");
        let (i, n) = spec.split_once('/').ok_or_else(bad)?;
        let index: usize = i.trim().parse().map_err(|_| bad())?;
        let count: usize = n.trim().parse().map_err(|_| bad())?;
        if count == 0 || index >= count {
            return Err(bad());
        }
        Ok(Shard {
            index,
            count,
            total,
        })
    }

    /// The indices of the set's problems this shard holds.
    pub fn range(&self) -> Range<usize> {
        let at = |i: usize| i * self.total / self.count.max(1);
        at(self.index)..at(self.index + 1)
    }
}

/// The header every shard of one set shares (its own shard and writer left out).
fn common(header: &SetHeader) -> SetHeader {
    let mut h = header.clone();
    h.shard = None;
    h.created_by.clear();
    h
}

/// Merges the shards of one set (in any order) into the whole set's header and problems, in
/// index order. Refuses shards of different sets, a shard given twice or missing, and a shard
/// that is not complete.
pub fn merge_shards(sets: &[ProblemSet]) -> Result<(SetHeader, Vec<ProblemSpec>), String> {
    let first = sets.first().ok_or("no shard to merge")?;
    let Some(model) = first.header.shard else {
        return Err("the first set is not a shard (it was generated whole)".into());
    };
    let mut slots: Vec<Option<&ProblemSet>> = vec![None; model.count];
    for set in sets {
        let shard = set
            .header
            .shard
            .ok_or("a set to merge is not a shard (it was generated whole)")?;
        if common(&set.header) != common(&first.header)
            || shard.count != model.count
            || shard.total != model.total
        {
            return Err(format!(
                "shard {}/{} belongs to another set than shard {}/{}",
                shard.index, shard.count, model.index, model.count
            ));
        }
        let expected = shard.range().len();
        if set.problems.len() != expected {
            return Err(format!(
                "shard {}/{} holds {} of its {expected} problems (resume its generation first)",
                shard.index,
                shard.count,
                set.problems.len()
            ));
        }
        let slot = &mut slots[shard.index];
        if slot.is_some() {
            return Err(format!(
                "shard {}/{} is given twice",
                shard.index, shard.count
            ));
        }
        *slot = Some(set);
    }
    if let Some(missing) = slots.iter().position(Option::is_none) {
        return Err(format!("shard {missing}/{} is missing", model.count));
    }
    let mut header = first.header.clone();
    header.shard = None;
    let problems = slots
        .into_iter()
        .flatten()
        .flat_map(|s| s.problems.iter().cloned())
        .collect();
    Ok((header, problems))
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn shards_cover_the_set_once_in_order() {
        for (total, count) in [(10, 3), (7, 7), (3, 5), (0, 2), (100, 1)] {
            let mut next = 0;
            for index in 0..count {
                let r = Shard {
                    index,
                    count,
                    total,
                }
                .range();
                assert_eq!(r.start, next);
                next = r.end;
            }
            assert_eq!(next, total);
        }
    }

    #[test]
    fn bad_shard_specs_are_refused() {
        for bad in ["3/3", "1", "a/2", "0/0", "-1/2", "1/2/3"] {
            assert!(Shard::parse(bad, 10).is_err(), "{bad}");
        }
        assert_eq!(
            Shard::parse("1/4", 10).unwrap().range(),
            2..5,
            "slices are contiguous"
        );
    }
}
