//! The planner registry: registration order, replacement, typed errors, factories that build
//! on other entries.

use dynaplan_core::{
    PlanFailure, Planner, PlannerOutput, PlannerRegistry, PlannerSettings, Problem, RegistryError,
};

/// A planner that only says its name.
struct Named(String);

impl Planner for Named {
    fn name(&self) -> &str {
        &self.0
    }
    fn plan(&self, _: &Problem) -> PlannerOutput {
        PlannerOutput {
            result: Err(PlanFailure::NoPath),
            expanded_states: 0,
        }
    }
}

fn registry() -> PlannerRegistry {
    let mut r = PlannerRegistry::new();
    r.register("a", "first", |_, _| Ok(Box::new(Named("a".into()))))
        .register("b", "second", |_, s| {
            Ok(Box::new(Named(format!(
                "b for {}",
                s.env.as_deref().unwrap_or("?")
            ))))
        })
        // a factory that builds on another entry, as the hybrid planner does
        .register("wrapped", "wraps a", |r, s| {
            let inner = r.make("a", s)?;
            Ok(Box::new(Named(format!("wrapped {}", inner.name()))))
        })
        .register("broken", "never available", |_, _| {
            Err("its model is missing".into())
        });
    r
}

#[test]
fn planners_are_made_by_name_in_registration_order() {
    let r = registry();
    assert_eq!(r.names(), ["a", "b", "wrapped", "broken"]);
    assert_eq!(r.summary("b"), Some("second"));
    let settings = PlannerSettings::for_env("2arms");
    assert_eq!(r.make("b", &settings).unwrap().name(), "b for 2arms");
    assert_eq!(r.make("wrapped", &settings).unwrap().name(), "wrapped a");
}

#[test]
fn registering_a_name_again_replaces_it_in_place() {
    let mut r = registry();
    r.register("a", "mine", |_, _| Ok(Box::new(Named("mine".into()))));
    assert_eq!(r.names(), ["a", "b", "wrapped", "broken"]);
    let settings = PlannerSettings::default();
    assert_eq!(r.make("a", &settings).unwrap().name(), "mine");
    // the entries built on it see the replacement
    assert_eq!(r.make("wrapped", &settings).unwrap().name(), "wrapped mine");
}

#[test]
fn unknown_and_unavailable_planners_are_typed_errors() {
    let r = registry();
    let settings = PlannerSettings::default();
    match r.make("c", &settings) {
        Err(RegistryError::Unknown { name, known }) => {
            assert_eq!(name, "c");
            assert_eq!(known, ["a", "b", "wrapped", "broken"]);
        }
        other => panic!("{:?}", other.map(|p| p.name().to_string())),
    }
    let e = r.make("broken", &settings).map(|_| ()).unwrap_err();
    assert!(matches!(e, RegistryError::Unavailable { .. }));
    assert_eq!(e.to_string(), "planner `broken`: its model is missing");
    assert!(std::error::Error::source(&e).is_some());
}
