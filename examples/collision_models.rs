//! How often the shipped iiwa collision models agree with the convex hulls of pybullet's
//! kuka_iiwa meshes (what the GNN-TE authors' code collides), on arm–arm placements drawn as the
//! `kuka7` preset draws them.
//!
//! ```sh
//! cargo run --release --example collision_models [PLACEMENTS] [SEED]
//! ```
//!
//! `benches/pybullet_check.py` compares the same models with pybullet itself.

use dynaplan::eval::agreement::model_agreement;
use dynaplan::robot::{UrdfOptions, load_arm};
use dynaplan::scenario::{ArmLibrary, Environment, fixtures::fixture};

/// The loader options of the iiwa presets: revolute joints over [−2π, 2π] (pybullet does not
/// enforce the URDF's limits, and the presets' configurations leave them).
fn as_in_the_presets() -> UrdfOptions {
    UrdfOptions {
        ignore_limits: true,
        ..UrdfOptions::default()
    }
}

fn main() -> Result<(), Box<dyn std::error::Error>> {
    let mut args = std::env::args().skip(1);
    let placements: usize = args
        .next()
        .map(|s| s.parse())
        .transpose()?
        .unwrap_or(20_000);
    let seed: u64 = args.next().map(|s| s.parse()).transpose()?.unwrap_or(1);
    let env = Environment::load("kuka7", &ArmLibrary::new())?;
    let hulls = load_arm(fixture("robots/kuka_iiwa/model.urdf"), &as_in_the_presets())?;
    println!("{placements} placements of two iiwa arms as kuka7 draws them (seed {seed}),");
    println!("each model against the convex hulls of pybullet's meshes:");
    for (name, path) in [
        (
            "fitted capsules (the -capsules variants)",
            "robots/kuka_iiwa/model_capsules.urdf",
        ),
        (
            "earlier capsules",
            "robots/iiwa_description/urdf/iiwa7.urdf",
        ),
    ] {
        let model = load_arm(fixture(path), &as_in_the_presets())?;
        let a = model_agreement(&env, &model, &hulls, placements, seed)?;
        println!(
            "  {name:<38} agreement {:6.2}%  ({} colliding in both, {} only in this model, {} only in the hulls)",
            100.0 * a.rate(),
            a.both_collide,
            a.only_a,
            a.only_b
        );
    }
    Ok(())
}
