//! Fuzz-style tests of every reader of user files: thousands of mutated problem sets, problem
//! JSON, scene TOML, URDFs and model checkpoints (bit flips, truncations, splices, huge numbers)
//! through the library readers. None may panic; a problem set read back without error must be
//! the set that was written (its checksums leave no other way); sizes a file asks for are
//! bounded by `dynaplan_robot::limits` before anything is allocated.
//!
//! Every mutation comes from a fixed seed, so a failure names a reproducible case.

use std::panic::{AssertUnwindSafe, catch_unwind};
use std::path::{Path, PathBuf};
use std::sync::Arc;

use dynaplan::gnn::load_checkpoint;
use dynaplan::roadmap::Connection;
use dynaplan::robot::{UrdfOptions, load_arm_from_str};
use dynaplan::scenario::{
    ArmLibrary, Environment, GeneratorConfig, Instance, ProblemGenerator, ProblemSet,
    ProblemSetWriter, ProblemSpec, SetHeader, Verdict,
    fixtures::{fixture, fixtures_dir},
    scene::SceneFile,
};
use rand::rngs::StdRng;
use rand::{RngExt, SeedableRng};

fn scratch(name: &str) -> PathBuf {
    let dir = std::env::temp_dir().join(format!("dynaplan-fuzz-{}-{name}", std::process::id()));
    let _ = std::fs::remove_dir_all(&dir);
    std::fs::create_dir_all(&dir).unwrap();
    dir
}

/// Runs `f`, failing the test with `case` if it panics.
fn no_panic<T>(case: &str, f: impl FnOnce() -> T) -> T {
    match catch_unwind(AssertUnwindSafe(f)) {
        Ok(v) => v,
        Err(_) => panic!("panicked on {case}"),
    }
}

/// One mutation of `bytes`: a bit flip, a truncation, a splice of two pieces, or a run of
/// bytes overwritten with a random value.
fn mutate(bytes: &[u8], rng: &mut StdRng) -> (String, Vec<u8>) {
    let n = bytes.len();
    match rng.random_range(0..4u8) {
        0 => {
            let mut out = bytes.to_vec();
            let at = rng.random_range(0..n);
            let bit = rng.random_range(0..8u32);
            out[at] ^= 1 << bit;
            (format!("bit {bit} of byte {at} flipped"), out)
        }
        1 => {
            let at = rng.random_range(0..n);
            (format!("cut at {at}"), bytes[..at].to_vec())
        }
        2 => {
            let (a, b) = (rng.random_range(0..n), rng.random_range(0..n));
            let mut out = bytes[..a.min(b)].to_vec();
            out.extend_from_slice(&bytes[a.max(b)..]);
            out.extend_from_slice(&bytes[a.min(b)..a.max(b)]);
            (
                format!("pieces {}..{} moved to the end", a.min(b), a.max(b)),
                out,
            )
        }
        _ => {
            let mut out = bytes.to_vec();
            let at = rng.random_range(0..n);
            let len = rng.random_range(1..=8usize).min(n - at);
            let fill = rng.random::<u8>();
            out[at..at + len].fill(fill);
            (format!("{len} bytes at {at} set to {fill:#x}"), out)
        }
    }
}

/// Text with one number replaced by a hostile one (huge, tiny, negative, beyond `f32`, NaN-ish
/// spellings, beyond `u64`).
fn huge_number(text: &str, rng: &mut StdRng) -> (String, String) {
    const HOSTILE: [&str; 10] = [
        "1e300",
        "1e39",
        "-1",
        "0",
        "1e-300",
        "1000000000000",
        "18446744073709551615",
        "99999999999999999999999",
        "-1e20",
        "4294967296",
    ];
    let numbers: Vec<(usize, usize)> = {
        let b = text.as_bytes();
        let mut out = Vec::new();
        let mut i = 0;
        while i < b.len() {
            if b[i].is_ascii_digit() && (i == 0 || !b[i - 1].is_ascii_alphanumeric()) {
                let start = if i > 0 && b[i - 1] == b'-' { i - 1 } else { i };
                let mut end = i;
                while end < b.len() && (b[end].is_ascii_digit() || b".eE+-".contains(&b[end])) {
                    end += 1;
                }
                out.push((start, end));
                i = end;
            } else {
                i += 1;
            }
        }
        out
    };
    if numbers.is_empty() {
        return ("no number".into(), text.to_string());
    }
    let (start, end) = numbers[rng.random_range(0..numbers.len())];
    let value = HOSTILE[rng.random_range(0..HOSTILE.len())];
    (
        format!("`{}` at {start} replaced by {value}", &text[start..end]),
        format!("{}{value}{}", &text[..start], &text[end..]),
    )
}

/// Mutation `i` of a text file: a hostile number for even `i`, a byte mutation for odd.
fn mutate_text(text: &str, i: usize, rng: &mut StdRng) -> (String, String) {
    if i.is_multiple_of(2) {
        huge_number(text, rng)
    } else {
        let (case, bytes) = mutate(text.as_bytes(), rng);
        (case, String::from_utf8_lossy(&bytes).into_owned())
    }
}

fn small_set(dir: &Path) -> (PathBuf, Vec<ProblemSpec>) {
    let lib = Arc::new(ArmLibrary::new());
    let env = Environment::load("2arms", &lib).unwrap();
    let config = GeneratorConfig {
        samples: 30,
        connection: Connection::Knn { k: 5 },
        ..GeneratorConfig::default()
    };
    let keep = |_: &Instance| Verdict::Keep {
        sipp_arrival: Some(7),
    };
    let specs = ProblemGenerator::new(env, config.clone(), lib)
        .unwrap()
        .generate(11, 0..3, &keep, &|_| {})
        .unwrap();
    let header = SetHeader {
        env: "2arms".into(),
        set_seed: Some(11),
        hard: false,
        generator: Some(config),
        preset: None,
        created_by: "fuzz".into(),
        shard: None,
    };
    let path = dir.join("set.dps");
    let mut w = ProblemSetWriter::create(&path, &header).unwrap();
    for s in &specs {
        w.write(s).unwrap();
    }
    drop(w);
    (path, specs)
}

#[test]
fn mutated_problem_sets_are_refused_or_read_as_written() {
    let dir = scratch("dps");
    let (path, specs) = small_set(&dir);
    let bytes = std::fs::read(&path).unwrap();
    let mut rng = StdRng::seed_from_u64(0x5e75);
    let (mut refused, mut same) = (0, 0);
    let file = dir.join("mutated.dps");
    for _ in 0..2000 {
        let (case, mutated) = mutate(&bytes, &mut rng);
        std::fs::write(&file, &mutated).unwrap();
        for strict in [true, false] {
            let read = no_panic(&case, || {
                if strict {
                    ProblemSet::read(&file)
                } else {
                    ProblemSet::read_readable(&file)
                }
            });
            match read {
                Err(_) => refused += 1,
                Ok(set) => {
                    // the strict reader gives the whole set; the lenient one whole records
                    // before a cut, never a record that was not written
                    if strict {
                        // a cut exactly between two records (or after the header) leaves a
                        // shorter set that is whole: appended sets have no count to miss
                        if set.problems.len() < specs.len() && bytes.starts_with(&mutated) {
                            assert_eq!(
                                set.problems[..],
                                specs[..set.problems.len()],
                                "{case}: a different record read silently"
                            );
                        } else {
                            assert_eq!(
                                set.problems, specs,
                                "{case}: a different set read silently"
                            );
                        }
                    } else {
                        assert_eq!(
                            set.problems[..],
                            specs[..set.problems.len()],
                            "{case}: a different record read silently"
                        );
                    }
                    same += 1;
                }
            }
        }
    }
    assert!(refused > 2000, "{refused} refused, {same} read");
    std::fs::remove_dir_all(&dir).ok();
}

#[test]
fn mutated_problem_json_never_panics_and_never_allocates_without_bound() {
    let dir = scratch("json");
    let (_, specs) = small_set(&dir);
    let text = serde_json::to_string(&specs[0]).unwrap();
    let library = ArmLibrary::new();
    let mut rng = StdRng::seed_from_u64(0x1505);
    let mut built = 0;
    for i in 0..1500 {
        let (case, mutated) = mutate_text(&text, i, &mut rng);
        no_panic(&case, || {
            if let Ok(spec) = serde_json::from_str::<ProblemSpec>(&mutated)
                && spec.instantiate(&library).is_ok()
            {
                built += 1;
            }
        });
    }
    assert!(built > 0, "some mutations keep a valid problem");
    std::fs::remove_dir_all(&dir).ok();
}

#[test]
fn mutated_scene_files_never_panic() {
    let dir = scratch("scene");
    // the fixture names its URDFs relative to the scenes folder: made absolute here
    let original = std::fs::read_to_string(fixture("scenes/2arms_crossing.toml"))
        .unwrap()
        .replace(
            "../robots/",
            &format!("{}/robots/", fixtures_dir().display()),
        );
    let library = ArmLibrary::new();
    let mut rng = StdRng::seed_from_u64(0x5ce7e);
    for i in 0..600 {
        let (case, mutated) = mutate_text(&original, i, &mut rng);
        let file = dir.join("scene.toml");
        std::fs::write(&file, &mutated).unwrap();
        no_panic(&case, || {
            if let Ok(scene) = SceneFile::load(&file) {
                let _ = scene.world.build(&library);
            }
        });
    }
    std::fs::remove_dir_all(&dir).ok();
}

#[test]
fn mutated_urdfs_never_panic() {
    let planar_path = fixture("robots/planar_2dof/planar_2dof.urdf");
    let planar = std::fs::read_to_string(&planar_path).unwrap();
    let dir = planar_path.parent().unwrap().to_path_buf();
    let mut rng = StdRng::seed_from_u64(0x0d7f);
    for i in 0..3000 {
        let (case, mutated) = mutate_text(&planar, i, &mut rng);
        no_panic(&case, || {
            let _ = load_arm_from_str(&mutated, &dir, &UrdfOptions::default());
        });
    }
}

#[test]
fn mutated_checkpoints_never_panic() {
    let dir = scratch("model");
    let models = fixtures_dir().join("models");
    let summed = std::fs::read_to_string(models.join("2arms.json")).unwrap();
    // without the checksum, mutations reach the network's construction and burn's loader
    let mut value: serde_json::Value = serde_json::from_str(&summed).unwrap();
    assert!(value.as_object_mut().unwrap().remove("checksum").is_some());
    let unsummed = serde_json::to_string_pretty(&value).unwrap();
    let weights = std::fs::read(models.join("2arms.bpk")).unwrap();
    let device = dynaplan::gnn::ComputeBackend::Flex.device();
    let path = dir.join("m");
    let mut rng = StdRng::seed_from_u64(0xb9c);
    let mut loaded = 0;
    for i in 0..400 {
        let manifest = if i % 4 < 2 { &summed } else { &unsummed };
        let (case, json, bpk) = if i % 2 == 0 {
            let (case, json) = huge_number(manifest, &mut rng);
            (case, json.into_bytes(), weights.clone())
        } else {
            let (case, bpk) = mutate(&weights, &mut rng);
            (
                format!("weights: {case}"),
                manifest.clone().into_bytes(),
                bpk,
            )
        };
        std::fs::write(path.with_extension("json"), &json).unwrap();
        std::fs::write(path.with_extension("bpk"), &bpk).unwrap();
        let ok = no_panic(&case, || {
            load_checkpoint(&path, Some("2arms"), &device).is_ok()
        });
        // changed weights under a checksum are always refused
        assert!(
            !(ok && i % 4 == 1 && bpk != weights),
            "{case}: accepted despite the checksum"
        );
        loaded += usize::from(ok);
    }
    assert!(loaded < 400, "some mutations are refused");
    std::fs::remove_dir_all(&dir).ok();
}

#[test]
fn every_shipped_model_carries_a_checksum_that_matches() {
    let device = dynaplan::gnn::ComputeBackend::Flex.device();
    let mut manifests: Vec<PathBuf> = std::fs::read_dir(fixtures_dir().join("models"))
        .unwrap()
        .map(|e| e.unwrap().path())
        .filter(|p| p.extension().is_some_and(|e| e == "json"))
        .collect();
    manifests.sort();
    assert!(manifests.len() >= 6, "{manifests:?}");
    for path in manifests {
        let (_, manifest) = load_checkpoint(&path, None, &device)
            .unwrap_or_else(|e| panic!("{}: {e}", path.display()));
        assert!(manifest.checksum.is_some(), "{}", path.display());
    }
}
