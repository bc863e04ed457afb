//! Turning a validated [`Scenario`] into a run: builds the plant, the pursuer and the evader,
//! and drives the engine.

use crate::control::feedback::IoController;
use crate::control::{ClassicalPursuer, FeedbackPursuer, NearOptimalPursuer, OpenLoop};
use crate::evader::{FixedHeading, Flee};
use crate::frame::{Point, Pose};
use crate::game::solver::ValueFunction;
use crate::guidance::{Guidance, GuidedPursuer, OptimalEvasion, OptimalPlay};
use crate::robot::{RobotState, SlipRobot, Torques};
use crate::scenario::{EvaderPolicyKind, PursuerKind, Scenario, ScenarioError};
use crate::sim::{
    Ending, EvaderPolicy, Outcome, Pair, Players, Pursuer, Recorder, RunResult, Sample, Simulation, SimulationSettings,
    SlipPlant, SlipRecord, Unicycle, UnicycleRecord,
};
use crate::trajectory::{RowRecorder, Rows, TrajectoryRow};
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
pub fn evader_policy(s: &Scenario, guidance: Option<&Guidance>) -> Box<dyn EvaderPolicy + Send> {
    match (s.evader.policy, guidance) {
        (EvaderPolicyKind::Flee, _) | (EvaderPolicyKind::Optimal, None) => Box::new(Flee),
        (EvaderPolicyKind::Fixed, _) => Box::new(FixedHeading(s.evader.heading)),
        (EvaderPolicyKind::Optimal, Some(g)) => Box::new(OptimalEvasion(g.clone())),
    }
}

/// Solves the scenario's classical game, the one its pursuer's guidance comes from (the
/// expensive part of guidance: share the result).
pub fn solve_game(s: &Scenario) -> Result<Arc<ValueFunction>, ScenarioError> {
    Ok(Arc::new(ValueFunction::solve(&s.game_params(), &s.solver)?))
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

/// What a run reports, beside its trajectory.
#[derive(Debug, Clone, Copy, PartialEq, serde::Serialize, serde::Deserialize)]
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

/// The slip plant of a scenario, and its initial state.
pub fn slip_plant(s: &Scenario) -> (SlipPlant, RobotState) {
    let model = SlipRobot::new(s.robot, s.surface);
    let st = &s.start;
    let x0 = RobotState::rolling(st.pursuer[0], st.pursuer[1], st.heading, st.speed, s.robot.wheel_radius);
    (SlipPlant::new(model, s.pursuer.torque_limit), x0)
}

/// The scenario's own pursuer controller on the slip model, alone (no plant, no evader): what a
/// front end calls as a baseline policy on measurements it got elsewhere (a Gymnasium
/// environment's observation). The open-loop, feedback (Stage 2) and near-optimal (Stage 3)
/// kinds; the classical pursuer drives a kinematic body and the traction-optimal one plays its
/// own game with its evader, so they are refused. `value` as in [`build_simulation`].
pub fn slip_pursuer(
    s: &Scenario,
    value: Option<Arc<ValueFunction>>,
) -> Result<Box<dyn crate::sim::Pursuer<Torques> + Send>, ScenarioError> {
    s.validate()?;
    let guide = |value: Option<Arc<ValueFunction>>| -> Result<Guidance, ScenarioError> {
        let v = match value {
            Some(v) => {
                check_game(s, &v)?;
                v
            }
            None => solve_game(s)?,
        };
        Ok(guidance(s, v))
    };
    let controller =
        IoController { model: s.controller_model(), gains: s.pursuer.gains, torque_limit: s.pursuer.torque_limit };
    let speed = s.game.pursuer_speed;
    Ok(match s.pursuer.kind {
        PursuerKind::OpenLoop => Box::new(OpenLoop { table: s.pursuer.schedule.clone().unwrap_or_default() }),
        PursuerKind::Feedback => Box::new(FeedbackPursuer::new(controller, guide(value)?, speed)),
        PursuerKind::NearOptimal => {
            Box::new(NearOptimalPursuer::new(controller, s.pursuer.near_optimal, guide(value)?, speed))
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

/// A guided pursuer against the scenario's evader: paired with the optimal evader of the same
/// game (one guidance look-up per sample), with the optimal evader of its own game, or with an
/// independent policy.
fn guided_players<I, P>(s: &Scenario, pursuer: P, evader_guide: Option<&Guidance>) -> Box<dyn Players<I> + Send>
where
    P: GuidedPursuer<I> + Pursuer<I> + Send + 'static,
    I: 'static,
{
    match (s.evader.policy, evader_guide) {
        (EvaderPolicyKind::Optimal, Some(g)) => Box::new(Pair { pursuer, evader: OptimalEvasion(g.clone()) }),
        (EvaderPolicyKind::Optimal, None) => Box::new(OptimalPlay::new(pursuer)),
        _ => Box::new(Pair { pursuer, evader: evader_policy(s, None) }),
    }
}

/// Solves the game under the traction limit the traction-optimal pursuer plays (variant A, the
/// controller's model's limits, [`TractionSettings::traction_optimal`](crate::game::traction::TractionSettings::traction_optimal)).
pub fn solve_traction_game(s: &Scenario) -> Result<Arc<crate::game::traction::TractionValue>, ScenarioError> {
    use crate::game::traction::{TractionValue, Variant};
    let limits = s.traction_limits(Variant::InstantTurn);
    Ok(Arc::new(TractionValue::solve(
        Variant::InstantTurn,
        &limits,
        &crate::game::traction::TractionSettings::traction_optimal(),
    )?))
}

/// Checks that a saved game under the traction limit is one a scenario's traction-optimal
/// pursuer can play: either variant, for the limits its controller's model gives
/// ([`Scenario::traction_limits`]); the grid may be any. (The pursuer
/// plays variant A's yaw rate or variant B's yaw acceleration,
/// [`crate::control::traction_optimal`].) The error names the scenario key behind the first limit
/// that differs.
pub fn check_traction_game(s: &Scenario, game: &crate::game::traction::TractionValue) -> Result<(), ScenarioError> {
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

/// [`record_streaming`] of a traction-optimal scenario with its game under the traction limit
/// given (a saved one: [`crate::game::traction::TractionValue::from_npz`]), checked by
/// [`check_traction_game`], instead of solved.
pub fn record_traction_streaming(
    scenario: Scenario,
    game: Arc<crate::game::traction::TractionValue>,
    sink: &mut dyn RowRecorder,
    keep: usize,
) -> Result<RecordedRun, ScenarioError> {
    check_traction_game(&scenario, &game)?;
    let sim = traction_optimal_simulation_with(&scenario, game)?;
    Ok(recorded(scenario, sim, None, sink, keep))
}

/// Runs a built simulation, streaming every row to `sink` and keeping about `keep` of them
/// ([`record_streaming`]).
fn recorded(
    scenario: Scenario,
    mut sim: ScenarioSimulation,
    value: Option<Arc<ValueFunction>>,
    sink: &mut dyn RowRecorder,
    keep: usize,
) -> RecordedRun {
    let mut thinned = crate::trajectory::Thinned::new(sink, keep);
    let summary = sim.run(&mut thinned);
    let samples = thinned.into_rows();
    let start = value.as_ref().and_then(|v| game_value_at_start(&scenario, v));
    let details = RunDetails::of(&samples, &summary, start);
    RecordedRun { scenario, samples, summary, details, value }
}

fn traction_optimal_simulation(s: &Scenario) -> Result<ScenarioSimulation, ScenarioError> {
    traction_optimal_simulation_with(s, solve_traction_game(s)?)
}

/// The traction-optimal pursuer's simulation with its game already solved (by
/// [`solve_traction_game`], or with other settings).
pub fn traction_optimal_simulation_with(
    s: &Scenario,
    game: Arc<crate::game::traction::TractionValue>,
) -> Result<ScenarioSimulation, ScenarioError> {
    s.validate()?;
    let (plant, x0) = slip_plant(s);
    let controller =
        IoController { model: s.controller_model(), gains: s.pursuer.gains, torque_limit: s.pursuer.torque_limit };
    let evader = (s.evader.policy != EvaderPolicyKind::Optimal).then(|| evader_policy(s, None));
    let players: Box<dyn Players<Torques> + Send> =
        Box::new(crate::control::traction_optimal::TractionOptimalPlay::new(controller, game, s.start.speed, evader));
    let target = Point::new(s.start.evader[0], s.start.evader[1]);
    Ok(ScenarioSimulation::Slip(Simulation::new(plant, players, settings(s), x0.to_array(), target)))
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

    /// The summary once the run has ended.
    pub fn summary(&self) -> Option<RunSummary> {
        match self {
            Self::Slip(sim) => sim.outcome().map(RunSummary::from),
            Self::Kinematic(sim) => sim.outcome().map(RunSummary::from),
        }
    }
}

/// Builds a scenario's run: validates it, solves its game if it needs one and `value` does not
/// give it (`value` must belong to the scenario), and puts the plant and the players together.
///
/// A run stepped from outside, with the evader's heading chosen by the caller (a learning agent,
/// say) and the Stage 3 pursuer deciding for itself:
///
/// ```
/// use chauffeur::run::{ScenarioSimulation, build_simulation};
/// use chauffeur::sim::Control;
/// let mut s = chauffeur::scenario::preset("near-optimal").unwrap();
/// s.solver.nodes = 101;
/// let ScenarioSimulation::Slip(mut sim) = build_simulation(&s, None).unwrap() else { unreachable!() };
/// let mut rows = Vec::new();
/// while sim.outcome().is_none() {
///     // Run along −y (away from the pursuer, which starts 1 m behind at (0, 1) heading +y).
///     let heading = Some(-std::f64::consts::FRAC_PI_2);
///     sim.step_with(Control { pursuer: None, evader_heading: heading }, &mut rows);
/// }
/// let m = sim.measurement(); // what the pursuer's sensors give, e.g. for an observation
/// assert_eq!(m.wheel_spin.map(|w| w.len()), Some(2));
/// assert!(sim.outcome().unwrap().capture_time().is_some());
/// ```
pub fn build_simulation(s: &Scenario, value: Option<Arc<ValueFunction>>) -> Result<ScenarioSimulation, ScenarioError> {
    build_simulation_with(s, value, None)
}

/// [`build_simulation`] with the game of an optimal evader that plays another game than the
/// pursuer's (`evader.game = "paper"` against a matched pursuer), solved here if not given.
pub fn build_simulation_with(
    s: &Scenario,
    value: Option<Arc<ValueFunction>>,
    evader_value: Option<Arc<ValueFunction>>,
) -> Result<ScenarioSimulation, ScenarioError> {
    s.validate()?;
    if s.pursuer.kind == PursuerKind::TractionOptimal {
        return traction_optimal_simulation(s);
    }
    let evader_guide = if s.evader_needs_own_game() {
        let v = match evader_value {
            Some(v) => {
                if v.game != s.evader_game_params() || v.settings != s.solver {
                    return Err(ScenarioError {
                        key: "evader.game".into(),
                        value: format!("{:?}", s.evader.game),
                        allowed: "an evader's game solved for the scenario's evader.game and solver keys".into(),
                    });
                }
                v
            }
            None => solve_evader_game(s)?.expect("the evader plays its own game"),
        };
        Some(guidance(s, v))
    } else {
        None
    };
    let evader = Point::new(s.start.evader[0], s.start.evader[1]);
    let guide = if s.needs_game() {
        let v = match value {
            Some(v) => {
                check_game(s, &v)?;
                v
            }
            None => solve_game(s)?,
        };
        Some(guidance(s, v))
    } else {
        None
    };
    let engine = settings(s);
    Ok(match (s.pursuer.kind, guide) {
        (PursuerKind::Feedback | PursuerKind::NearOptimal, Some(g)) => {
            let (plant, x0) = slip_plant(s);
            let controller = IoController {
                model: s.controller_model(),
                gains: s.pursuer.gains,
                torque_limit: s.pursuer.torque_limit,
            };
            let speed = s.game.pursuer_speed;
            let players = if s.pursuer.kind == PursuerKind::NearOptimal {
                guided_players(
                    s,
                    NearOptimalPursuer::new(controller, s.pursuer.near_optimal, g, speed),
                    evader_guide.as_ref(),
                )
            } else {
                guided_players(s, FeedbackPursuer::new(controller, g, speed), evader_guide.as_ref())
            };
            ScenarioSimulation::Slip(Simulation::new(plant, players, engine, x0.to_array(), evader))
        }
        (PursuerKind::Classical, Some(g)) => {
            let body = Unicycle { speed: s.game.pursuer_speed, min_radius: s.game.turn_radius };
            let st = &s.start;
            let x0 = [st.pursuer[0], st.pursuer[1], st.heading];
            let players = guided_players(s, ClassicalPursuer(g), evader_guide.as_ref());
            ScenarioSimulation::Kinematic(Simulation::new(body, players, engine, x0, evader))
        }
        (kind, guide) => {
            debug_assert!(kind == PursuerKind::OpenLoop, "every guided pursuer needs the game (needs_game)");
            let (plant, x0) = slip_plant(s);
            let table = s.pursuer.schedule.clone().unwrap_or_default();
            let players: Box<dyn Players<Torques> + Send> =
                Box::new(Pair { pursuer: OpenLoop { table }, evader: evader_policy(s, guide.as_ref()) });
            ScenarioSimulation::Slip(Simulation::new(plant, players, engine, x0.to_array(), evader))
        }
    })
}

/// Validates and runs a scenario, sending each control sample to `recorder`. The solved game
/// is taken from `value` when given (it must belong to the scenario), else solved here.
///
/// ```
/// use chauffeur::run::run_scenario;
/// use chauffeur::trajectory::{Columns, TrajectoryRow};
/// let mut s = chauffeur::scenario::preset("near-optimal").unwrap();
/// s.solver.nodes = 101; // a coarse game grid, for a quick example
/// let mut rows: Vec<TrajectoryRow> = Vec::new();
/// let summary = run_scenario(&s, None, &mut rows).unwrap();
/// assert!(summary.captured);
/// // The rows as columns, for numpy or plotting: the lateral traction never exceeds its peak
/// // μ·M·g = 0.3 · 17 kg · 9.81 m/s² by more than the Magic Formula's shape allows (none here).
/// let f3 = Columns::of(&rows).get("F3").unwrap().to_vec();
/// assert!(f3.iter().all(|f| f.abs() <= 0.3 * 17.0 * 9.81 + 1e-9));
/// ```
pub fn run_scenario(
    s: &Scenario,
    value: Option<Arc<ValueFunction>>,
    recorder: &mut dyn RowRecorder,
) -> Result<RunSummary, ScenarioError> {
    Ok(build_simulation(s, value)?.run(recorder))
}

/// [`run_scenario`] with the optimal evader's own game, where it plays another game than the
/// pursuer's ([`build_simulation_with`]).
pub fn run_scenario_with(
    s: &Scenario,
    value: Option<Arc<ValueFunction>>,
    evader_value: Option<Arc<ValueFunction>>,
    recorder: &mut dyn RowRecorder,
) -> Result<RunSummary, ScenarioError> {
    Ok(build_simulation_with(s, value, evader_value)?.run(recorder))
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
// [`TrajectoryRow`] per sample (2–3 % of a sweep's run, issue 16): what a sweep records by.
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
    pub turn_direction: Option<&'static str>,
}

/// A contiguous segment of a run.
#[derive(Debug, Clone, PartialEq, serde::Serialize)]
pub struct Phase {
    /// `straight` or `curve`.
    pub segment: &'static str,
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
        if out.last().is_none_or(|p| p.segment != seg.as_str()) {
            if let Some(p) = out.last_mut() {
                p.end = s.t;
            }
            out.push(Phase { segment: seg.as_str(), start: s.t, end });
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
        if let Some(i) = details.phases.iter().position(|p| p.segment == crate::sim::Segment::Curve.as_str()) {
            let p = &details.phases[i];
            details.turn_time = Some(p.end - p.start);
            let yaw = samples.iter().find(|s| s.t >= p.start).map(|s| s.curvature.unwrap_or(s.phidot));
            details.turn_direction = yaw.map(|k| if k > 0.0 { "left" } else { "right" });
            if i == 1 {
                details.straight_run_time = Some(details.phases[0].end - details.phases[0].start);
            }
        }
        details
    }
}

/// Runs a scenario keeping every row (its game solved here if it needs one and `value` does not
/// give it).
pub fn record(scenario: Scenario, value: Option<Arc<ValueFunction>>) -> Result<RecordedRun, ScenarioError> {
    record_streaming(scenario, value, &mut (), usize::MAX)
}

/// [`record`] for runs of any length in bounded memory: every row goes to `sink` (the program
/// streams them into `trajectory.csv`), and the run keeps at most about `keep` of them
/// ([`crate::trajectory::Thinned`]: the details are exact; figures see a thinned trajectory).
/// With `keep` at least the run's rows, `samples` are all the rows, as [`record`] gives
/// (`usize::MAX`: never thinned).
pub fn record_streaming(
    scenario: Scenario,
    value: Option<Arc<ValueFunction>>,
    sink: &mut dyn RowRecorder,
    keep: usize,
) -> Result<RecordedRun, ScenarioError> {
    let value = match (scenario.needs_game(), value) {
        (true, None) => Some(solve_game(&scenario)?),
        (_, v) => v,
    };
    let sim = build_simulation(&scenario, value.clone())?;
    Ok(recorded(scenario, sim, value, sink, keep))
}

/// The same start and game with another pursuer, for comparison (the Stage 1 counterpart plays
/// against the optimal evader, as in the classical game). `None` for a run without a game.
pub fn counterpart(run: &RecordedRun, kind: PursuerKind) -> Result<Option<RecordedRun>, ScenarioError> {
    let Some(value) = run.value.clone() else { return Ok(None) };
    let mut s = run.scenario.clone();
    s.pursuer.kind = kind;
    if kind == PursuerKind::Classical {
        // Stage 1 plays the classical game of `game.turn_radius` against its optimal evader.
        s.evader.policy = EvaderPolicyKind::Optimal;
        s.pursuer.guidance = crate::scenario::GuidanceGame::Paper;
        s.evader.game = crate::scenario::EvaderGame::Faced;
    }
    let value = check_game(&s, &value).is_ok().then_some(value);
    // A comparison for figures: a short run keeps every row, a long one a bounded set.
    record_streaming(s, value, &mut (), FIGURE_ROWS).map(Some)
}

/// The most rows a run kept for figures holds ([`record_streaming`]; its file has them all).
pub const FIGURE_ROWS: usize = 50_000;

/// The runs a run's figures compare with: Stage 1 for a slipping pursuer's paths, Stage 2 for
/// Stage 3's traction and slip figures. Computed once by whoever orchestrates.
#[derive(Debug, Clone, Default)]
pub struct Counterparts {
    /// The Stage 1 (kinematic, optimal) run from the same start.
    pub classical: Option<RecordedRun>,
    /// The Stage 2 run from the same start (for a Stage 3 run).
    pub feedback: Option<RecordedRun>,
}

impl Counterparts {
    /// The counterparts a run's figures need, computed.
    pub fn of(run: &RecordedRun) -> Result<Self, ScenarioError> {
        let kind = run.scenario.pursuer.kind;
        let slipping = kind.is_guided_slip();
        Ok(Self {
            classical: if slipping { counterpart(run, PursuerKind::Classical)? } else { None },
            feedback: if kind == PursuerKind::NearOptimal { counterpart(run, PursuerKind::Feedback)? } else { None },
        })
    }
}
