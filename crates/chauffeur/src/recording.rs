//! What a run leaves: its rows and what is read off them (the phases, the first straight and
//! turn), and the figures a study keeps instead of rows ([`RunStats`]).

use crate::frame::Turn;
use crate::game::solver::ValueFunction;
use crate::robot::SlipRobot;
use crate::scenario::Scenario;
use crate::sim::{Recorder, RunSummary, Sample, Segment, SlipRecord, UnicycleRecord};
use crate::trajectory::{RowRecorder, TrajectoryRow};
use std::sync::Arc;

/// A run with its rows and what is read off them: the input of every writer and figure.
#[derive(Debug, Clone)]
pub struct RecordedRun {
    /// The scenario.
    pub scenario: Scenario,
    /// The rows, one per control sample.
    pub samples: Vec<TrajectoryRow>,
    /// The summary.
    pub summary: RunSummary,
    /// Figures read off the rows (phases, first straight and turn).
    pub details: RunDetails,
    /// The solved game the run used, if any.
    pub value: Option<Arc<ValueFunction>>,
}

/// Figures of a run beyond the summary's core fields.
#[derive(Debug, Clone, Default, PartialEq, serde::Serialize)]
pub struct RunDetails {
    /// `T` of the classical game at the start, s (runs that use the game).
    #[serde(skip_serializing_if = "Option::is_none")]
    pub game_value_at_start: Option<f64>,
    /// Contiguous segments of the nominal pursuit.
    #[serde(skip_serializing_if = "Vec::is_empty")]
    pub phases: Vec<Phase>,
    /// Duration of the first straight run, s.
    #[serde(skip_serializing_if = "Option::is_none")]
    pub straight_run_time: Option<f64>,
    /// Duration of the first turn, s.
    #[serde(skip_serializing_if = "Option::is_none")]
    pub turn_time: Option<f64>,
    /// Direction of the first turn.
    #[serde(skip_serializing_if = "Option::is_none")]
    pub turn_direction: Option<Turn>,
}

/// A contiguous segment of a run.
#[derive(Debug, Clone, PartialEq, serde::Serialize)]
pub struct Phase {
    /// Straight or curve (`"straight"`, `"curve"` in files).
    pub segment: Segment,
    /// Start, s.
    pub start: f64,
    /// End, s.
    pub end: f64,
}

/// The contiguous segments of a run's rows that end at `end`.
pub fn phases(samples: &[TrajectoryRow], end: f64) -> Vec<Phase> {
    let mut out: Vec<Phase> = Vec::new();
    for s in samples {
        let Some(seg) = s.segment else { continue };
        if out.last().is_none_or(|p| p.segment != seg) {
            if let Some(p) = out.last_mut() {
                p.end = s.t;
            }
            out.push(Phase { segment: seg, start: s.t, end });
        }
    }
    out
}

/// The first curve segment's time window of a run, s.
pub fn curve_window(samples: &[TrajectoryRow]) -> Option<(f64, f64)> {
    let a = samples.iter().position(|s| s.segment == Some(crate::sim::Segment::Curve))?;
    let b = samples[a..].iter().position(|s| s.segment != Some(crate::sim::Segment::Curve)).map(|k| a + k);
    Some((samples[a].t, b.map(|k| samples[k].t).unwrap_or(samples[samples.len() - 1].t)))
}

impl RunDetails {
    /// The details of a run's rows.
    pub fn of(samples: &[TrajectoryRow], summary: &RunSummary, game_value_at_start: Option<f64>) -> Self {
        let end = summary.capture_time.unwrap_or(summary.end_time);
        let mut details = RunDetails { game_value_at_start, phases: phases(samples, end), ..Default::default() };
        if let Some(i) = details.phases.iter().position(|p| p.segment == Segment::Curve) {
            let p = &details.phases[i];
            details.turn_time = Some(p.end - p.start);
            let yaw = samples.iter().find(|s| s.t >= p.start).map(|s| s.curvature.unwrap_or(s.phidot));
            details.turn_direction = yaw.map(|k| if k > 0.0 { Turn::Left } else { Turn::Right });
            if i == 1 {
                details.straight_run_time = Some(details.phases[0].end - details.phases[0].start);
            }
        }
        details
    }
}

/// A recorder that keeps only the figures a sweep reports: the peak lateral traction over the
/// traction peak, and the time the torques spend at their bound.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct RunStats {
    lateral_peak: f64,
    torque_limit: f64,
    period: f64,
    /// Largest `|F3|` over the plant's lateral peak `μ·(Fz,1 + Fz,2)` (0 for a kinematic run).
    pub peak_traction_ratio: f64,
    /// Time with a torque at its bound, s.
    pub saturation_time: f64,
    /// Least forward speed of the axle centre, m/s (`∞` for a run without rows).
    pub least_speed: f64,
}

impl RunStats {
    /// Stats for a scenario's plant.
    pub fn for_scenario(s: &Scenario) -> Self {
        let model = SlipRobot::new(s.robot, s.surface);
        Self {
            lateral_peak: model.lateral_peak(),
            torque_limit: s.pursuer.torque_limit,
            period: s.numerics.control_period,
            peak_traction_ratio: 0.0,
            saturation_time: 0.0,
            least_speed: f64::INFINITY,
        }
    }
}

impl RunStats {
    /// One sample's lateral force, axle speed and torques (each `None` where the body has none).
    #[inline]
    fn add(&mut self, f3: Option<f64>, v: Option<f64>, torques: Option<(f64, f64)>) {
        if let Some(f3) = f3 {
            self.peak_traction_ratio = self.peak_traction_ratio.max(f3.abs() / self.lateral_peak);
        }
        if let Some(v) = v {
            self.least_speed = self.least_speed.min(v);
        }
        if let Some((a, b)) = torques
            && a.abs().max(b.abs()) >= self.torque_limit * (1.0 - 1e-9)
        {
            self.saturation_time += self.period;
        }
    }
}

impl RowRecorder for RunStats {
    fn record(&mut self, s: &TrajectoryRow) {
        self.add(s.f3, s.v, s.tau1.zip(s.tau2));
    }
}

// The same figures read straight off the engine's samples, without building a
// [`TrajectoryRow`] per sample (2–3 % of a sweep's run): what a sweep records by.
impl Recorder<SlipRecord> for RunStats {
    fn record(&mut self, s: &Sample<SlipRecord>) {
        let b = &s.body;
        self.add(Some(b.f3), Some(b.v), Some((b.tau1, b.tau2)));
    }
}

impl Recorder<UnicycleRecord> for RunStats {
    fn record(&mut self, s: &Sample<UnicycleRecord>) {
        self.add(None, Some(s.body.v), None);
    }
}
