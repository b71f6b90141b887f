//! Why an episode failed, as a type: what the executor returns with `?` from each phase.

use std::fmt;

/// A phase of one retrieval (approach, grasp, carry out, release, return home).
#[derive(Debug, Clone, Copy, PartialEq, Eq, PartialOrd, Ord, Hash)]
pub enum Phase {
    /// Moving from `home` to contact with the object.
    Approach,
    /// Dwelling in contact before attaching the object.
    Grasp,
    /// Carrying the object out and on to the bin.
    CarryOut,
    /// Dwelling at the bin before dropping the object.
    Release,
    /// Going from the bin back to `home`.
    ReturnHome,
}

/// Why an episode ended without the target in the bin.
#[derive(Debug, Clone, PartialEq)]
pub enum Failure {
    /// The time limit ran out in `phase` (while handling object `id`, except returning
    /// home).
    TimeLimit {
        /// The limit, s.
        limit: f64,
        /// Where it ran out.
        phase: Phase,
        /// The object being handled (`None` returning home).
        id: Option<String>,
    },
    /// The object's turn came but it is no longer on the table (pushed off earlier).
    NotOnTable {
        /// The object.
        id: String,
    },
    /// The object fell off the table during `phase` (the approach or the grasp).
    FellOff {
        /// The object.
        id: String,
        /// When.
        phase: Phase,
    },
    /// After the approach and its corrections the gripper is still `gap` short of the
    /// object (it pushed the object ahead of it).
    ShortOf {
        /// The object.
        id: String,
        /// Remaining distance between the gripper's and the object's discs, m.
        gap: f64,
    },
    /// The gripper made no progress for jam time (2 s) in `phase`: what it
    /// pushes (`against`) is jammed, and it does not squeeze it.
    Jammed {
        /// The object being handled (`None` returning home).
        id: Option<String>,
        /// When.
        phase: Phase,
        /// The object that stopped it.
        against: String,
    },
    /// The move in `phase` has no wall-free way: the gripper (holding `held`, if any) would
    /// have to enter a wall, which the executor never commands.
    IntoWall {
        /// The object being handled (`None` returning home).
        id: Option<String>,
        /// When.
        phase: Phase,
        /// The wall.
        side: declutter_geom::Side,
    },
    /// An episode driven object by object ([`crate::Retrieval`]) was ended by its driver
    /// with the target still on the table, after `relocated` relocations.
    Unfinished {
        /// Obstacles relocated by then.
        relocated: usize,
    },
}

/// A [`Failure`]'s kind without its details: what rows and summaries count by. Serialized
/// (and named) `time_limit`, `not_on_table`, `fell_off`, `short_of`, `jammed`, `into_wall`, `unfinished`.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Hash, serde::Serialize, serde::Deserialize)]
#[serde(rename_all = "snake_case")]
pub enum FailureKind {
    /// [`Failure::TimeLimit`].
    TimeLimit,
    /// [`Failure::NotOnTable`].
    NotOnTable,
    /// [`Failure::FellOff`].
    FellOff,
    /// [`Failure::ShortOf`].
    ShortOf,
    /// [`Failure::Jammed`].
    Jammed,
    /// [`Failure::IntoWall`].
    IntoWall,
    /// [`Failure::Unfinished`].
    Unfinished,
}

impl FailureKind {
    /// The machine-readable name (as serialized).
    pub fn name(self) -> &'static str {
        match self {
            FailureKind::TimeLimit => "time_limit",
            FailureKind::NotOnTable => "not_on_table",
            FailureKind::FellOff => "fell_off",
            FailureKind::ShortOf => "short_of",
            FailureKind::Jammed => "jammed",
            FailureKind::IntoWall => "into_wall",
            FailureKind::Unfinished => "unfinished",
        }
    }
}

impl fmt::Display for FailureKind {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        f.pad(self.name())
    }
}

impl Failure {
    /// The kind of failure.
    pub fn kind(&self) -> FailureKind {
        match self {
            Failure::TimeLimit { .. } => FailureKind::TimeLimit,
            Failure::NotOnTable { .. } => FailureKind::NotOnTable,
            Failure::FellOff { .. } => FailureKind::FellOff,
            Failure::ShortOf { .. } => FailureKind::ShortOf,
            Failure::Jammed { .. } => FailureKind::Jammed,
            Failure::IntoWall { .. } => FailureKind::IntoWall,
            Failure::Unfinished { .. } => FailureKind::Unfinished,
        }
    }
}

impl fmt::Display for Failure {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        match self {
            Failure::TimeLimit { limit, phase, id } => {
                write!(f, "time limit of {limit} s reached ")?;
                let id = id.as_deref().unwrap_or("");
                match phase {
                    Phase::Approach => write!(f, "while approaching '{id}'"),
                    Phase::Grasp => write!(f, "while grasping '{id}'"),
                    // The release dwell is reported as part of carrying the object.
                    Phase::CarryOut | Phase::Release => write!(f, "while carrying '{id}'"),
                    Phase::ReturnHome => write!(f, "returning home"),
                }?;
                write!(f, " (raise `time_limit` with --config)")
            }
            Failure::NotOnTable { id } => write!(f, "object '{id}' is no longer on the table"),
            Failure::FellOff { id, phase } => {
                let during = match phase {
                    Phase::Grasp => "grasp",
                    _ => "approach",
                };
                write!(f, "object '{id}' fell off the table during the {during}")
            }
            Failure::ShortOf { id, gap } => {
                write!(f, "gripper cannot reach '{id}' (stopped {gap:.3} m short)")
            }
            Failure::Jammed { id, phase, against } => {
                let what = phase_verb(*phase);
                match id {
                    Some(id) => write!(f, "jammed {what} '{id}' (pressing '{against}')"),
                    None => write!(f, "jammed {what} (pressing '{against}')"),
                }
            }
            Failure::IntoWall { id, phase, side } => {
                let what = phase_verb(*phase);
                match id {
                    Some(id) => write!(f, "no wall-free way {what} '{id}' (the {side} wall)"),
                    None => write!(f, "no wall-free way {what} (the {side} wall)"),
                }
            }
            Failure::Unfinished { relocated } => write!(
                f,
                "ended with the target still on the table after {relocated} relocations"
            ),
        }
    }
}

/// How a phase reads in a failure's text.
fn phase_verb(phase: Phase) -> &'static str {
    match phase {
        Phase::Approach | Phase::Grasp => "approaching",
        Phase::CarryOut | Phase::Release => "carrying",
        Phase::ReturnHome => "returning home",
    }
}

impl serde::Serialize for Failure {
    /// As its one-line text (the form `run --json` has always printed).
    fn serialize<S: serde::Serializer>(&self, s: S) -> Result<S::Ok, S::Error> {
        s.collect_str(self)
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn texts_are_the_documented_ones() {
        let id = || "o1".to_string();
        let cases = [
            (
                Failure::TimeLimit {
                    limit: 900.0,
                    phase: Phase::Approach,
                    id: Some(id()),
                },
                "time limit of 900 s reached while approaching 'o1' (raise `time_limit` with --config)",
            ),
            (
                Failure::TimeLimit {
                    limit: 900.0,
                    phase: Phase::Release,
                    id: Some(id()),
                },
                "time limit of 900 s reached while carrying 'o1' (raise `time_limit` with --config)",
            ),
            (
                Failure::TimeLimit {
                    limit: 12.5,
                    phase: Phase::ReturnHome,
                    id: None,
                },
                "time limit of 12.5 s reached returning home (raise `time_limit` with --config)",
            ),
            (
                Failure::NotOnTable { id: id() },
                "object 'o1' is no longer on the table",
            ),
            (
                Failure::FellOff {
                    id: id(),
                    phase: Phase::Grasp,
                },
                "object 'o1' fell off the table during the grasp",
            ),
            (
                Failure::ShortOf {
                    id: id(),
                    gap: 0.0174,
                },
                "gripper cannot reach 'o1' (stopped 0.017 m short)",
            ),
            (
                Failure::IntoWall {
                    id: Some(id()),
                    phase: Phase::CarryOut,
                    side: declutter_geom::Side::Left,
                },
                "no wall-free way carrying 'o1' (the left wall)",
            ),
        ];
        for (f, text) in cases {
            assert_eq!(f.to_string(), text);
        }
    }
}
