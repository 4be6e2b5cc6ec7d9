//! Cost curves (issue 34): how SIPP, lazy SIPP and the hybrid grow with the work, one size at a
//! time from the paper's 2arms setting (1000 samples, k = 50, T = 40, one obstacle arm,
//! continuous time): roadmap vertices 1K → 100K, horizon 40 → 400 steps (the obstacles sweep the
//! same distance more slowly), obstacle arms 1 → 8, and degrees of freedom 2 → 7 (2arms, then
//! the iiwa with fitted capsules frozen to 4 and 5 joints, and whole: `kuka4`/`kuka5`/`kuka7`
//! `-capsules`, one iiwa obstacle and cuboids). Each point is the median wall time of a planner
//! over a few problems drawn for it (one thread), with the fitted exponent of each line
//! (`cost ≈ a · size^b`), and SIPP's safe-interval table is weighed in bytes per vertex-step.
//! The hybrid runs where its shipped model fits the world (not with more obstacle arms than its
//! model was trained with).
//!
//! `cargo bench --bench cost_curves` writes `target/cost-curves/cost-curves.md` and
//! `cost-curves.svg` (docs/benchmarks.md shows them); `COST_CURVES=quick` draws the small sizes
//! only (a smoke run of a few seconds).

use std::fmt::Write as _;
use std::sync::Arc;

use dynaplan::core::{Planner, PlannerSettings, Problem, run_planner};
use dynaplan::robot::TimeModel;
use dynaplan::scenario::preset::preset_path;
use dynaplan::scenario::{
    ArmLibrary, EnvPreset, Environment, GeneratorConfig, ProblemGenerator, Verdict, problem_seed,
};
use dynaplan::sipp::SafeIntervals;
use dynaplan::viz::{CurvePanel, fitted_exponent, plot_curves};

/// The planners measured.
const PLANNERS: [&str; 3] = ["sipp", "lazy-sipp", "hybrid"];

/// One point of one axis: the environment, the change to it, the size it stands for.
struct Setting {
    env: &'static str,
    samples: usize,
    horizon: Option<usize>,
    obstacles: Option<usize>,
    size: f64,
}

/// What was measured at one setting.
struct Measured {
    size: f64,
    /// Median wall ms per planner (`None`: not run there).
    wall_ms: Vec<Option<f64>>,
    /// Mean collision checks per planner.
    checks: Vec<Option<f64>>,
    /// SIPP's safe-interval table, bytes per vertex-step.
    table_bytes: f64,
}

fn preset(s: &Setting) -> EnvPreset {
    let mut p = EnvPreset::load(&preset_path(s.env).expect("a shipped preset")).unwrap();
    if let Some(h) = s.horizon {
        p.horizon = h;
    }
    if let Some(n) = s.obstacles {
        let first = p.obstacles[0].clone();
        p.obstacles = vec![first; n];
    }
    p
}

fn problems(s: &Setting, count: usize, library: &Arc<ArmLibrary>) -> Vec<Problem> {
    let env = Environment::from_preset(preset(s), library).unwrap();
    let config = GeneratorConfig {
        samples: s.samples,
        time_model: Some(TimeModel::Continuous),
        ..GeneratorConfig::default()
    };
    let generator = ProblemGenerator::new(env, config, library.clone()).unwrap();
    let keep = |_: &dynaplan::scenario::Instance| Verdict::Keep { sipp_arrival: None };
    (0..count)
        .map(|i| {
            let (_, instance) = generator.generate_one(problem_seed(34, i), &keep).unwrap();
            instance.problem
        })
        .collect()
}

fn median(mut v: Vec<f64>) -> f64 {
    v.sort_by(f64::total_cmp);
    let n = v.len();
    if n % 2 == 1 {
        v[n / 2]
    } else {
        0.5 * (v[n / 2 - 1] + v[n / 2])
    }
}

fn measure(s: &Setting, count: usize, library: &Arc<ArmLibrary>) -> Measured {
    let problems = problems(s, count, library);
    let registry = dynaplan::planners();
    // the hybrid's model is trained for the preset's obstacle arms
    let model_fits = s.obstacles.is_none_or(|n| n == 1);
    let mut wall_ms = Vec::new();
    let mut checks = Vec::new();
    for name in PLANNERS {
        if name == "hybrid" && !model_fits {
            wall_ms.push(None);
            checks.push(None);
            continue;
        }
        let planner: Box<dyn Planner> = registry
            .make(name, &PlannerSettings::for_env(s.env))
            .unwrap();
        let outs: Vec<_> = problems
            .iter()
            .map(|p| run_planner(planner.as_ref(), p))
            .collect();
        wall_ms.push(Some(median(outs.iter().map(|o| o.stats.wall_ms).collect())));
        checks.push(Some(
            outs.iter()
                .map(|o| o.stats.collision_checks as f64)
                .sum::<f64>()
                / outs.len() as f64,
        ));
    }
    let p = &problems[0];
    let table = SafeIntervals::compute(p.roadmap(), p.fork().checker(), p.start_time()).unwrap();
    let (n, t) = (p.roadmap().len(), p.horizon());
    let bytes = table.len() * std::mem::size_of::<dynaplan::sipp::Interval>()
        + (n + 1) * std::mem::size_of::<usize>();
    Measured {
        size: s.size,
        wall_ms,
        checks,
        table_bytes: bytes as f64 / (n * t) as f64,
    }
}

fn main() {
    let quick = std::env::var("COST_CURVES").is_ok_and(|v| v == "quick");
    let count = if quick { 2 } else { 3 };
    let library = Arc::new(ArmLibrary::new());
    let at = |env, samples, horizon, obstacles, size| Setting {
        env,
        samples,
        horizon,
        obstacles,
        size,
    };
    let vertices: &[usize] = if quick {
        &[300, 1000]
    } else {
        &[1000, 3000, 10_000, 30_000, 100_000]
    };
    let horizons: &[usize] = if quick {
        &[40, 80]
    } else {
        &[40, 100, 200, 400]
    };
    let obstacles: &[usize] = if quick { &[1, 2] } else { &[1, 2, 4, 8] };
    let dofs: &[(&str, f64)] = if quick {
        &[("2arms", 2.0), ("kuka4-capsules", 4.0)]
    } else {
        &[
            ("2arms", 2.0),
            ("kuka4-capsules", 4.0),
            ("kuka5-capsules", 5.0),
            ("kuka7-capsules", 7.0),
        ]
    };
    let axes: Vec<(&str, &str, Vec<Setting>)> = vec![
        (
            "roadmap size (2arms, T = 40)",
            "roadmap vertices",
            vertices
                .iter()
                .map(|&n| at("2arms", n, None, None, (n + 2) as f64))
                .collect(),
        ),
        (
            "horizon (2arms, 1000 samples)",
            "horizon (steps)",
            horizons
                .iter()
                .map(|&h| at("2arms", 1000, Some(h), None, h as f64))
                .collect(),
        ),
        (
            "moving obstacle arms (2arms, 1000 samples)",
            "obstacle arms",
            obstacles
                .iter()
                .map(|&k| at("2arms", 1000, None, Some(k), k as f64))
                .collect(),
        ),
        (
            "degrees of freedom (2arms, kuka4/5/7 with capsules)",
            "degrees of freedom",
            dofs.iter()
                .map(|&(env, d)| at(env, 1000, None, None, d))
                .collect(),
        ),
    ];
    let mut md = String::new();
    let mut panels = Vec::new();
    for (title, x_label, settings) in &axes {
        eprintln!("cost curves: {title}");
        let measured: Vec<Measured> = settings
            .iter()
            .map(|s| {
                let m = measure(s, count, &library);
                eprintln!("  {} {}: {:?} ms", s.env, s.size, m.wall_ms);
                m
            })
            .collect();
        let _ = writeln!(md, "**{title}**\n");
        let _ = writeln!(
            md,
            "| {x_label} | SIPP ms | lazy SIPP ms | hybrid ms | SIPP checks | SIPP table bytes / vertex-step |"
        );
        let _ = writeln!(md, "|---|---|---|---|---|---|");
        let cell = |v: Option<f64>| v.map_or("–".to_string(), |v| format!("{v:.2}"));
        for m in &measured {
            let _ = writeln!(
                md,
                "| {} | {} | {} | {} | {} | {:.2} |",
                m.size,
                cell(m.wall_ms[0]),
                cell(m.wall_ms[1]),
                cell(m.wall_ms[2]),
                m.checks[0].map_or("–".into(), |c| format!("{c:.0}")),
                m.table_bytes
            );
        }
        let series: Vec<(String, Vec<(f64, f64)>)> = PLANNERS
            .iter()
            .enumerate()
            .map(|(i, name)| {
                let points = measured
                    .iter()
                    .filter_map(|m| m.wall_ms[i].map(|w| (m.size, w)))
                    .collect();
                (name.to_string(), points)
            })
            .collect();
        let exponents: Vec<String> = series
            .iter()
            .map(|(name, pts)| {
                fitted_exponent(pts).map_or(format!("{name} –"), |b| format!("{name} {b:.2}"))
            })
            .collect();
        let _ = writeln!(md, "\nfitted exponents: {}\n", exponents.join(", "));
        panels.push(CurvePanel {
            title: title.to_string(),
            x_label: x_label.to_string(),
            y_label: "median wall ms (one thread)".into(),
            series,
        });
    }
    let dir = std::path::Path::new("target/cost-curves");
    std::fs::create_dir_all(dir).unwrap();
    let svg = plot_curves(&panels, "dynaplan: planning time as the work grows").unwrap();
    std::fs::write(dir.join("cost-curves.svg"), svg).unwrap();
    std::fs::write(dir.join("cost-curves.md"), &md).unwrap();
    print!("{md}");
    eprintln!("wrote {}/cost-curves.{{md,svg}}", dir.display());
}
