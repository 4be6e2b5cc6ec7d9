//! # dynaplan-viz
//!
//! Pictures of plans like the paper's figures: snapshots of the ego arm along its plan at evenly
//! spaced times, the obstacle arms where their trajectories have them at those times, the static
//! cuboids, and the path the ego's end effector has travelled so far.
//!
//! * [`timeline`]: where everything is at a step — the ego interpolated along the plan's
//!   motions exactly as the world checks them, the obstacles on their trajectories.
//! * [`projection`]: how 3-D points become 2-D views — planar arms in their own plane, other
//!   scenes from the front and from above.
//! * [`svg`]: the drawing; [`html`]: the same scene as a self-contained animated page.
//! * [`plot`]: the paper's overall-performance figure from evaluation reports.
//! * [`curves`]: cost curves, a cost against the size of the work on log–log axes, with the
//!   fitted growth exponent of each line.
//!
//! ## Example
//!
//! SIPP's plan of a 2Arms problem as an SVG of six snapshots:
//!
//! ```
//! use std::sync::Arc;
//! use dynaplan_core::run_planner;
//! use dynaplan_scenario::{GeneratorConfig, ProblemGenerator, ArmLibrary, Environment};
//! use dynaplan_viz::{RenderOptions, render_svg};
//!
//! let library = Arc::new(ArmLibrary::new());
//! let env = Environment::load("2arms", &library)?;
//! let config = GeneratorConfig { samples: 200, ..Default::default() };
//! let generator = ProblemGenerator::new(env, config, library)?;
//! let (_, instance) = generator.generate_one(3, &dynaplan_eval::acceptance(false))?;
//! let outcome = run_planner(&dynaplan_sipp::Sipp, &instance.problem);
//! let plan = outcome.result.as_ref().expect("accepted problems are SIPP-solvable");
//! let options = RenderOptions { snapshots: 6, ..RenderOptions::default() };
//! let svg = render_svg(&instance.world, instance.problem.roadmap(), plan, &options)?;
//! assert!(svg.starts_with("<svg") && svg.matches("<g").count() >= 6);
//! # Ok::<(), Box<dyn std::error::Error>>(())
//! ```

pub mod curves;
pub mod html;
pub mod outline;
pub mod plot;
pub mod projection;
pub mod svg;
pub mod timeline;

pub use curves::{CurvePanel, fitted_exponent, plot_curves};
pub use html::render_html;
pub use plot::{PlotError, plot_reports};
pub use projection::View;
pub use svg::{RenderError, RenderOptions, render_svg};
pub use timeline::{Snapshot, Timeline};
