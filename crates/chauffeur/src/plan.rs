//! One plan per run: a scenario validated once and resolved into what its run needs — the
//! plant and its start, the controller's model, the engine settings, and the games (the
//! classical game its guidance comes from, the optimal evader's own game, the game under the
//! traction limit). [`Plan::simulation`] puts them together; the run, the study, the
//! reproduction, the region map and the Python binding all build their runs through it.
//!
//! ```
//! use chauffeur::plan::{GameSet, Plan};
//! let mut s = chauffeur::scenario::preset("near-optimal").unwrap();
//! s.solver.nodes = 101; // a coarse game grid, for a quick example
//! let plan = Plan::new(&s).unwrap();
//! assert!(plan.needs().classical && !plan.needs().traction);
//! let games = plan.games(GameSet::default()).unwrap(); // solves what is missing
//! let mut sim = plan.simulation(&games).unwrap();
//! let summary = sim.run(&mut ());
//! assert!(summary.captured);
//! ```

use crate::control::feedback::IoController;
use crate::control::traction_optimal::TractionOptimalPlay;
use crate::control::{ClassicalPursuer, FeedbackPursuer, NearOptimalPursuer, OpenLoop};
use crate::evader::{FixedHeading, Flee};
use crate::frame::{Point, Pose};
use crate::game::solver::ValueFunction;
use crate::game::traction::{TractionValue, Variant};
use crate::guidance::{Guidance, GuidedPursuer, OptimalEvasion, OptimalPlay};
use crate::recording::RunStats;
use crate::robot::{RobotState, SlipRobot, Torques};
use crate::scenario::{EvaderPolicyKind, PursuerKind, Scenario, ScenarioError};
use crate::sim::{
    Control, Disturbed, EvaderPolicy, Measurement, Pair, Players, Pursuer, Recorder, RunSummary, Simulation,
    SimulationSettings, SlipPlant, SlipRecord, Unicycle, UnicycleRecord,
};
use crate::tire::ShapeTable;
use crate::trajectory::{RowRecorder, Rows};
use std::sync::Arc;

/// The games a run plays, solved (or given and checked). A field the run does not need stays
/// `None`.
#[derive(Debug, Clone, Default)]
pub struct GameSet {
    /// The classical game the pursuer's guidance (and the optimal evader facing it) comes from.
    pub classical: Option<Arc<ValueFunction>>,
    /// The classical game the optimal evader plays when it is not the pursuer's
    /// ([`Scenario::evader_needs_own_game`]).
    pub evader: Option<Arc<ValueFunction>>,
    /// The game under the traction limit the traction-optimal pursuer plays.
    pub traction: Option<Arc<TractionValue>>,
}

/// Which games a run needs.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub struct GameNeeds {
    /// The classical game ([`Scenario::needs_game`]).
    pub classical: bool,
    /// The optimal evader's own classical game.
    pub evader: bool,
    /// The game under the traction limit (the traction-optimal pursuer).
    pub traction: bool,
}

/// A validated scenario and what its run is built from.
#[derive(Debug, Clone)]
pub struct Plan<'a> {
    scenario: &'a Scenario,
    lateral_table: Option<Arc<ShapeTable>>,
}

impl<'a> Plan<'a> {
    /// Validates the scenario (once: nothing built from the plan validates it again).
    pub fn new(scenario: &'a Scenario) -> Result<Self, ScenarioError> {
        scenario.validate()?;
        Ok(Self { scenario, lateral_table: None })
    }

    /// A plan of a scenario validated before (an adversary's many runs of one scenario).
    pub(crate) fn trusted(scenario: &'a Scenario) -> Self {
        Self { scenario, lateral_table: None }
    }

    /// The plan with its plant reading a lateral-curve table built elsewhere (shared by the runs
    /// of a study: [`crate::sim::SlipPlant::with_lateral_table`]).
    pub fn with_lateral_table(mut self, table: Option<Arc<ShapeTable>>) -> Self {
        self.lateral_table = table;
        self
    }

    /// The scenario.
    pub fn scenario(&self) -> &'a Scenario {
        self.scenario
    }

    /// Which games the run needs.
    pub fn needs(&self) -> GameNeeds {
        let s = self.scenario;
        GameNeeds {
            classical: s.needs_game(),
            evader: s.evader_needs_own_game(),
            traction: s.pursuer.kind == PursuerKind::TractionOptimal,
        }
    }

    /// The games the run needs: each given one checked against the scenario, each missing one
    /// solved. Games it does not need are dropped.
    pub fn games(&self, given: GameSet) -> Result<GameSet, ScenarioError> {
        let (s, needs) = (self.scenario, self.needs());
        let classical = match (needs.classical, given.classical) {
            (false, _) => None,
            (true, Some(v)) => {
                check_game(s, &v)?;
                Some(v)
            }
            (true, None) => Some(solve_game(s)?),
        };
        let evader = match (needs.evader, given.evader) {
            (false, _) => None,
            (true, Some(v)) => {
                if v.game != s.evader_game_params() || v.settings != s.solver {
                    return Err(ScenarioError {
                        key: "evader.game".into(),
                        value: format!("{:?}", s.evader.game),
                        allowed: "an evader's game solved for the scenario's evader.game and solver keys".into(),
                    });
                }
                Some(v)
            }
            (true, None) => solve_evader_game(s)?,
        };
        let traction = match (needs.traction, given.traction) {
            (false, _) => None,
            (true, Some(g)) => {
                check_traction_game(s, &g)?;
                Some(g)
            }
            (true, None) => Some(solve_traction_game(s)?),
        };
        Ok(GameSet { classical, evader, traction })
    }

    /// The engine settings.
    pub fn engine(&self) -> SimulationSettings {
        settings(self.scenario)
    }

    /// The slip plant and its initial state.
    pub fn plant(&self) -> (SlipPlant, RobotState) {
        let (plant, x0) = slip_plant(self.scenario);
        match &self.lateral_table {
            Some(t) => (SlipPlant::with_lateral_table(*plant.model(), plant.torque_limit(), t.clone()), x0),
            None => (plant, x0),
        }
    }

    /// Stage 2's controller on the controller's model (the slip pursuers' common law).
    pub fn controller(&self) -> IoController {
        let s = self.scenario;
        IoController { model: s.controller_model(), gains: s.pursuer.gains, torque_limit: s.pursuer.torque_limit }
    }

    /// The run, with its games from `games` ([`Plan::games`] solves the missing ones; a needed
    /// game that is missing here is solved too).
    pub fn simulation(&self, games: &GameSet) -> Result<ScenarioSimulation, ScenarioError> {
        self.simulation_against(games, None)
    }

    /// [`Plan::simulation`] with the evader's heading from `evader` instead of the scenario's
    /// `evader.policy` (`None`: the scenario's): how an adversary ([`crate::adversary`]) puts
    /// any evader before the scenario's pursuer, with the pursuer built exactly as in its own run.
    pub fn simulation_against(
        &self,
        games: &GameSet,
        policy: Option<Box<dyn EvaderPolicy + Send>>,
    ) -> Result<ScenarioSimulation, ScenarioError> {
        let s = self.scenario;
        let needs = self.needs();
        let missing = (needs.classical && games.classical.is_none())
            || (needs.evader && games.evader.is_none())
            || (needs.traction && games.traction.is_none());
        let solved;
        let games = if missing {
            solved = self.games(games.clone())?;
            &solved
        } else {
            games
        };
        let evader = Point::new(s.start.evader[0], s.start.evader[1]);
        let engine = self.engine();
        // The disturbances between a slip pursuer and its plant; none: the players as they are.
        let disturbed = |players: Box<dyn Players<Torques> + Send>| -> Box<dyn Players<Torques> + Send> {
            if s.disturbance.any() { Box::new(Disturbed::new(players, s.disturbance)) } else { players }
        };
        if let Some(game) = &games.traction {
            let (plant, x0) = self.plant();
            let policy =
                policy.or_else(|| (s.evader.policy != EvaderPolicyKind::Optimal).then(|| evader_policy(s, None)));
            let players: Box<dyn Players<Torques> + Send> =
                Box::new(TractionOptimalPlay::new(self.controller(), game.clone(), s.start.speed, policy));
            let players = disturbed(players);
            return Ok(ScenarioSimulation::Slip(Simulation::new(plant, players, engine, x0.to_array(), evader)));
        }
        let evader_guide = games.evader.as_ref().map(|v| guidance(s, v.clone()));
        let guide = games.classical.as_ref().map(|v| guidance(s, v.clone()));
        Ok(match (s.pursuer.kind, guide) {
            (kind, Some(g)) if kind.is_guided_slip() => {
                let (plant, x0) = self.plant();
                let speed = s.game.pursuer_speed;
                let players = if kind == PursuerKind::NearOptimal {
                    let pursuer = NearOptimalPursuer::new(self.controller(), s.pursuer.near_optimal, g, speed);
                    guided_players(s, pursuer, evader_guide.as_ref(), policy)
                } else {
                    guided_players(s, FeedbackPursuer::new(self.controller(), g, speed), evader_guide.as_ref(), policy)
                };
                ScenarioSimulation::Slip(Simulation::new(plant, disturbed(players), engine, x0.to_array(), evader))
            }
            (PursuerKind::Classical, Some(g)) => {
                let body = Unicycle { speed: s.game.pursuer_speed, min_radius: s.game.turn_radius };
                let st = &s.start;
                let x0 = [st.pursuer[0], st.pursuer[1], st.heading];
                let players = guided_players(s, ClassicalPursuer(g), evader_guide.as_ref(), policy);
                ScenarioSimulation::Kinematic(Simulation::new(body, players, engine, x0, evader))
            }
            (kind, guide) => {
                debug_assert!(kind == PursuerKind::OpenLoop, "every guided pursuer needs the game (needs_game)");
                let (plant, x0) = self.plant();
                let table = s.pursuer.schedule.clone().unwrap_or_default();
                let players: Box<dyn Players<Torques> + Send> = Box::new(Pair {
                    pursuer: OpenLoop { table },
                    evader: policy.unwrap_or_else(|| evader_policy(s, guide.as_ref())),
                });
                ScenarioSimulation::Slip(Simulation::new(plant, disturbed(players), engine, x0.to_array(), evader))
            }
        })
    }

    /// The scenario's own pursuer controller on the slip model, alone (no plant, no evader): what
    /// a front end calls as a baseline policy on measurements it got elsewhere (a Gymnasium
    /// environment's observation). The open-loop, feedback (Stage 2) and near-optimal (Stage 3)
    /// kinds; the classical pursuer drives a kinematic body and the traction-optimal one plays
    /// its own game with its evader, so they are refused.
    pub fn pursuer(&self, games: &GameSet) -> Result<Box<dyn Pursuer<Torques> + Send>, ScenarioError> {
        let s = self.scenario;
        let guide = || -> Result<Guidance, ScenarioError> {
            let v = match &games.classical {
                Some(v) => {
                    check_game(s, v)?;
                    v.clone()
                }
                None => solve_game(s)?,
            };
            Ok(guidance(s, v))
        };
        let speed = s.game.pursuer_speed;
        Ok(match s.pursuer.kind {
            PursuerKind::OpenLoop => Box::new(OpenLoop { table: s.pursuer.schedule.clone().unwrap_or_default() }),
            PursuerKind::Feedback => Box::new(FeedbackPursuer::new(self.controller(), guide()?, speed)),
            PursuerKind::NearOptimal => {
                Box::new(NearOptimalPursuer::new(self.controller(), s.pursuer.near_optimal, guide()?, speed))
            }
            kind => {
                return Err(ScenarioError {
                    key: "pursuer.kind".into(),
                    value: format!("\"{}\"", kind.name()),
                    allowed: "open-loop, feedback or near-optimal for a pursuer on its own (a slip-model controller)"
                        .into(),
                });
            }
        })
    }
}

/// The evader policy of a scenario (`guidance` must be given for the optimal evasion; without it
/// the optimal evader flees).
pub fn evader_policy(s: &Scenario, guidance: Option<&Guidance>) -> Box<dyn EvaderPolicy + Send> {
    match (s.evader.policy, guidance) {
        (EvaderPolicyKind::Flee, _) | (EvaderPolicyKind::Optimal, None) => Box::new(Flee),
        (EvaderPolicyKind::Fixed, _) => Box::new(FixedHeading(s.evader.heading)),
        (EvaderPolicyKind::Schedule, _) => match &s.evader.schedule {
            Some(schedule) => Box::new(schedule.clone()),
            None => Box::new(Flee),
        },
        (EvaderPolicyKind::Optimal, Some(g)) => Box::new(OptimalEvasion(g.clone())),
    }
}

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

/// Solves the scenario's classical game, the one its pursuer's guidance comes from (the
/// expensive part of guidance: share the result).
pub fn solve_game(s: &Scenario) -> Result<Arc<ValueFunction>, ScenarioError> {
    solve_game_with_progress(s, &mut |_| {})
}

/// [`solve_game`], reporting the solve's progress after every step of its tube.
pub fn solve_game_with_progress(
    s: &Scenario,
    progress: &mut dyn FnMut(&crate::game::Progress),
) -> Result<Arc<ValueFunction>, ScenarioError> {
    Ok(Arc::new(ValueFunction::solve_with_progress(&s.game_params(), &s.solver, progress)?))
}

/// Solves the game the scenario's optimal evader plays, when it is not the pursuer's
/// ([`Scenario::evader_needs_own_game`]); `None` otherwise.
pub fn solve_evader_game(s: &Scenario) -> Result<Option<Arc<ValueFunction>>, ScenarioError> {
    if !s.evader_needs_own_game() {
        return Ok(None);
    }
    Ok(Some(Arc::new(ValueFunction::solve(&s.evader_game_params(), &s.solver)?)))
}

/// Checks that a solved (or saved) game is the scenario's: the same game parameters and solver
/// settings. The error names the first key that differs, the game's value and the scenario's.
pub fn check_game(s: &Scenario, value: &ValueFunction) -> Result<(), ScenarioError> {
    let (g, w) = (s.game_params(), value.game);
    let (a, b) = (s.solver, value.settings);
    let differs = [
        ("game.pursuer_speed", w.pursuer_speed, g.pursuer_speed),
        ("evader.speed", w.evader_speed, g.evader_speed),
        ("game.capture_radius", w.capture_radius, g.capture_radius),
        ("game.turn_radius", w.turn_radius, g.turn_radius),
        ("solver.extent", b.extent, a.extent),
        ("solver.nodes", b.nodes as f64, a.nodes as f64),
        ("solver.t_max", b.t_max, a.t_max),
        ("solver.snapshot_interval", b.snapshot_interval, a.snapshot_interval),
        ("solver.sl_courant", b.sl_courant, a.sl_courant),
    ];
    match differs.iter().find(|d| d.1 != d.2) {
        None => Ok(()),
        Some((key, given, wanted)) => Err(ScenarioError {
            key: (*key).into(),
            value: format!("{wanted} (the given game was solved with {given})"),
            allowed: "the value the given game was solved with, or no given game".into(),
        }),
    }
}

/// The guidance of a scenario from its solved game.
pub fn guidance(s: &Scenario, value: Arc<ValueFunction>) -> Guidance {
    Guidance::new(value, s.strategy)
}

/// The scenario's start in the classical game's reduced coordinates (evader in the pursuer's
/// frame), m.
pub fn reduced_start(s: &Scenario) -> [f64; 2] {
    let pose = Pose { position: Point::new(s.start.pursuer[0], s.start.pursuer[1]), heading: s.start.heading };
    crate::game::reduced(&pose, Point::new(s.start.evader[0], s.start.evader[1]))
}

/// The value of the classical game at the scenario's start, `T(z0)`, s. Outside the solved
/// grid this is the edge's clamped value, not the game's: reports use [`game_value_at_start`].
pub fn value_at_start(s: &Scenario, value: &ValueFunction) -> f64 {
    value.value(reduced_start(s))
}

/// `T(z0)` when the start lies on the solved grid, else `None` (a value read beyond the grid
/// would be the edge's, and is never reported as the game's).
pub fn game_value_at_start(s: &Scenario, value: &ValueFunction) -> Option<f64> {
    let z = reduced_start(s);
    value.grid.contains(z).then(|| value.value(z))
}

/// The slip plant of a scenario, and its initial state.
pub fn slip_plant(s: &Scenario) -> (SlipPlant, RobotState) {
    let model = SlipRobot::new(s.robot, s.surface);
    let st = &s.start;
    let x0 = RobotState::rolling(st.pursuer[0], st.pursuer[1], st.heading, st.speed, s.robot.wheel_radius);
    (SlipPlant::new(model, s.pursuer.torque_limit), x0)
}

/// Solves the game under the traction limit the traction-optimal pursuer plays (variant A, the
/// controller's model's limits, the scenario's `traction_game` grid).
pub fn solve_traction_game(s: &Scenario) -> Result<Arc<TractionValue>, ScenarioError> {
    let limits = s.traction_limits(Variant::InstantTurn);
    Ok(Arc::new(TractionValue::solve(Variant::InstantTurn, &limits, &s.traction_game)?))
}

/// Checks that a saved game under the traction limit is one a scenario's traction-optimal
/// pursuer can play: either variant, for the limits its controller's model gives
/// ([`Scenario::traction_limits`]); the grid may be any. (The pursuer
/// plays variant A's yaw rate or variant B's yaw acceleration,
/// [`crate::control::traction_optimal`].) The error names the scenario key behind the first limit
/// that differs.
pub fn check_traction_game(s: &Scenario, game: &TractionValue) -> Result<(), ScenarioError> {
    if s.pursuer.kind != PursuerKind::TractionOptimal {
        return Err(ScenarioError {
            key: "pursuer.kind".into(),
            value: format!("\"{}\"", s.pursuer.kind.name()),
            allowed: "\"traction-optimal\" for a saved game under the traction limit".into(),
        });
    }
    let want = s.traction_limits(game.variant);
    let g = game.limits;
    // Each limit and the scenario keys it comes from.
    let checks: [(f64, f64, &str); 11] = [
        (g.top_speed, want.top_speed, "game.pursuer_speed"),
        // Each variant's least speed is a constant of the game: only a file of another version
        // differs.
        (g.min_speed, want.min_speed, "pursuer.kind"),
        (g.evader_speed, want.evader_speed, "evader.speed"),
        (g.capture_radius, want.capture_radius, "game.capture_radius"),
        (g.traction_accel, want.traction_accel, "surface.mu"),
        (g.wheel_force, want.wheel_force, "pursuer.torque_limit"),
        (g.max_yaw_rate, want.max_yaw_rate, "surface.mu"),
        (g.mass, want.mass, "robot.mass"),
        (g.yaw_inertia, want.yaw_inertia, "robot.yaw_inertia"),
        (g.half_track, want.half_track, "robot.half_track"),
        (g.axle_offset, want.axle_offset, "robot.axle_offset"),
    ];
    match checks.iter().find(|(a, b, _)| a.to_bits() != b.to_bits()) {
        None => Ok(()),
        Some((saved, wanted, key)) => Err(ScenarioError {
            key: (*key).into(),
            value: format!("a limit of {wanted} from the scenario (its controller's model)"),
            allowed: format!(
                "the saved game's {saved}: a game solved for this scenario's robot, surface and game keys"
            ),
        }),
    }
}

/// A guided pursuer against the scenario's evader: paired with the optimal evader of the same
/// game (one guidance look-up per sample), with the optimal evader of its own game, or with an
/// independent policy.
fn guided_players<I, P>(
    s: &Scenario,
    pursuer: P,
    evader_guide: Option<&Guidance>,
    evader: Option<Box<dyn EvaderPolicy + Send>>,
) -> Box<dyn Players<I> + Send>
where
    P: GuidedPursuer<I> + Pursuer<I> + Send + 'static,
    I: 'static,
{
    if let Some(evader) = evader {
        return Box::new(Pair { pursuer, evader });
    }
    match (s.evader.policy, evader_guide) {
        (EvaderPolicyKind::Optimal, Some(g)) => Box::new(Pair { pursuer, evader: OptimalEvasion(g.clone()) }),
        (EvaderPolicyKind::Optimal, None) => Box::new(OptimalPlay::new(pursuer)),
        _ => Box::new(Pair { pursuer, evader: evader_policy(s, None) }),
    }
}

/// The simulation of a validated scenario's slip-model pursuer (open loop, Stage 2 or 3).
pub type SlipSimulation = Simulation<SlipPlant, Box<dyn Players<Torques> + Send>>;
/// The simulation of a validated scenario's kinematic (Stage 1) pursuer.
pub type KinematicSimulation = Simulation<Unicycle, Box<dyn Players<f64> + Send>>;

/// A scenario's run, ready to be stepped: the slip plant or the classical game's unicycle.
// One value per run; the kinematic variant being smaller wastes under a kilobyte.
#[allow(clippy::large_enum_variant)]
pub enum ScenarioSimulation {
    /// A pursuer on the slip model, driven by wheel torques.
    Slip(SlipSimulation),
    /// The kinematic pursuer of the classical game, driven by its curvature.
    Kinematic(KinematicSimulation),
}

impl ScenarioSimulation {
    /// Steps until the end and returns the summary.
    pub fn run(&mut self, recorder: &mut dyn RowRecorder) -> RunSummary {
        self.run_recorded(&mut Rows(recorder))
    }

    /// Steps until the end keeping only a sweep's figures (the same as [`ScenarioSimulation::run`]
    /// with `stats` as its row recorder, without the rows).
    pub fn run_stats(&mut self, stats: &mut RunStats) -> RunSummary {
        self.run_recorded(stats)
    }

    /// Steps until the end with a recorder of either body's samples.
    fn run_recorded<R: Recorder<SlipRecord> + Recorder<UnicycleRecord>>(&mut self, recorder: &mut R) -> RunSummary {
        match self {
            Self::Slip(sim) => RunSummary::from(&sim.run(recorder)),
            Self::Kinematic(sim) => RunSummary::from(&sim.run(recorder)),
        }
    }

    /// Back to the scenario's start; the players forget the run.
    pub fn reset(&mut self) {
        match self {
            Self::Slip(sim) => sim.reset(),
            Self::Kinematic(sim) => sim.reset(),
        }
    }

    /// Whether the pursuer is the classical game's kinematic body (driven by a curvature)
    /// rather than the slip model (driven by torques).
    pub fn is_kinematic(&self) -> bool {
        matches!(self, Self::Kinematic(_))
    }

    /// Time, s.
    pub fn time(&self) -> f64 {
        match self {
            Self::Slip(sim) => sim.time(),
            Self::Kinematic(sim) => sim.time(),
        }
    }

    /// What the pursuer's sensors give now.
    pub fn measurement(&self) -> Measurement {
        match self {
            Self::Slip(sim) => sim.measurement(),
            Self::Kinematic(sim) => sim.measurement(),
        }
    }

    /// The evader's position, m.
    pub fn evader(&self) -> Point {
        match self {
            Self::Slip(sim) => sim.evader(),
            Self::Kinematic(sim) => sim.evader(),
        }
    }

    /// The distance between the pursuer and the evader, m.
    pub fn distance(&self) -> f64 {
        match self {
            Self::Slip(sim) => sim.distance(),
            Self::Kinematic(sim) => sim.distance(),
        }
    }

    /// One control period with inputs from outside for either body: `torques` drive a slip
    /// pursuer, `turn` (curvature, 1/m) the kinematic one, and `evader_heading` (rad, world
    /// frame) replaces the evader's policy; what is `None` is the scenario's own player's.
    /// Returns whether the run has ended, or the input the body does not take.
    pub fn step(&mut self, control: ExternalControl, recorder: &mut dyn RowRecorder) -> Result<bool, WrongInput> {
        let mut rows = Rows(recorder);
        let ExternalControl { torques, turn, evader_heading } = control;
        match self {
            Self::Slip(sim) => {
                if turn.is_some() {
                    return Err(WrongInput::TurnForSlip);
                }
                Ok(sim.step_with(Control { pursuer: torques, evader_heading }, &mut rows).is_some())
            }
            Self::Kinematic(sim) => {
                if torques.is_some() {
                    return Err(WrongInput::TorquesForKinematic);
                }
                Ok(sim.step_with(Control { pursuer: turn, evader_heading }, &mut rows).is_some())
            }
        }
    }

    /// The summary once the run has ended.
    pub fn summary(&self) -> Option<RunSummary> {
        match self {
            Self::Slip(sim) => sim.outcome().map(RunSummary::from),
            Self::Kinematic(sim) => sim.outcome().map(RunSummary::from),
        }
    }
}

/// Inputs from outside for one control period of a [`ScenarioSimulation`], for either body.
#[derive(Debug, Clone, Copy, Default, PartialEq)]
pub struct ExternalControl {
    /// The slip pursuer's wheel torques, N·m (clipped to the bound by the plant).
    pub torques: Option<Torques>,
    /// The kinematic pursuer's curvature, 1/m.
    pub turn: Option<f64>,
    /// The evader's heading, rad, world frame.
    pub evader_heading: Option<f64>,
}

/// An input the simulation's body does not take.
#[derive(Debug, Clone, Copy, PartialEq, Eq, thiserror::Error)]
pub enum WrongInput {
    /// A curvature for a slip pursuer.
    #[error("`turn` drives a kinematic pursuer; this one takes `torques`")]
    TurnForSlip,
    /// Torques for the kinematic pursuer.
    #[error("`torques` drive a slip-model pursuer; this one takes `turn`")]
    TorquesForKinematic,
}
