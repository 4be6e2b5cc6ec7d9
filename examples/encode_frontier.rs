//! The Stage 1 encode of a trained model on every problem of a set, timed on the fused CPU
//! engine (one thread): what a choice of model, message-passing loops and focus costs
//! (`benches/encode_frontier.sh` puts it beside the success it keeps).
//!
//! `cargo run --release --features gnn --example encode_frontier -- SET.dps MODEL.json [LOOPS]
//! [STRETCH]` prints one JSON line: mean and median encode milliseconds, the mean vertices and
//! edges encoded, and the roadmap's.
//!
//! A network that encodes on demand (no node messages, late edge attention, no focus) is timed
//! as its planner runs it: the problem-wide part, then the vertices a plan reads (each ranked
//! vertex and the targets of its edges, found by planning the problem first, untimed) — GNN-TE's
//! plan (greedy, the paper's one wait in a row), or with `RULES=hybrid` the hybrid's learned
//! stage (depth-first over the top 5, 40 waits, 200 edge attempts). `WHOLE=1` times the
//! encode of the whole roadmap instead.

use std::path::PathBuf;
use std::sync::Arc;
use std::time::Instant;

use dynaplan::gnn::{
    ComputeBackend, Focus, FusedGnnTe, GnnTePlanner, GraphInput, HYBRID_MAX_WAITS, load_checkpoint,
};
use dynaplan::scenario::{ArmLibrary, ProblemSet};

fn main() -> Result<(), Box<dyn std::error::Error>> {
    let args: Vec<String> = std::env::args().skip(1).collect();
    let usage = "usage: encode_frontier SET.dps MODEL.json [LOOPS] [STRETCH]";
    let (Some(set), Some(model)) = (args.first(), args.get(1)) else {
        return Err(usage.into());
    };
    let set = ProblemSet::read(&PathBuf::from(set))?;
    let library = Arc::new(ArmLibrary::new());
    let instances = dynaplan::eval::load_instances(&set, &library)?;
    let (model, manifest) = load_checkpoint(
        &PathBuf::from(model),
        Some(&set.header.env),
        &ComputeBackend::Flex.device(),
    )?;
    let loops = match args.get(2) {
        Some(l) => l.parse().map_err(|_| format!("loops `{l}`: {usage}"))?,
        None => manifest.config.loops,
    };
    let focus = match args.get(3) {
        Some(s) => Some(Focus::new(
            s.parse().map_err(|_| format!("stretch `{s}`: {usage}"))?,
        )?),
        None => None,
    };
    let fused = FusedGnnTe::new(&model, &manifest.config);
    let whole = std::env::var("WHOLE").is_ok_and(|v| v == "1");
    let on_demand = !whole && focus.is_none() && fused.encodes_per_vertex(loops);
    let mut config = manifest.config.clone();
    config.loops = loops;
    let mut planner = GnnTePlanner::fused(&model, config);
    if std::env::var("RULES").is_ok_and(|r| r == "hybrid") {
        planner = planner.with_depth_first(5);
        planner.rollout.max_waits = HYBRID_MAX_WAITS;
        planner.rollout.until = dynaplan::core::Termination::after_attempts(200);
    }
    let (mut times, mut vertices, mut edges, mut all_edges) = (Vec::new(), 0, 0, 0);
    for instance in &instances {
        let p = &instance.problem;
        all_edges += p.roadmap().edge_count();
        if on_demand {
            // the vertices a plan reads: each ranked vertex and its edges' targets
            let (_, trace) = planner.trace(p);
            let read: Vec<u32> = trace
                .iter()
                .flat_map(|w| {
                    let targets = p.roadmap().neighbors(w.vertex).iter().map(|e| e.to);
                    std::iter::once(w.vertex).chain(targets)
                })
                .collect();
            let start = Instant::now();
            let mut enc = fused.encode_on_demand(p)?;
            fused.encode_vertices(&mut enc, &read);
            std::hint::black_box(&enc);
            times.push(start.elapsed().as_secs_f64() * 1e3);
            vertices += enc.vertices_encoded();
            continue;
        }
        // the input is built inside the timed span, as the planner builds it (the focus's
        // distances are part of its cost; edge features only where the encode reads them)
        let start = Instant::now();
        let keep = focus.map(|f| f.keep(p));
        let input = GraphInput::for_encode(p, keep.as_deref(), fused.reads_edge_features(loops))?;
        let enc = fused.encode(&input, loops);
        std::hint::black_box(&enc);
        times.push(start.elapsed().as_secs_f64() * 1e3);
        vertices += input.vertices;
        edges += input.edges;
    }
    let n = times.len().max(1) as f64;
    let mean = times.iter().sum::<f64>() / n;
    times.sort_by(f64::total_cmp);
    let median = times.get(times.len() / 2).copied().unwrap_or(f64::NAN);
    println!(
        "{{\"problems\": {}, \"loops\": {loops}, \"stretch\": {}, \"width\": {}, \
         \"attention_blocks\": {}, \"late_edge_attention\": {}, \"on_demand\": {on_demand}, \"encode_ms_mean\": {mean:.3}, \"encode_ms_median\": {median:.3}, \
         \"vertices_mean\": {:.1}, \"edges_mean\": {:.1}, \"roadmap_edges_mean\": {:.1}}}",
        times.len(),
        focus.map_or("null".to_string(), |f| f.stretch().to_string()),
        manifest.config.width,
        manifest.config.attention_blocks,
        manifest.config.ablation.late_edge_attention,
        vertices as f64 / n,
        edges as f64 / n,
        all_edges as f64 / n,
    );
    Ok(())
}
