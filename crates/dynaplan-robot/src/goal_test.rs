//! When a plan has reached its goal: the paper's arrival test, or the goal held until the
//! obstacles come to rest (the default). The planners' side of it is `dynaplan_core::goal`.

use serde::{Deserialize, Serialize};

/// When a plan has reached its goal (a problem's, or an environment preset's rule).
#[derive(Debug, Clone, Copy, PartialEq, Eq, Default, Hash, Serialize, Deserialize)]
#[serde(rename_all = "kebab-case")]
pub enum GoalTest {
    /// The paper's: arriving at the goal vertex collision-free is enough (what happens there
    /// after the arrival is not checked).
    Arrival,
    /// Ours, the default: the goal pose must also stay free from the arrival until the world's
    /// rest step (the robot stays there).
    #[default]
    HoldUntilRest,
}

impl GoalTest {
    /// The name used in files and on the command line (`arrival`, `hold-until-rest`).
    pub fn name(self) -> &'static str {
        match self {
            GoalTest::Arrival => "arrival",
            GoalTest::HoldUntilRest => "hold-until-rest",
        }
    }
}

impl std::str::FromStr for GoalTest {
    type Err = String;
    fn from_str(s: &str) -> Result<GoalTest, String> {
        match s {
            "arrival" => Ok(GoalTest::Arrival),
            "hold-until-rest" | "hold" => Ok(GoalTest::HoldUntilRest),
            _ => Err(format!(
                "unknown goal test `{s}` (known: arrival, hold-until-rest)"
            )),
        }
    }
}

impl std::fmt::Display for GoalTest {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        f.write_str(self.name())
    }
}
