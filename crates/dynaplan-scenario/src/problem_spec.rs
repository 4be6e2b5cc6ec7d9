//! A problem as plain data: the world, the roadmap, start, goal and start time, with the seed
//! it was drawn from. This is what problem sets store and what `dynaplan export --json` writes.

use std::sync::Arc;

use crate::fixtures::{from_portable, to_portable};
use crate::scene::{ArmLibrary, WorldSpec};
use dynaplan_core::{Problem, Roadmap};
use dynaplan_robot::{GoalTest, World};
use serde::{Deserialize, Serialize};

use crate::error::{ProblemSetError, Result};
use dynaplan_roadmap::connect::{Connection, connect};
use dynaplan_roadmap::growth::UniformGrowth;
use dynaplan_roadmap::sampling::JointBox;

/// A roadmap as plain data: vertices, and either explicit edges or the rule that rebuilds them.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct RoadmapSpec {
    /// One configuration per vertex.
    pub vertices: Vec<Vec<f64>>,
    /// The rule the edges were made by (used when `edges` is absent).
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub connection: Option<Connection>,
    /// Adjacency lists: `edges[i]` are the targets of vertex `i` (self-loop included).
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub edges: Option<Vec<Vec<u32>>>,
    /// The box the samples were drawn in (per joint `[lower, upper]`), where a grown roadmap
    /// draws more (default: the ego's joint limits).
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub sample_box: Option<Vec<[f64; 2]>>,
}

impl RoadmapSpec {
    /// The vertices flattened, after checking they all have dimension `dof`.
    pub fn flat_vertices(&self, dof: usize) -> Result<Vec<f64>> {
        let mut flat = Vec::with_capacity(self.vertices.len() * dof);
        for (i, v) in self.vertices.iter().enumerate() {
            if v.len() != dof {
                return Err(dynaplan_core::ProblemError::BadVertex {
                    vertex: i as u32,
                    message: format!("has {} values, the ego has {dof} joints", v.len()),
                }
                .into());
            }
            flat.extend_from_slice(v);
        }
        Ok(flat)
    }

    /// Builds the roadmap (rebuilding edges from the connection rule if none are stored).
    pub fn build(&self, dof: usize, speed: f64) -> Result<Roadmap> {
        if self.vertices.len() > dynaplan_robot::limits::MAX_VERTICES {
            return Err(dynaplan_core::RoadmapError::TooLarge(self.vertices.len()).into());
        }
        if let Some(c) = &self.connection {
            c.validate().map_err(|message| ProblemSetError::Format {
                path: "roadmap".into(),
                message,
            })?;
        }
        let flat = self.flat_vertices(dof)?;
        let adjacency = match (&self.edges, self.connection) {
            (Some(e), _) => e.clone(),
            (None, Some(c)) => connect(dof, &flat, c),
            (None, None) => return Err(ProblemSetError::NoEdges),
        };
        if adjacency.len() != self.vertices.len() {
            return Err(ProblemSetError::Format {
                path: "roadmap".into(),
                message: format!(
                    "{} adjacency lists for {} vertices",
                    adjacency.len(),
                    self.vertices.len()
                ),
            });
        }
        Ok(Roadmap::new(dof, flat, &adjacency, speed)?)
    }

    /// A spec of `roadmap` with its edges written out.
    pub fn of_roadmap(roadmap: &Roadmap, connection: Option<Connection>) -> RoadmapSpec {
        RoadmapSpec {
            vertices: (0..roadmap.len() as u32)
                .map(|v| roadmap.vertex(v).to_vec())
                .collect(),
            connection,
            edges: Some(roadmap.adjacency()),
            sample_box: None,
        }
    }

    /// The box new samples are drawn in: [`RoadmapSpec::sample_box`], else `limits`.
    pub fn growth_box(&self, limits: JointBox) -> Result<JointBox> {
        let Some(b) = &self.sample_box else {
            return Ok(limits);
        };
        if b.len() != limits.dof()
            || b.iter()
                .any(|[lo, hi]| !(lo.is_finite() && hi.is_finite() && lo <= hi))
        {
            return Err(ProblemSetError::Format {
                path: "roadmap".into(),
                message: format!(
                    "sample_box needs {} finite [lower, upper] pairs",
                    limits.dof()
                ),
            });
        }
        Ok(JointBox::new(
            b.iter().map(|r| r[0]).collect(),
            b.iter().map(|r| r[1]).collect(),
        ))
    }
}

/// One planning problem as plain data.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct ProblemSpec {
    /// Environment the problem was drawn for (a preset name, or any label).
    pub env: String,
    /// The seed of the problem: with the environment and the generator settings it regenerates
    /// the problem.
    pub seed: u64,
    /// How many draws from this seed were rejected before this one.
    #[serde(default)]
    pub attempt: u32,
    /// The world: ego, obstacle arms with trajectories, cuboids, horizon, speed.
    pub world: WorldSpec,
    /// The roadmap.
    pub roadmap: RoadmapSpec,
    /// Start vertex.
    pub start: u32,
    /// Goal vertex.
    pub goal: u32,
    /// Step at which the ego is at the start.
    #[serde(default)]
    pub start_time: usize,
    /// SIPP's optimal arrival time, when known.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub sipp_arrival: Option<usize>,
    /// When the goal counts as reached (default: held until the obstacles rest; the paper's
    /// presets draw their problems under the arrival test).
    #[serde(default)]
    pub goal_test: GoalTest,
}

/// A problem made concrete: the world, the roadmap, and the problem over them.
#[derive(Debug, Clone)]
pub struct Instance {
    /// The world (counted).
    pub world: Arc<World>,
    /// The problem (its checker and its obstacle observations are the world).
    pub problem: Problem,
}

impl ProblemSpec {
    /// Rewrites paths under the fixtures directory as `@fixtures/…`, so the spec loads on any
    /// machine with the fixtures.
    pub fn make_portable(&mut self) {
        self.world.map_paths(&|p| to_portable(p));
    }

    /// Resolves `@fixtures/…` paths against this machine's fixtures directory.
    pub fn resolve_paths(&mut self) {
        self.world.map_paths(&|p| from_portable(p));
    }

    /// Builds the world and the roadmap, loading arms through `library`.
    pub fn instantiate(&self, library: &ArmLibrary) -> Result<Instance> {
        let mut spec = self.world.clone();
        spec.map_paths(&|p| from_portable(p));
        let world = Arc::new(spec.build(library)?);
        let roadmap = Arc::new(self.roadmap.build(world.dof(), world.speed())?);
        let growth = UniformGrowth {
            samples: self
                .roadmap
                .growth_box(JointBox::of_chain(world.ego().chain()))?,
            connection: self.roadmap.connection.unwrap_or_default(),
        };
        let problem = Problem::in_world(
            roadmap,
            world.clone(),
            self.start,
            self.goal,
            self.start_time,
        )?
        .with_growth(Arc::new(growth))
        .with_goal_test(self.goal_test);
        problem.validate_vertices()?;
        Ok(Instance { world, problem })
    }

    /// The spec with the roadmap's edges written out (for export to other tools).
    pub fn with_explicit_edges(&self, library: &ArmLibrary) -> Result<ProblemSpec> {
        let instance = self.instantiate(library)?;
        let mut out = self.clone();
        out.roadmap = RoadmapSpec::of_roadmap(instance.problem.roadmap(), self.roadmap.connection);
        Ok(out)
    }
}
