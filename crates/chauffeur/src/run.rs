//! Turning a validated [`Scenario`] into a run: builds the plant, the pursuer and the evader,
//! and drives the engine.

use crate::control::feedback::IoController;
use crate::control::{FeedbackPursuer, NearOptimalPursuer, OpenLoop};
use crate::evader::{FixedHeading, Flee};
use crate::frame::{Point, Pose};
use crate::game::solver::ValueFunction;
use crate::guidance::{ClassicalPursuer, Guidance, OptimalEvasion};
use crate::robot::{RobotState, SlipRobot};
use crate::scenario::{EvaderPolicyKind, PursuerKind, Scenario, ScenarioError};
use crate::sim::{EvaderPolicy, Outcome, Recorder, RunResult, SimulationSettings, SlipPlant, Unicycle, simulate};
use std::sync::Arc;

/// The engine settings of a scenario.
pub fn settings(s: &Scenario) -> SimulationSettings {
    SimulationSettings {
        control_period: s.numerics.control_period,
        plant_step: s.numerics.plant_step,
        capture_radius: s.game.capture_radius,
        time_limit: s.game.time_limit,
        evader_speed: s.evader.speed,
        integrator: s.numerics.integrator,
    }
}

/// The evader policy of a scenario (`guidance` must be given for the optimal evasion).
pub fn evader_policy(s: &Scenario, guidance: Option<&Guidance>) -> Box<dyn EvaderPolicy> {
    match (s.evader.policy, guidance) {
        (EvaderPolicyKind::Flee, _) | (EvaderPolicyKind::Optimal, None) => Box::new(Flee),
        (EvaderPolicyKind::Fixed, _) => Box::new(FixedHeading(s.evader.heading)),
        (EvaderPolicyKind::Optimal, Some(g)) => Box::new(OptimalEvasion(g.clone())),
    }
}

/// Solves the scenario's classical game (the expensive part of guidance: share the result).
pub fn solve_game(s: &Scenario) -> Result<Arc<ValueFunction>, ScenarioError> {
    Ok(Arc::new(ValueFunction::solve(&s.game_params(), &s.solver)?))
}

/// The guidance of a scenario from its solved game.
pub fn guidance(s: &Scenario, value: Arc<ValueFunction>) -> Guidance {
    Guidance::new(value, s.strategy)
}

/// The value of the classical game at the scenario's start, `T(z0)`, s.
pub fn value_at_start(s: &Scenario, value: &ValueFunction) -> f64 {
    let pose = Pose { position: Point::new(s.start.pursuer[0], s.start.pursuer[1]), heading: s.start.heading };
    value.value(crate::game::reduced(&pose, Point::new(s.start.evader[0], s.start.evader[1])))
}

/// What a run reports, beside its trajectory.
#[derive(Debug, Clone, Copy, PartialEq, serde::Serialize)]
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
    (SlipPlant { model, torque_limit: s.pursuer.torque_limit }, x0)
}

/// Validates and runs a scenario, sending each control sample to `recorder`. The solved game
/// is taken from `value` when given (it must belong to the scenario), else solved here.
pub fn run_scenario(
    s: &Scenario,
    value: Option<Arc<ValueFunction>>,
    recorder: &mut dyn Recorder,
) -> Result<RunSummary, ScenarioError> {
    s.validate()?;
    let evader = Point::new(s.start.evader[0], s.start.evader[1]);
    let guide = if s.needs_game() {
        let v = match value {
            Some(v) => v,
            None => solve_game(s)?,
        };
        Some(guidance(s, v))
    } else {
        None
    };
    let mut policy = evader_policy(s, guide.as_ref());
    match s.pursuer.kind {
        PursuerKind::Feedback | PursuerKind::NearOptimal => {
            let g = guide.expect("the feedback pursuer needs the game");
            let (plant, x0) = slip_plant(s);
            let controller = IoController {
                model: s.controller_model(),
                gains: s.pursuer.gains,
                torque_limit: s.pursuer.torque_limit,
                control_period: s.numerics.control_period,
            };
            let speed = s.game.pursuer_speed;
            let mut pursuer: Box<dyn crate::sim::Pursuer<crate::robot::Torques>> = match s.pursuer.kind {
                PursuerKind::NearOptimal => {
                    Box::new(NearOptimalPursuer::new(controller, s.pursuer.near_optimal, g, speed))
                }
                _ => Box::new(FeedbackPursuer::new(controller, g, speed)),
            };
            let r = simulate(&plant, pursuer.as_mut(), policy.as_mut(), &settings(s), x0.to_array(), evader, recorder);
            Ok(RunSummary::from(&r))
        }
        PursuerKind::Classical => {
            let g = guide.expect("the classical pursuer needs the game");
            let body = Unicycle { speed: s.game.pursuer_speed, min_radius: s.game.turn_radius };
            let st = &s.start;
            let x0 = [st.pursuer[0], st.pursuer[1], st.heading];
            let mut pursuer = ClassicalPursuer(g);
            let r = simulate(&body, &mut pursuer, policy.as_mut(), &settings(s), x0, evader, recorder);
            Ok(RunSummary::from(&r))
        }
        PursuerKind::OpenLoop => {
            let (plant, x0) = slip_plant(s);
            let table = s.pursuer.schedule.clone().unwrap_or_default();
            let mut pursuer = OpenLoop { table };
            let r = simulate(&plant, &mut pursuer, policy.as_mut(), &settings(s), x0.to_array(), evader, recorder);
            Ok(RunSummary::from(&r))
        }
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
        }
    }
}

impl Recorder for RunStats {
    fn record(&mut self, s: &crate::sim::Sample) {
        if let Some(f3) = s.f3 {
            self.peak_traction_ratio = self.peak_traction_ratio.max(f3.abs() / self.lateral_peak);
        }
        if let (Some(a), Some(b)) = (s.tau1, s.tau2)
            && a.abs().max(b.abs()) >= self.torque_limit * (1.0 - 1e-9)
        {
            self.saturation_time += self.period;
        }
    }
}
