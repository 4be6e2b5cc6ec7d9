//! The planning part of a scene file: where the ego starts and must go, and how its roadmap is
//! built (`dynaplan plan --scene` and `dynaplan render --scene` read it).
//!
//! ```toml
//! [plan]
//! start = [0.0, -0.6, 0.0, -2.2, 0.0, 1.6, 0.8]
//! goal = [1.8, 0.2, 0.0, -1.4, 0.0, 1.7, 0.8]
//! roadmap = { samples = 600, k = 20, seed = 1 }
//! deadline = 300          # optional: arrive by step 300
//! goal_test = "hold-until-rest"   # the default: the goal stays free until the obstacles rest
//! ```

use dynaplan_roadmap::{Connection, RoadmapBuildError, RoadmapBuilder};
use serde::{Deserialize, Serialize};

/// How a scene's roadmap is built (plain data for `dynaplan_roadmap::RoadmapBuilder`).
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct RoadmapSettings {
    /// Samples besides the start and the goal.
    #[serde(default = "default_samples")]
    pub samples: usize,
    /// Nearest neighbours per vertex (the default, 50, unless `radius` is given).
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub k: Option<usize>,
    /// Connect every pair closer than this instead of nearest neighbours.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub radius: Option<f64>,
    /// Keep only samples free of the static geometry and of self-collision.
    #[serde(default = "yes")]
    pub reject_static: bool,
    /// Seed of the samples.
    #[serde(default)]
    pub seed: u64,
}

fn default_samples() -> usize {
    1000
}

fn yes() -> bool {
    true
}

impl Default for RoadmapSettings {
    fn default() -> Self {
        RoadmapSettings {
            samples: default_samples(),
            k: None,
            radius: None,
            reject_static: true,
            seed: 0,
        }
    }
}

impl RoadmapSettings {
    /// The builder these settings describe (`k` or `radius`, not both; neither: the default
    /// connection).
    pub fn builder(&self) -> Result<RoadmapBuilder, RoadmapBuildError> {
        let connection = match (self.k, self.radius) {
            (Some(_), Some(_)) => {
                return Err(RoadmapBuildError::Connection(
                    "a scene's roadmap takes `k` or `radius`, not both".into(),
                ));
            }
            (_, Some(radius)) => Connection::RDisc { radius },
            (Some(k), None) => Connection::Knn { k },
            (None, None) => Connection::default(),
        };
        Ok(RoadmapBuilder {
            samples: self.samples,
            connection,
            reject_static: self.reject_static,
            seed: self.seed,
        })
    }
}

/// What to plan in a scene.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct ScenePlan {
    /// The ego's start configuration.
    pub start: Vec<f64>,
    /// The configuration it must reach.
    pub goal: Vec<f64>,
    /// The step it starts at.
    #[serde(default)]
    pub start_time: usize,
    /// How the roadmap is built.
    #[serde(default)]
    pub roadmap: RoadmapSettings,
    /// Seconds per step of the trajectory out (default: the shortest the velocity limits
    /// allow).
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub step_seconds: Option<f64>,
    /// When the goal counts as reached (default: the goal pose held free from the arrival until
    /// the obstacles rest; `"arrival"` is the paper's test).
    #[serde(default)]
    pub goal_test: dynaplan_robot::GoalTest,
    /// The latest step the robot may arrive at the goal (default: none).
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub deadline: Option<usize>,
}
