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

pub mod html;
pub mod plot;
pub mod projection;
pub mod svg;
pub mod timeline;

pub use html::render_html;
pub use plot::{PlotError, plot_reports};
pub use projection::View;
pub use svg::{RenderError, RenderOptions, render_svg};
pub use timeline::{Snapshot, Timeline};
