//! A run is one of three things — solved, failed with a typed cause, or a plan the validator
//! rejected — and run logs keep it so: flat fields for scripts, the typed cause beside them,
//! and records whose fields contradict each other refused.

use dynaplan_core::{PlanFailure, PlanStats, PlanViolation};
use dynaplan_eval::{Run, RunResult};

fn stats() -> PlanStats {
    PlanStats {
        collision_checks: 12,
        edge_checks: 3,
        ..PlanStats::default()
    }
}

fn all_kinds() -> Vec<Run> {
    vec![
        Run::solved(17, 9, stats()),
        Run::failed(
            PlanFailure::DeadEnd {
                vertex: 4,
                time: 11,
            },
            stats(),
        ),
        Run::failed(PlanFailure::Budget(200), stats()),
        Run {
            result: RunResult::Rejected(PlanViolation::Collision {
                index: 2,
                time: 5,
                contacts: Vec::new(),
            }),
            stats: stats(),
        },
    ]
}

#[test]
fn every_kind_of_run_survives_a_run_log() {
    for run in all_kinds() {
        let json = serde_json::to_value(&run).unwrap();
        let back: Run = serde_json::from_value(json.clone()).unwrap();
        assert_eq!(back, run, "{json}");
        // the flat fields scripts read
        assert_eq!(json["success"], run.success());
        assert_eq!(json["invalid_plan"], run.invalid_plan());
        assert_eq!(json["failure"].as_str().map(String::from), run.failure());
    }
}

#[test]
fn the_cause_is_stored_as_docs_formats_md_says() {
    let json = serde_json::to_value(&all_kinds()[1]).unwrap();
    assert_eq!(
        json["cause"],
        serde_json::json!({"failed": {"dead_end": {"vertex": 4, "time": 11}}})
    );
    let json = serde_json::to_value(&all_kinds()[2]).unwrap();
    assert_eq!(
        json["cause"],
        serde_json::json!({"failed": {"budget": 200}})
    );
    let json = serde_json::to_value(Run::failed(PlanFailure::NoPath, stats())).unwrap();
    assert_eq!(json["cause"], serde_json::json!({"failed": "no_path"}));
    let json = serde_json::to_value(&all_kinds()[3]).unwrap();
    assert_eq!(
        json["cause"],
        serde_json::json!({"rejected": {"collision": {"index": 2, "time": 5}}})
    );
}

#[test]
fn the_accessors_follow_the_result() {
    let [solved, dead_end, _, rejected] = &all_kinds()[..] else {
        unreachable!()
    };
    assert_eq!(
        (solved.success(), solved.duration(), solved.decisions()),
        (true, Some(17), Some(9))
    );
    assert_eq!(solved.failure(), None);
    assert_eq!((dead_end.success(), dead_end.duration()), (false, None));
    assert_eq!(dead_end.failure().unwrap(), "dead end at vertex 4, step 11");
    assert!(rejected.invalid_plan() && !rejected.success());
    assert!(
        rejected
            .failure()
            .unwrap()
            .starts_with("invalid plan: collision at step 5")
    );
}

#[test]
fn records_that_contradict_themselves_or_lack_a_cause_are_refused() {
    let solved = serde_json::to_value(Run::solved(17, 9, stats())).unwrap();
    let failed = serde_json::to_value(Run::failed(PlanFailure::NoPath, stats())).unwrap();
    let edit = |mut v: serde_json::Value, key: &str, value: serde_json::Value| {
        v[key] = value;
        v
    };
    let mut without_cause = failed.clone();
    without_cause.as_object_mut().unwrap().remove("cause");
    let cases = [
        (edit(solved.clone(), "success", false.into()), "contradict"),
        (
            edit(solved.clone(), "invalid_plan", true.into()),
            "contradict",
        ),
        (edit(failed.clone(), "success", true.into()), "contradict"),
        (edit(failed.clone(), "duration", 4.into()), "contradict"),
        (
            edit(failed.clone(), "invalid_plan", true.into()),
            "contradict",
        ),
        (without_cause, "typed `cause`"),
    ];
    for (record, why) in cases {
        let e = serde_json::from_value::<Run>(record.clone()).unwrap_err();
        assert!(e.to_string().contains(why), "{record}: {e}");
    }
}
