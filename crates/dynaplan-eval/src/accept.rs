//! Which drawn problems a problem set keeps: those SIPP solves (the paper's random sets), or
//! those SIPP solves and Dijkstra-H fails (the paper's hard sets).

use dynaplan_core::{Planner, run_planner};
use dynaplan_scenario::{Instance, Verdict};
use dynaplan_sipp::{DijkstraH, Sipp};

/// The acceptance test of a problem set: keeps SIPP-solvable problems, and with `hard` only
/// those Dijkstra-H fails. Records SIPP's arrival time.
///
/// For a hard set Dijkstra-H runs first: a problem it solves has a plan, so SIPP would solve it
/// too and it is rejected either way; SIPP (hundreds of times Dijkstra-H's cost) runs only on
/// the few it fails. The same problems are kept as with SIPP first.
pub fn acceptance(hard: bool) -> impl Fn(&Instance) -> Verdict + Sync {
    move |instance: &Instance| {
        if hard && DijkstraH::new().plan(&instance.problem).result.is_ok() {
            return Verdict::Reject;
        }
        let sipp = run_planner(&Sipp, &instance.problem);
        let Some(arrival) = sipp.arrival_time() else {
            return Verdict::Reject;
        };
        Verdict::Keep {
            sipp_arrival: Some(arrival),
        }
    }
}
