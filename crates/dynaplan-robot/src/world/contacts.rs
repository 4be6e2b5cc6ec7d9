//! Where the ego touches: the link and the obstacle of every pair in collision at a step, for
//! errors and validator reports that say where (the fast queries only say whether).

use super::{ObstacleId, World};
use crate::error::Result;
use crate::geometry::narrow;

/// One pair in collision: an ego link and what it touches.
#[derive(Debug, Clone, PartialEq, Eq, serde::Serialize, serde::Deserialize)]
pub struct Contact {
    /// The ego's link.
    pub link: String,
    /// What it touches: an obstacle, or another ego link (self-collision).
    pub with: Touched,
}

/// What an ego link touches.
#[derive(Debug, Clone, PartialEq, Eq, serde::Serialize, serde::Deserialize)]
#[serde(rename_all = "snake_case")]
pub enum Touched {
    /// An obstacle; `name` says which in words (`cuboid 0`, ``shape 1 (`table`)``, ``obstacle
    /// arm 0 (`iiwa`) link `lbr_iiwa_link_5` ``).
    Obstacle {
        /// The obstacle.
        id: ObstacleId,
        /// It in words.
        name: String,
    },
    /// Another link of the ego.
    OwnLink(String),
}

impl std::fmt::Display for Contact {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        match &self.with {
            Touched::Obstacle { name, .. } => write!(f, "link `{}` touches {name}", self.link),
            Touched::OwnLink(other) => {
                write!(
                    f,
                    "link `{}` touches link `{other}` (self-collision)",
                    self.link
                )
            }
        }
    }
}

/// Contacts as one phrase: the first few, and how many more.
pub fn describe_contacts(contacts: &[Contact]) -> String {
    const SHOWN: usize = 3;
    let mut words: Vec<String> = contacts.iter().take(SHOWN).map(|c| c.to_string()).collect();
    if contacts.len() > SHOWN {
        words.push(format!("and {} more", contacts.len() - SHOWN));
    }
    if words.is_empty() {
        "no pair in contact".to_string()
    } else {
        words.join("; ")
    }
}

impl World {
    /// Every pair of the ego at `q` and what it touches at step `t` under the world's rules
    /// (clearances, allowed contacts, untested static pairs, the self-collision allow list),
    /// tested pair by pair. Empty exactly when [`World::is_free`] is true (up to the rounding of
    /// its fast paths). Not counted: it explains a check, it is not one.
    pub fn contacts(&self, q: &[f64], t: usize) -> Result<Vec<Contact>> {
        self.validate(q)?;
        let s = &*self.scene;
        let slice = &s.slices[t.min(s.slices.len() - 1)];
        let names = s.ego.chain().link_names();
        let ego = s.ego.placed_shapes(q, &s.ego_frame);
        let mut out: Vec<Contact> = Vec::new();
        let mut push = |link: usize, with: Touched| {
            let c = Contact {
                link: names[link].clone(),
                with,
            };
            if !out.contains(&c) {
                out.push(c);
            }
        };
        let r = &s.rules;
        for (la, a) in &ego {
            let within = |b, c: f32| {
                if c <= 0.0 {
                    narrow::intersects(a, b)
                } else {
                    narrow::within(a, b, c)
                }
            };
            if s.pair_tested(*la, None) {
                for (i, b) in s.statics.shapes.iter().enumerate() {
                    if let Some(c) = r.static_rule(*la, i)
                        && within(b, c)
                    {
                        let id = r.static_ids[i];
                        push(
                            *la,
                            Touched::Obstacle {
                                id,
                                name: self.obstacle_name(id),
                            },
                        );
                    }
                }
            }
            for (j, b) in slice.shapes.iter().enumerate() {
                let (k, l) = r.slice_owner[j];
                if s.pair_tested(*la, Some((k, l)))
                    && within(b, r.slice_clearance[j] + slice.spread_of(j))
                {
                    let id = r.mover_ids[k];
                    let name = match id {
                        ObstacleId::Arm(i) => format!(
                            "{} link `{}`",
                            self.obstacle_name(id),
                            s.obstacles[i].arm.chain().link_names()[l]
                        ),
                        _ => self.obstacle_name(id),
                    };
                    push(*la, Touched::Obstacle { id, name });
                }
            }
        }
        if let Some(check) = &s.self_check {
            for (a, b) in check.touching_links(&s.ego, q, &s.ego_frame) {
                push(a, Touched::OwnLink(names[b].clone()));
            }
        }
        Ok(out)
    }

    /// An obstacle in words: ``obstacle arm 0 (`iiwa`)``, `cuboid 1`, ``shape 2 (`table`)``.
    pub fn obstacle_name(&self, id: ObstacleId) -> String {
        let s = &*self.scene;
        match id {
            ObstacleId::Arm(i) => match s.obstacles.get(i) {
                Some(o) => format!("obstacle arm {i} (`{}`)", o.arm.name()),
                None => format!("obstacle arm {i}"),
            },
            ObstacleId::Cuboid(i) => format!("cuboid {i}"),
            ObstacleId::Shape(i) => match s.shapes.get(i) {
                Some(m) => format!("shape {i} (`{}`)", m.name),
                None => format!("shape {i}"),
            },
        }
    }
}
