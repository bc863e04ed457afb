//! Scenarios: every parameter of a run, as one serde structure, its validation and the presets.
//!
//! The structure is the TOML scenario file's (`chauffeur scenario PRESET` prints one). Every
//! field has a default (the paper's values where the paper gives one), unknown keys are errors,
//! and [`Scenario::validate`] range-checks every value, naming the dotted key, the value and
//! what is allowed. Parsing text is the program's job; this module holds only data.

use crate::control::{IoGains, NearOptimalGains, TorqueTable};
use crate::game::GameParams;
use crate::game::solver::{SolverSettings, validate as validate_solver};
use crate::game::strategy::StrategySettings;
use crate::robot::SlipRobot;
use crate::robot::{RobotParams, Surface};
use crate::tire::MagicFormula;
use serde::{Deserialize, Serialize};
use thiserror::Error;

/// A complete run description.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields, default)]
pub struct Scenario {
    /// Short name, used in reports.
    pub name: String,
    /// One-line description.
    pub description: String,
    /// The robot (the paper's by default).
    pub robot: RobotParams,
    /// The surface (μ = 0.3 and the default Magic-Formula shapes by default).
    pub surface: Surface,
    /// Initial conditions.
    pub start: Start,
    /// The pursuer's controller.
    pub pursuer: PursuerSpec,
    /// The evader.
    pub evader: EvaderSpec,
    /// Capture and time limit.
    pub game: GameSpec,
    /// Steps of the sampled-data loop.
    pub numerics: Numerics,
    /// The classical game's value-function solver (guidance and optimal evasion).
    pub solver: SolverSettings,
    /// The classical game's feedback strategies.
    pub strategy: StrategySettings,
}

impl Default for Scenario {
    fn default() -> Self {
        Self {
            name: "custom".into(),
            description: String::new(),
            robot: RobotParams::default(),
            surface: Surface::default(),
            start: Start::default(),
            pursuer: PursuerSpec::default(),
            evader: EvaderSpec::default(),
            game: GameSpec::default(),
            numerics: Numerics::default(),
            solver: SolverSettings::default(),
            strategy: StrategySettings::default(),
        }
    }
}

impl Scenario {
    /// The classical game of this scenario: `w1 = game.pursuer_speed`, `w2 = evader.speed`,
    /// `l = game.capture_radius`, `R = game.turn_radius`.
    pub fn game_params(&self) -> GameParams {
        GameParams {
            pursuer_speed: self.game.pursuer_speed,
            evader_speed: self.evader.speed,
            capture_radius: self.game.capture_radius,
            turn_radius: self.game.turn_radius,
        }
    }

    /// The controller's model: the plant's robot and surface unless the scenario gives its own.
    pub fn controller_model(&self) -> SlipRobot {
        SlipRobot::new(
            self.pursuer.model.robot.unwrap_or(self.robot),
            self.pursuer.model.surface.unwrap_or(self.surface),
        )
    }

    /// Whether a run needs the solved game (guidance or optimal evasion).
    pub fn needs_game(&self) -> bool {
        self.pursuer.kind != PursuerKind::OpenLoop || self.evader.policy == EvaderPolicyKind::Optimal
    }
}

/// Initial conditions (world frame).
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields, default)]
pub struct Start {
    /// Pursuer's centre of mass `[x, y]`, m. Default `[0, 1]` (the paper's start).
    pub pursuer: [f64; 2],
    /// Pursuer's heading, rad. Default π/2 (+y, away from the evader).
    pub heading: f64,
    /// Pursuer's initial forward speed, m/s, wheels rolling without slip. Default 0.
    pub speed: f64,
    /// Evader's position `[x, y]`, m. Default `[0, 0]`.
    pub evader: [f64; 2],
}

impl Default for Start {
    fn default() -> Self {
        Self { pursuer: [0.0, 1.0], heading: std::f64::consts::FRAC_PI_2, speed: 0.0, evader: [0.0, 0.0] }
    }
}

/// Which controller drives the pursuer.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Serialize, Deserialize, Default)]
#[serde(rename_all = "kebab-case")]
pub enum PursuerKind {
    /// Replays a torque schedule on the slip model.
    #[default]
    OpenLoop,
    /// Stage 1: the kinematic pursuer (constant speed `game.pursuer_speed`, turning radius
    /// ≥ `game.turn_radius`) with the game's optimal strategy.
    Classical,
    /// Stage 2: the slip model following the game's guidance by input–output linearization,
    /// desired speed `game.pursuer_speed`.
    Feedback,
    /// Stage 3: extremum seeking of the lateral traction on curves, Stage 2's law on straights.
    NearOptimal,
}

/// The pursuer's controller and actuators.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields, default)]
pub struct PursuerSpec {
    /// Controller kind: `"open-loop"`, `"classical"` or `"feedback"`.
    pub kind: PursuerKind,
    /// Gains of the input–output linearizing controller (`feedback`, and `near-optimal` on
    /// straights).
    pub gains: IoGains,
    /// Gains of the near-optimal pursuer's curve controllers (`near-optimal`).
    pub near_optimal: NearOptimalGains,
    /// The controller's model of the plant; omitted parts are the plant's own (`robot`,
    /// `surface`). A given table starts from the defaults, not from the plant's values.
    pub model: ControllerModel,
    /// Actuator bound `|τi|`, N·m (> 0). Default 1.24 (the paper's).
    pub torque_limit: f64,
    /// Open loop: the torque schedule inline.
    #[serde(skip_serializing_if = "Option::is_none")]
    pub schedule: Option<TorqueTable>,
    /// Open loop: a CSV file with columns `t,tau1,tau2`, relative to the scenario file. The
    /// program loads it into `schedule`, so a run's summary holds the table itself.
    #[serde(skip_serializing_if = "Option::is_none")]
    pub schedule_file: Option<String>,
}

impl Default for PursuerSpec {
    fn default() -> Self {
        Self {
            kind: PursuerKind::OpenLoop,
            gains: IoGains::default(),
            near_optimal: NearOptimalGains::default(),
            model: ControllerModel::default(),
            torque_limit: 1.24,
            schedule: None,
            schedule_file: None,
        }
    }
}

/// The controller's model of the plant: `None` parts are the plant's own.
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize, Default)]
#[serde(deny_unknown_fields, default)]
pub struct ControllerModel {
    /// The robot the controller believes in.
    #[serde(skip_serializing_if = "Option::is_none")]
    pub robot: Option<RobotParams>,
    /// The surface the controller believes in.
    #[serde(skip_serializing_if = "Option::is_none")]
    pub surface: Option<Surface>,
}

/// The evader's heading policy.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Serialize, Deserialize, Default)]
#[serde(rename_all = "kebab-case")]
pub enum EvaderPolicyKind {
    /// Runs directly away from the pursuer.
    #[default]
    Flee,
    /// Keeps `evader.heading`.
    Fixed,
    /// The classical game's optimal evasion against the pursuer's actual pose.
    Optimal,
}

/// The evader: a simple-motion point.
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields, default)]
pub struct EvaderSpec {
    /// Speed `w2`, m/s (≥ 0). Default 0.5 (the paper's).
    pub speed: f64,
    /// Heading policy: `"flee"`, `"fixed"` or `"optimal"`.
    pub policy: EvaderPolicyKind,
    /// Heading of the `"fixed"` policy, rad.
    pub heading: f64,
}

impl Default for EvaderSpec {
    fn default() -> Self {
        Self { speed: 0.5, policy: EvaderPolicyKind::Flee, heading: 0.0 }
    }
}

/// Capture condition and time limit.
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields, default)]
pub struct GameSpec {
    /// Capture radius `l`, m (> 0). Default 0.5 (the paper's).
    pub capture_radius: f64,
    /// Time limit of the run, s (> 0). Default 20.
    pub time_limit: f64,
    /// Pursuer speed `w1` of the classical game, m/s: the kinematic pursuer's speed and the
    /// slipping pursuer's desired speed (> 0). Default 2 (the paper's).
    pub pursuer_speed: f64,
    /// Minimum turning radius `R` of the classical game, m (> 0). Default 2 (the paper's).
    pub turn_radius: f64,
}

impl Default for GameSpec {
    fn default() -> Self {
        Self { capture_radius: 0.5, time_limit: 20.0, pursuer_speed: 2.0, turn_radius: 2.0 }
    }
}

/// Steps of the sampled-data loop.
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields, default)]
pub struct Numerics {
    /// Control period `Δ`, s (> 0). Default 1 ms.
    pub control_period: f64,
    /// Largest RK4 plant substep `h`, s (> 0, `Δ` a whole multiple of it). Default 0.1 ms. The
    /// engine takes smaller substeps where the wheel-spin modes need them (see `sim::engine`).
    pub plant_step: f64,
    /// Plant integrator: `"rk4"` (default) or `"etdrk4"` (the wheel-spin modes integrated
    /// exactly: converged with `plant_step` = the control period, ≈ 3× faster; see
    /// BENCHMARKS.md).
    pub integrator: crate::sim::Integrator,
}

impl Default for Numerics {
    fn default() -> Self {
        Self { control_period: 1e-3, plant_step: 1e-4, integrator: crate::sim::Integrator::Rk4 }
    }
}

/// A scenario value outside what is allowed.
#[derive(Debug, Clone, PartialEq, Error)]
#[error("invalid value for `{key}`: {value} (allowed: {allowed})")]
pub struct ScenarioError {
    /// Dotted key, e.g. `robot.mass`.
    pub key: String,
    /// The offending value, as written.
    pub value: String,
    /// What is allowed.
    pub allowed: String,
}

impl From<crate::game::solver::SolverError> for ScenarioError {
    fn from(e: crate::game::solver::SolverError) -> Self {
        Self { key: e.key.to_string(), value: e.value, allowed: e.allowed.to_string() }
    }
}

fn err(key: &str, value: impl std::fmt::Display, allowed: &str) -> ScenarioError {
    ScenarioError { key: key.into(), value: value.to_string(), allowed: allowed.into() }
}

fn positive(key: &str, x: f64) -> Result<(), ScenarioError> {
    if x.is_finite() && x > 0.0 { Ok(()) } else { Err(err(key, x, "a finite number > 0")) }
}

fn non_negative(key: &str, x: f64) -> Result<(), ScenarioError> {
    if x.is_finite() && x >= 0.0 { Ok(()) } else { Err(err(key, x, "a finite number ≥ 0")) }
}

fn finite(key: &str, x: f64) -> Result<(), ScenarioError> {
    if x.is_finite() { Ok(()) } else { Err(err(key, x, "a finite number")) }
}

fn in_range(key: &str, x: f64, lo: f64, hi: f64, lo_open: bool, allowed: &str) -> Result<(), ScenarioError> {
    let above = if lo_open { x > lo } else { x >= lo };
    if x.is_finite() && above && x <= hi { Ok(()) } else { Err(err(key, x, allowed)) }
}

fn check_magic_formula(key: &str, mf: &MagicFormula) -> Result<(), ScenarioError> {
    positive(&format!("{key}.B"), mf.b)?;
    if !(mf.c.is_finite() && mf.c > 1.0 && mf.c < 2.0) {
        return Err(err(&format!("{key}.C"), mf.c, "a number in (1, 2): the curve must have a peak and stay positive"));
    }
    if !(mf.e.is_finite() && mf.e < 1.0 && mf.e >= -10.0) {
        return Err(err(&format!("{key}.E"), mf.e, "a number in [-10, 1): the curve must be single-peaked"));
    }
    finite(&format!("{key}.Sv"), mf.sv)
}

fn check_robot(key: &str, r: &RobotParams) -> Result<(), ScenarioError> {
    let k = |f: &str| format!("{key}.{f}");
    positive(&k("mass"), r.mass)?;
    positive(&k("yaw_inertia"), r.yaw_inertia)?;
    positive(&k("wheel_inertia"), r.wheel_inertia)?;
    positive(&k("wheel_radius"), r.wheel_radius)?;
    positive(&k("half_track"), r.half_track)?;
    non_negative(&k("axle_offset"), r.axle_offset)?;
    in_range(&k("drive_load_fraction"), r.drive_load_fraction, 0.0, 1.0, true, "a number in (0, 1]")?;
    positive(&k("gravity"), r.gravity)?;
    positive(&k("slip_speed_epsilon"), r.slip_speed_epsilon)
}

fn check_surface(key: &str, s: &Surface) -> Result<(), ScenarioError> {
    in_range(&format!("{key}.mu"), s.mu, 0.0, 2.0, true, "a number in (0, 2]")?;
    check_magic_formula(&format!("{key}.lateral"), &s.lateral)?;
    check_magic_formula(&format!("{key}.longitudinal"), &s.longitudinal)
}

impl Scenario {
    /// Checks every value; the first problem found is returned.
    pub fn validate(&self) -> Result<(), ScenarioError> {
        check_robot("robot", &self.robot)?;
        check_surface("surface", &self.surface)?;
        let s = &self.start;
        for (i, x) in s.pursuer.iter().enumerate() {
            finite(&format!("start.pursuer[{i}]"), *x)?;
        }
        for (i, x) in s.evader.iter().enumerate() {
            finite(&format!("start.evader[{i}]"), *x)?;
        }
        finite("start.heading", s.heading)?;
        finite("start.speed", s.speed)?;
        positive("pursuer.torque_limit", self.pursuer.torque_limit)?;
        self.validate_pursuer()?;
        non_negative("evader.speed", self.evader.speed)?;
        finite("evader.heading", self.evader.heading)?;
        positive("game.capture_radius", self.game.capture_radius)?;
        positive("game.pursuer_speed", self.game.pursuer_speed)?;
        positive("game.turn_radius", self.game.turn_radius)?;
        if self.needs_game() {
            if self.evader.speed >= self.game.pursuer_speed {
                return Err(err(
                    "evader.speed",
                    self.evader.speed,
                    "below game.pursuer_speed (the game needs w2 < w1)",
                ));
            }
            validate_solver(&self.game_params(), &self.solver)?;
            let st = &self.strategy;
            in_range("strategy.boundary_layer", st.boundary_layer, 0.0, 1.0, true, "a number in (0, 1]")?;
            in_range(
                "strategy.dispersal_band",
                st.dispersal_band,
                1.0,
                100.0,
                false,
                "a number in [1, 100] grid spacings",
            )?;
            in_range("strategy.chase_cone", st.chase_cone, 0.0, 1.5, true, "a number in (0, 1.5] rad")?;
            in_range(
                "strategy.chase_linear",
                st.chase_linear,
                0.0,
                st.chase_cone,
                true,
                "a number in (0, chase_cone] rad",
            )?;
        }
        positive("game.time_limit", self.game.time_limit)?;
        if self.game.time_limit > 3600.0 {
            return Err(err("game.time_limit", self.game.time_limit, "at most 3600 s"));
        }
        let n = &self.numerics;
        in_range("numerics.control_period", n.control_period, 0.0, 0.1, true, "a number in (0, 0.1] s")?;
        positive("numerics.plant_step", n.plant_step)?;
        let ratio = n.control_period / n.plant_step;
        if ratio < 1.0 - 1e-9 || (ratio - ratio.round()).abs() > 1e-6 * ratio.max(1.0) {
            return Err(err(
                "numerics.plant_step",
                n.plant_step,
                &format!("a whole fraction of numerics.control_period = {} s", n.control_period),
            ));
        }
        if n.control_period < 1e-6 || ratio > 1e4 {
            return Err(err(
                "numerics.plant_step",
                n.plant_step,
                "at most 10 000 substeps per control period, control period ≥ 1 µs",
            ));
        }
        Ok(())
    }

    fn validate_controller(&self) -> Result<(), ScenarioError> {
        let g = &self.pursuer.gains;
        positive("pursuer.gains.speed_pole", g.speed_pole)?;
        positive("pursuer.gains.yaw_rate_pole", g.yaw_rate_pole)?;
        positive("pursuer.gains.heading_pole", g.heading_pole)?;
        in_range("pursuer.gains.gain_floor", g.gain_floor, 0.0, 1.0, true, "a number in (0, 1)")?;
        if g.gain_floor >= 1.0 {
            return Err(err("pursuer.gains.gain_floor", g.gain_floor, "a number in (0, 1)"));
        }
        if let Some(r) = &self.pursuer.model.robot {
            check_robot("pursuer.model.robot", r)?;
        }
        if let Some(s) = &self.pursuer.model.surface {
            check_surface("pursuer.model.surface", s)?;
        }
        Ok(())
    }

    fn validate_pursuer(&self) -> Result<(), ScenarioError> {
        match self.pursuer.kind {
            PursuerKind::Classical => Ok(()),
            PursuerKind::Feedback => self.validate_controller(),
            PursuerKind::NearOptimal => {
                self.validate_controller()?;
                let g = &self.pursuer.near_optimal;
                if let Some(b) = g.f3_bound {
                    positive("pursuer.near_optimal.f3_bound", b)?;
                }
                positive("pursuer.near_optimal.lambda", g.lambda)?;
                if let Some(a) = g.alpha {
                    positive("pursuer.near_optimal.alpha", a)?;
                }
                non_negative("pursuer.near_optimal.delta_a", g.delta_a)?;
                if let Some(n) = g.esc_gain {
                    positive("pursuer.near_optimal.esc_gain", n)?;
                }
                positive("pursuer.near_optimal.speed_gain", g.speed_gain)?;
                in_range(
                    "pursuer.near_optimal.observer_gain",
                    g.observer_gain,
                    1.0,
                    100.0,
                    true,
                    "a number in (1, 100]",
                )?;
                positive("pursuer.near_optimal.observer_filter", g.observer_filter)?;
                positive("pursuer.near_optimal.force_time_constant", g.force_time_constant)?;
                in_range("pursuer.near_optimal.handover", g.handover, 0.0, 0.95, false, "a number in [0, 0.95]")
            }
            PursuerKind::OpenLoop => {
                let Some(tab) = &self.pursuer.schedule else {
                    return Err(err("pursuer.schedule", "missing", "a table {t, tau1, tau2} or pursuer.schedule_file"));
                };
                if tab.t.is_empty() {
                    return Err(err("pursuer.schedule.t", "[]", "at least one knot"));
                }
                if tab.tau1.len() != tab.t.len() || tab.tau2.len() != tab.t.len() {
                    return Err(err(
                        "pursuer.schedule",
                        format!("t: {}, tau1: {}, tau2: {} values", tab.t.len(), tab.tau1.len(), tab.tau2.len()),
                        "columns t, tau1 and tau2 of equal length",
                    ));
                }
                for (i, w) in tab.t.windows(2).enumerate() {
                    if w[1] < w[0] {
                        return Err(err(&format!("pursuer.schedule.t[{}]", i + 1), w[1], "non-decreasing times"));
                    }
                }
                for (col, v) in [("t", &tab.t), ("tau1", &tab.tau1), ("tau2", &tab.tau2)] {
                    for (i, x) in v.iter().enumerate() {
                        finite(&format!("pursuer.schedule.{col}[{i}]"), *x)?;
                    }
                }
                Ok(())
            }
        }
    }
}

/// The names of the presets, with a one-line description each.
pub const PRESETS: &[(&str, &str)] = &[
    ("open-loop-turn", "open-loop torques on μ = 0.3: accelerate, turn hard enough to slide, straighten"),
    ("classical", "Stage 1: the classical Homicidal Chauffeur, both players optimal (paper: 8.7 s)"),
    ("feedback", "Stage 2: the slipping robot on μ = 0.3 follows the guidance by I/O linearization (paper: 10.12 s)"),
    ("near-optimal", "Stage 3: extremum seeking of the lateral traction in the curve on μ = 0.3 (paper: 6.8 s)"),
];

fn describe(name: &str) -> String {
    PRESETS.iter().find(|p| p.0 == name).map(|p| p.1).unwrap_or_default().to_string()
}

/// A preset scenario by name.
pub fn preset(name: &str) -> Option<Scenario> {
    match name {
        "open-loop-turn" => Some(open_loop_turn()),
        "classical" => Some(classical()),
        "feedback" => Some(feedback()),
        "near-optimal" => Some(near_optimal()),
        _ => None,
    }
}

fn open_loop_turn() -> Scenario {
    Scenario {
        name: "open-loop-turn".into(),
        description: describe("open-loop-turn"),
        start: Start { pursuer: [0.0, 0.0], heading: 0.0, speed: 0.0, evader: [40.0, 40.0] },
        pursuer: PursuerSpec {
            schedule: Some(TorqueTable {
                t: vec![0.0, 2.0, 2.0, 2.9, 2.9, 6.0],
                tau1: vec![0.8, 0.8, 1.24, 1.24, 0.3, 0.3],
                tau2: vec![0.8, 0.8, 0.0, 0.0, 0.3, 0.3],
            }),
            ..PursuerSpec::default()
        },
        evader: EvaderSpec { speed: 0.0, policy: EvaderPolicyKind::Fixed, heading: 0.0 },
        game: GameSpec { time_limit: 6.0, ..GameSpec::default() },
        ..Scenario::default()
    }
}

/// Stage 1 (Section VI): pursuer at (0, 1) heading +y, evader at (0, 0); w1 = 2 m/s,
/// w2 = 0.5 m/s, l = 0.5 m, R = 2 m; both optimal.
fn classical() -> Scenario {
    Scenario {
        name: "classical".into(),
        description: describe("classical"),
        pursuer: PursuerSpec { kind: PursuerKind::Classical, ..PursuerSpec::default() },
        evader: EvaderSpec { speed: 0.5, policy: EvaderPolicyKind::Optimal, heading: 0.0 },
        ..Scenario::default()
    }
}

/// Stage 2 (Section VI): the paper's robot on μ = 0.3 at the Stage 1 start, rolling at the
/// desired speed (the paper gives no initial speed: starting as the Stage 1 pursuer does makes
/// the stages differ only in the pursuer's model), torques
/// bounded by 1.24 N·m, desired speed 2 m/s; the evader plays the optimal evasion against the
/// pursuer's actual pose.
fn feedback() -> Scenario {
    Scenario {
        name: "feedback".into(),
        description: describe("feedback"),
        start: Start { speed: 2.0, ..Start::default() },
        pursuer: PursuerSpec { kind: PursuerKind::Feedback, ..PursuerSpec::default() },
        evader: EvaderSpec { speed: 0.5, policy: EvaderPolicyKind::Optimal, heading: 0.0 },
        ..Scenario::default()
    }
}

/// Stage 3 (Section VI): as Stage 2, with the near-optimal pursuer; `|F3r|` by the rule
/// 1.14·μ·M·g, which gives the paper's 57 N on μ = 0.3 (57.03 N) and scales with the surface;
/// `λ` and `α` as in `NearOptimalGains`.
fn near_optimal() -> Scenario {
    let mut s = feedback();
    s.name = "near-optimal".into();
    s.description = describe("near-optimal");
    s.pursuer.kind = PursuerKind::NearOptimal;
    s
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn presets_are_valid() {
        for (name, _) in PRESETS {
            preset(name).unwrap().validate().unwrap();
        }
    }

    #[test]
    fn bad_values_name_their_key() {
        let mut s = preset("open-loop-turn").unwrap();
        s.robot.mass = -1.0;
        assert_eq!(s.validate().unwrap_err().key, "robot.mass");
        let mut s = preset("open-loop-turn").unwrap();
        s.numerics.plant_step = 3e-4;
        assert_eq!(s.validate().unwrap_err().key, "numerics.plant_step");
        let mut s = preset("open-loop-turn").unwrap();
        s.surface.mu = f64::NAN;
        assert_eq!(s.validate().unwrap_err().key, "surface.mu");
    }
}
