//! How a run ended: the engine's result and the summary every front end reports.

use crate::frame::Point;
use serde::{Deserialize, Serialize};

/// How a run ended.
#[derive(Debug, Clone, Copy, PartialEq)]
pub enum Outcome {
    /// `|PE| ≤ l` at this time, s (located inside the substep).
    Captured(f64),
    /// The time limit was reached first.
    TimeLimit,
    /// The state became non-finite at this time (never expected; reported rather than hidden).
    Diverged(f64),
}

impl Outcome {
    /// How it ended, without the time.
    pub fn ending(&self) -> Ending {
        match self {
            Self::Captured(_) => Ending::Captured,
            Self::TimeLimit => Ending::TimeLimit,
            Self::Diverged(_) => Ending::Diverged,
        }
    }
}

/// How a run ended, without its time: what a run's summary, summary.json (`"outcome"`: `captured`,
/// `time_limit` or `diverged`) and the Python binding (`pursuit.Outcome`) report.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Hash, Serialize, Deserialize)]
#[serde(rename_all = "snake_case")]
pub enum Ending {
    /// `|PE| ≤ l` within the time limit.
    Captured,
    /// The time limit came first.
    TimeLimit,
    /// The state became non-finite (never expected; reported rather than hidden).
    Diverged,
}

impl Ending {
    /// Why the run did not capture, as a study's `failure` column writes it (`None` for a capture).
    pub fn failure(self) -> Option<&'static str> {
        match self {
            Self::Captured => None,
            Self::TimeLimit => Some("time limit"),
            Self::Diverged => Some("non-finite state"),
        }
    }
}

/// The result of a run.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct RunResult<S> {
    /// How it ended.
    pub outcome: Outcome,
    /// Time at which the run stopped, s.
    pub end_time: f64,
    /// Distance `|PE|` at the end, m (`l` at a capture).
    pub final_distance: f64,
    /// Smallest distance seen, m.
    pub min_distance: f64,
    /// Pursuer state at the end.
    pub final_state: S,
    /// Evader position at the end.
    pub final_evader: Point,
}

impl<S> RunResult<S> {
    /// Capture time, s, if captured.
    pub fn capture_time(&self) -> Option<f64> {
        match self.outcome {
            Outcome::Captured(t) => Some(t),
            _ => None,
        }
    }
}

/// What a run reports, beside its trajectory.
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
pub struct RunSummary {
    /// How it ended.
    pub outcome: Ending,
    /// Whether `|PE| ≤ l` happened within the time limit (`outcome` is [`Ending::Captured`]; kept
    /// as a field for the JSON and table readers).
    pub captured: bool,
    /// Capture time, s.
    pub capture_time: Option<f64>,
    /// Distance at the end, m.
    pub final_distance: f64,
    /// Smallest distance, m.
    pub min_distance: f64,
    /// Time the run stopped, s.
    pub end_time: f64,
}

impl<S> From<&RunResult<S>> for RunSummary {
    fn from(r: &RunResult<S>) -> Self {
        Self {
            outcome: r.outcome.ending(),
            captured: matches!(r.outcome, Outcome::Captured(_)),
            capture_time: r.capture_time(),
            final_distance: r.final_distance,
            min_distance: r.min_distance,
            end_time: r.end_time,
        }
    }
}
