//! Running a scenario: its [`Plan`] built, its games solved or given, the run stepped to the end
//! with its rows streamed or kept, and the comparison runs its figures need.

use crate::game::solver::ValueFunction;
use crate::game::traction::TractionValue;
use crate::plan::{GameSet, Plan, ScenarioSimulation, game_value_at_start};
use crate::recording::{RecordedRun, RunDetails};
use crate::robot::Torques;
use crate::scenario::{EvaderPolicyKind, PursuerKind, Scenario, ScenarioError};
use crate::sim::RunSummary;
use crate::trajectory::RowRecorder;
use std::sync::Arc;

/// Builds a scenario's run ([`Plan::simulation`]): validates it, solves its games if it needs
/// them and `value` does not give the classical one (`value` must belong to the scenario).
///
/// A run stepped from outside, with the evader's heading chosen by the caller (a learning agent,
/// say) and the Stage 3 pursuer deciding for itself:
///
/// ```
/// use chauffeur::plan::ScenarioSimulation;
/// use chauffeur::run::build_simulation;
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
    Plan::new(s)?.simulation(&GameSet { classical: value, evader: evader_value, traction: None })
}

/// The traction-optimal pursuer's simulation with its game already solved (by
/// [`crate::plan::solve_traction_game`], or with other settings: it is checked against the
/// scenario, [`crate::plan::check_traction_game`]).
pub fn traction_optimal_simulation_with(
    s: &Scenario,
    game: Arc<TractionValue>,
) -> Result<ScenarioSimulation, ScenarioError> {
    let plan = Plan::new(s)?;
    let games = plan.games(GameSet { traction: Some(game), ..GameSet::default() })?;
    plan.simulation(&games)
}

/// The scenario's own pursuer controller on the slip model, alone ([`Plan::pursuer`]).
pub fn slip_pursuer(
    s: &Scenario,
    value: Option<Arc<ValueFunction>>,
) -> Result<Box<dyn crate::sim::Pursuer<Torques> + Send>, ScenarioError> {
    Plan::new(s)?.pursuer(&GameSet { classical: value, ..GameSet::default() })
}

/// [`record_streaming`] of a traction-optimal scenario with its game under the traction limit
/// given (a saved one: [`crate::game::traction::TractionValue::from_npz`]), checked by
/// [`crate::plan::check_traction_game`], instead of solved.
pub fn record_traction_streaming(
    scenario: Scenario,
    game: Arc<crate::game::traction::TractionValue>,
    sink: &mut dyn RowRecorder,
    keep: usize,
) -> Result<RecordedRun, ScenarioError> {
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
    record_streaming_with(scenario, GameSet { classical: value, ..GameSet::default() }, sink, keep)
}

/// [`record_streaming`] with any of the run's games given (each checked against the scenario,
/// each missing one solved): a run after another that solved them, such as an adversary's
/// worst case.
pub fn record_streaming_with(
    scenario: Scenario,
    given: GameSet,
    sink: &mut dyn RowRecorder,
    keep: usize,
) -> Result<RecordedRun, ScenarioError> {
    let plan = Plan::new(&scenario)?;
    let value = given.classical.clone();
    let games = plan.games(given)?;
    let sim = plan.simulation(&games)?;
    // A game given to a run that does not play it is still the run's reference (its value at
    // the start is reported).
    let value = games.classical.or(value);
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
    let value = crate::plan::check_game(&s, &value).is_ok().then_some(value);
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
