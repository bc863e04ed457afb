//! Turning a validated [`Scenario`] into a run: builds the plant, the pursuer and the evader,
//! and drives the engine.

use crate::control::OpenLoop;
use crate::evader::{FixedHeading, Flee};
use crate::frame::Point;
use crate::robot::{RobotState, SlipRobot};
use crate::scenario::{EvaderPolicyKind, PursuerKind, Scenario, ScenarioError};
use crate::sim::{EvaderPolicy, Outcome, Recorder, RunResult, SimulationSettings, SlipPlant, simulate};

/// The engine settings of a scenario.
pub fn settings(s: &Scenario) -> SimulationSettings {
    SimulationSettings {
        control_period: s.numerics.control_period,
        plant_step: s.numerics.plant_step,
        capture_radius: s.game.capture_radius,
        time_limit: s.game.time_limit,
        evader_speed: s.evader.speed,
    }
}

/// The evader policy of a scenario.
pub fn evader_policy(s: &Scenario) -> Box<dyn EvaderPolicy> {
    match s.evader.policy {
        EvaderPolicyKind::Flee => Box::new(Flee),
        EvaderPolicyKind::Fixed => Box::new(FixedHeading(s.evader.heading)),
    }
}

/// What a run reports, beside its trajectory.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct RunSummary {
    /// Whether `|PE| ≤ l` happened within the time limit.
    pub captured: bool,
    /// Capture time, s.
    pub capture_time: Option<f64>,
    /// Distance at the end, m.
    pub final_distance: f64,
    /// Smallest distance, m.
    pub min_distance: f64,
    /// Time the run stopped, s.
    pub end_time: f64,
    /// Why the run failed, if the state diverged.
    pub failure: Option<&'static str>,
}

impl<S> From<&RunResult<S>> for RunSummary {
    fn from(r: &RunResult<S>) -> Self {
        Self {
            captured: matches!(r.outcome, Outcome::Captured(_)),
            capture_time: r.capture_time(),
            final_distance: r.final_distance,
            min_distance: r.min_distance,
            end_time: r.end_time,
            failure: match r.outcome {
                Outcome::Diverged(_) => Some("non-finite state"),
                Outcome::TimeLimit => Some("time limit"),
                Outcome::Captured(_) => None,
            },
        }
    }
}

/// The slip plant of a scenario, and its initial state.
pub fn slip_plant(s: &Scenario) -> (SlipPlant, RobotState) {
    let model = SlipRobot::new(s.robot, s.surface);
    let st = &s.start;
    let x0 = RobotState::rolling(st.pursuer[0], st.pursuer[1], st.heading, st.speed, s.robot.wheel_radius);
    (
        SlipPlant {
            model,
            torque_limit: s.pursuer.torque_limit,
        },
        x0,
    )
}

/// Validates and runs a scenario, sending each control sample to `recorder`.
pub fn run_scenario(s: &Scenario, recorder: &mut dyn Recorder) -> Result<RunSummary, ScenarioError> {
    s.validate()?;
    let evader = Point::new(s.start.evader[0], s.start.evader[1]);
    let mut policy = evader_policy(s);
    match s.pursuer.kind {
        PursuerKind::OpenLoop => {
            let (plant, x0) = slip_plant(s);
            let table = s.pursuer.schedule.clone().unwrap_or_default();
            let mut pursuer = OpenLoop { table };
            let r = simulate(
                &plant,
                &mut pursuer,
                policy.as_mut(),
                &settings(s),
                x0.to_array(),
                evader,
                recorder,
            );
            Ok(RunSummary::from(&r))
        }
    }
}
