//! Scenarios: every parameter of a run, as one serde structure, its validation and the presets.
//!
//! The structure is the TOML scenario file's (`chauffeur scenario PRESET` prints one). Every
//! field has a default (the paper's values where the paper gives one), unknown keys are errors,
//! and [`Scenario::validate`] range-checks every value, naming the dotted key, the value and
//! what is allowed. Reading files is the front ends' job; [`from_toml`] and [`to_toml`] turn text
//! into a scenario and back (no I/O), so that the program and the Python package give the same
//! messages.
//!
//! * this module: the schema (the structure, its defaults and its documentation);
//! * [`keys`]: the dotted key of every value, read off the schema itself — the one list that
//!   validation messages and study keys are checked against;
//! * `shape` and `parse`: the text's shape checked against the schema, then deserialized
//!   ([`from_toml`], [`from_tree`], [`to_toml`]);
//! * `validate`: range checks ([`Scenario::validate`]); [`ranges`]: the range of every numeric
//!   key, read off those checks (docs/scenario-keys.md);
//! * `presets`: the named scenarios of the paper ([`preset`], [`PRESETS`]).

#[cfg(feature = "files")]
pub mod keys;
#[cfg(feature = "files")]
mod parse;
mod presets;
#[cfg(feature = "files")]
pub mod ranges;
#[cfg(feature = "files")]
mod shape;
mod validate;

#[cfg(feature = "files")]
pub use parse::{from_toml, from_tree, parse_toml, to_toml};
pub use presets::{PRESETS, preset};

use crate::control::{IoGains, NearOptimalGains, TorqueTable};
use crate::game::GameParams;
use crate::game::solver::SolverSettings;
use crate::game::strategy::StrategySettings;
use crate::game::traction::{TractionLimits, TractionSettings, Variant};
use crate::robot::SlipRobot;
use crate::robot::{RobotParams, Surface};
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
    /// The grid of the game under the traction limit that the traction-optimal pursuer plays
    /// (variant A for the controller's model; read only by that pursuer).
    pub traction_game: TractionSettings,
    /// Measurement noise, delay and actuator lag between a slip pursuer and its plant (all off
    /// by default; [`crate::sim::disturbance`]).
    pub disturbance: crate::sim::Disturbances,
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
            traction_game: TractionSettings::default(),
            disturbance: crate::sim::Disturbances::default(),
        }
    }
}

impl Scenario {
    /// The classical game the pursuer's guidance comes from: `w1 = game.pursuer_speed`,
    /// `w2 = evader.speed`, `l = game.capture_radius`, and `R = game.turn_radius`, or with
    /// `pursuer.guidance = "matched"` the turn the controller believes it can make
    /// ([`Scenario::matched_turn_radius`]).
    pub fn game_params(&self) -> GameParams {
        let turn_radius = match self.pursuer.guidance {
            GuidanceGame::Paper => self.game.turn_radius,
            GuidanceGame::Matched => self.matched_turn_radius(),
        };
        GameParams { turn_radius, ..self.paper_game_params() }
    }

    /// The classical game with `R = game.turn_radius` (the paper's 2 m by default).
    pub fn paper_game_params(&self) -> GameParams {
        GameParams {
            pursuer_speed: self.game.pursuer_speed,
            evader_speed: self.evader.speed,
            capture_radius: self.game.capture_radius,
            turn_radius: self.game.turn_radius,
        }
    }

    /// The game the optimal evader plays: the pursuer's ([`Scenario::game_params`]) unless
    /// `evader.game = "paper"`.
    pub fn evader_game_params(&self) -> GameParams {
        match self.evader.game {
            EvaderGame::Faced => self.game_params(),
            EvaderGame::Paper => self.paper_game_params(),
        }
    }

    /// The tightest steady turn at the desired speed `v_r` that the controller's model says the
    /// pursuer can hold, m: `R = M·v_r²/F`, with `F` the smaller of
    ///
    /// * the model's lateral traction peak `μ̂·(Fz,1 + Fz,2)` (the Magic Formula's `D`, reached at
    ///   its peak slip angle), and
    /// * the lateral force whose yaw moment the torque bound can balance: in a steady turn
    ///   `F3·d = (F1 − F2)·b` (eq. 1, `φ̈ = 0`) and `|F1 − F2| ≤ 2·τmax/rw`, so
    ///   `F ≤ 2·τmax·b/(rw·d)` (133 N for the paper's robot: binding only above μ ≈ 0.8).
    ///
    /// From the controller's belief (its model's μ and Magic Formula), never the plant's.
    /// It ignores the transient — the yaw rate builds up at most at `b·|F1 − F2|/I` — which is
    /// why the matched game's value is a bound the slipping pursuer approaches but does not reach.
    pub fn matched_turn_radius(&self) -> f64 {
        let model = self.controller_model();
        let p = &model.params;
        let torque_bound = if p.axle_offset > 0.0 {
            2.0 * self.pursuer.torque_limit * p.half_track / (p.wheel_radius * p.axle_offset)
        } else {
            f64::INFINITY
        };
        let force = model.lateral_peak().min(torque_bound);
        p.mass * self.game.pursuer_speed * self.game.pursuer_speed / force
    }

    /// The controller's model: the plant's robot and surface unless the scenario gives its own.
    pub fn controller_model(&self) -> SlipRobot {
        SlipRobot::new(
            self.pursuer.model.robot.unwrap_or(self.robot),
            self.pursuer.model.surface.unwrap_or(self.surface),
        )
    }

    /// The limits of the game under the traction limit that this scenario's pursuer believes in: its controller's model of the robot and the
    /// surface (`a_max = μ·(F_z,1 + F_z,2)/M`, the lateral peak per unit mass), its torque bound
    /// (`F_w = min(τ_max/r, μ·F_z)`), the game's speeds and capture radius. `v_min` is variant A's
    /// 0.3 m/s or variant B's 0.
    pub fn traction_limits(&self, variant: Variant) -> TractionLimits {
        let s = self;
        let model = s.controller_model();
        let p = &model.params;
        let traction_accel = model.lateral_peak() / p.mass;
        TractionLimits {
            top_speed: s.game.pursuer_speed,
            min_speed: match variant {
                Variant::InstantTurn => crate::game::traction::YAW_RATE_BOUND_SPEED,
                Variant::WheelForces => 0.0,
            },
            evader_speed: s.evader.speed,
            capture_radius: s.game.capture_radius,
            traction_accel,
            wheel_force: (s.pursuer.torque_limit / p.wheel_radius).min(model.wheel_peak()),
            max_yaw_rate: traction_accel / crate::game::traction::YAW_RATE_BOUND_SPEED,
            mass: p.mass,
            yaw_inertia: p.yaw_inertia,
            half_track: p.half_track,
            axle_offset: match variant {
                Variant::InstantTurn => 0.0,
                Variant::WheelForces => p.axle_offset,
            },
        }
    }

    /// The same scenario on a surface of friction coefficient `mu`: the plant's, and the
    /// controller model's where the scenario gives the model its own surface (a model that
    /// follows the plant follows it anyway). The one meaning of every command's `--mu`. Not
    /// validated.
    pub fn with_surface_mu(mut self, mu: f64) -> Self {
        self.surface.mu = mu;
        if let Some(model) = self.pursuer.model.surface.as_mut() {
            model.mu = mu;
        }
        self
    }

    /// Whether a run needs the solved game (guidance or optimal evasion).
    pub fn needs_game(&self) -> bool {
        match self.pursuer.kind {
            PursuerKind::OpenLoop => self.evader.policy == EvaderPolicyKind::Optimal,
            PursuerKind::TractionOptimal => false,
            _ => true,
        }
    }

    /// Whether the optimal evader plays another game than the pursuer's guidance (a second solve).
    pub fn evader_needs_own_game(&self) -> bool {
        self.evader.policy == EvaderPolicyKind::Optimal
            && self.pursuer.kind.follows_classical_game()
            && self.evader_game_params() != self.game_params()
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
    /// Beyond the paper: the slip model playing the optimal play of the game under the traction
    /// limit (variant A, [`crate::control::traction_optimal`]), tracked by Stage 2's controller;
    /// the optimal evader plays that game too. The classical game is not used.
    TractionOptimal,
}

impl PursuerKind {
    /// Every kind, in the order of the docs.
    pub const ALL: [Self; 5] =
        [Self::OpenLoop, Self::Classical, Self::Feedback, Self::NearOptimal, Self::TractionOptimal];

    /// The name a scenario file gives it (`pursuer.kind`).
    pub fn name(self) -> &'static str {
        match self {
            Self::OpenLoop => "open-loop",
            Self::Classical => "classical",
            Self::Feedback => "feedback",
            Self::NearOptimal => "near-optimal",
            Self::TractionOptimal => "traction-optimal",
        }
    }

    /// Whether it drives the slip plant (every kind but the kinematic Stage 1 pursuer).
    pub fn drives_slip_plant(self) -> bool {
        self != Self::Classical
    }

    /// Whether it is a slip-plant pursuer guided by the classical game (Stages 2 and 3): the
    /// kinds whose guidance may be the matched game and whose figures compare with Stage 1's.
    pub fn is_guided_slip(self) -> bool {
        matches!(self, Self::Feedback | Self::NearOptimal)
    }

    /// Whether it plays the classical game's strategy (Stages 1–3), so that the optimal evader
    /// may play the same solved game.
    pub fn follows_classical_game(self) -> bool {
        matches!(self, Self::Classical | Self::Feedback | Self::NearOptimal)
    }
}

/// Which classical game guides a slipping pursuer.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Serialize, Deserialize, Default)]
#[serde(rename_all = "kebab-case")]
pub enum GuidanceGame {
    /// The classical game with `game.turn_radius` (the paper's Stages 2 and 3).
    #[default]
    Paper,
    /// The classical game with the turn the controller believes it can make.
    Matched,
}

/// Which classical game the optimal evader plays.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Serialize, Deserialize, Default)]
#[serde(rename_all = "kebab-case")]
pub enum EvaderGame {
    /// The game of the pursuer it faces (its guidance's game).
    #[default]
    Faced,
    /// The classical game with `game.turn_radius`, whatever guides the pursuer.
    Paper,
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
    /// Which game guides a slipping pursuer (`feedback`, `near-optimal`): `"paper"` (the
    /// classical game with `game.turn_radius`, default) or `"matched"` (the game for the turn
    /// the controller's model says the surface and the torque bound give,
    /// [`Scenario::matched_turn_radius`]).
    pub guidance: GuidanceGame,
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
            guidance: GuidanceGame::Paper,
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
    /// `evader.schedule`: a heading relative to the line of sight, piecewise linear in time
    /// ([`crate::evader::HeadingSchedule`]; what `chauffeur challenge` writes for the worst
    /// evader it found).
    Schedule,
}

/// The evader: a simple-motion point.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields, default)]
pub struct EvaderSpec {
    /// Speed `w2`, m/s (≥ 0). Default 0.5 (the paper's).
    pub speed: f64,
    /// Heading policy: `"flee"`, `"fixed"`, `"optimal"` or `"schedule"`.
    pub policy: EvaderPolicyKind,
    /// Heading of the `"fixed"` policy, rad.
    pub heading: f64,
    /// The game the `"optimal"` policy plays: `"faced"` (the game that guides the pursuer it
    /// faces, default) or `"paper"` (the classical game with `game.turn_radius`).
    pub game: EvaderGame,
    /// The `"schedule"` policy's headings relative to the line of sight: `step` (s between
    /// knots) and `headings` (rad, one per knot, held after the last).
    #[serde(skip_serializing_if = "Option::is_none")]
    pub schedule: Option<crate::evader::HeadingSchedule>,
}

impl Default for EvaderSpec {
    fn default() -> Self {
        Self { speed: 0.5, policy: EvaderPolicyKind::Flee, heading: 0.0, game: EvaderGame::Faced, schedule: None }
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
