//! The paper's reproduction as plain data: the three stages (each run once), Table I, the game's
//! value at the start with its error estimate, the sensitivity study over surfaces and model
//! mismatch, Stage 3 across surfaces (traction or torque bound), a step-halving check, and the
//! few extra runs the report's account of the differences rests on. The program writes the files,
//! figures and report from this; every number it prints comes from here.
//!
//! All runs go in parallel on the current rayon pool and share one solved game.

use crate::game::Progress;
use crate::game::richardson::RichardsonEstimate;
use crate::game::solver::ValueFunction;
use crate::plan::GameSet;
use crate::recording::{RecordedRun, RunStats};
use crate::run::{Counterparts, record, run_scenario};
use crate::scenario::{PursuerKind, Scenario, ScenarioError, preset};
use rayon::prelude::*;
use std::sync::Arc;

/// The paper's three stages, each reproduced by the preset of its name.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Hash, PartialOrd, Ord, serde::Serialize)]
#[serde(rename_all = "kebab-case")]
pub enum Stage {
    /// Stage 1: the classical game with the kinematic pursuer (Table I's 8.7 s).
    Classical,
    /// Stage 2: the input–output linearizing pursuer on the slip plant (10.12 s).
    Feedback,
    /// Stage 3: the near-optimal pursuer (6.8 s).
    NearOptimal,
}

impl Stage {
    /// The stages in the paper's order.
    pub const ALL: [Stage; 3] = [Stage::Classical, Stage::Feedback, Stage::NearOptimal];

    /// The preset that reproduces it (also its serialized name).
    pub fn preset(self) -> &'static str {
        match self {
            Self::Classical => "classical",
            Self::Feedback => "feedback",
            Self::NearOptimal => "near-optimal",
        }
    }

    /// The paper's name of the problem (Table I).
    pub fn problem(self) -> &'static str {
        match self {
            Self::Classical => "Classical P-E with kinematics",
            Self::Feedback => "Feedback control-based P-E",
            Self::NearOptimal => "Near-optimal P-E",
        }
    }

    /// The paper's capture time (Table I), s.
    pub fn paper_time(self) -> f64 {
        match self {
            Self::Classical => 8.7,
            Self::Feedback => 10.12,
            Self::NearOptimal => 6.8,
        }
    }

    /// Its place in [`Stage::ALL`] (0 for Stage 1).
    pub fn index(self) -> usize {
        self as usize
    }

    /// Its scenario: the preset.
    pub fn scenario(self) -> Scenario {
        preset(self.preset()).expect("the stage presets exist")
    }
}

/// The surfaces of the sensitivity study, μ.
pub const SURFACES: [f64; 5] = [0.2, 0.3, 0.5, 0.7, 1.0];

/// The controller model's μ as a multiple of the plant's in the mismatch columns.
pub const MODEL_MISMATCH: [f64; 2] = [0.8, 1.2];

/// The paper's own Stage 3 gains, which the report compares with ours: `λ` (1/s) and `α` (N).
pub const PAPER_LAMBDA_ALPHA: (f64, f64) = (0.5, 0.5);

/// A row of Table I.
#[derive(Debug, Clone, PartialEq, serde::Serialize)]
pub struct TableRow {
    /// The paper's name of the problem.
    pub problem: &'static str,
    /// The stage (serialized as the name of its preset).
    #[serde(rename = "preset")]
    pub stage: Stage,
    /// The paper's capture time, s.
    pub paper: f64,
    /// Ours, s (`None`: not captured).
    pub ours: Option<f64>,
}

/// What a sensitivity run varies.
#[derive(Debug, Clone, Copy, PartialEq, serde::Serialize)]
pub enum Variant {
    /// The plant (and the controller's model) on this μ.
    Surface(f64),
    /// The plant on the base μ, the controller's model on this multiple of it.
    ModelMu(f64),
}

/// One run of the sensitivity study.
#[derive(Debug, Clone, PartialEq, serde::Serialize)]
pub struct SensitivityRun {
    /// The stage's preset.
    pub preset: &'static str,
    /// What is varied.
    pub variant: Variant,
    /// Capture time, s.
    pub capture_time: Option<f64>,
    /// Largest `|F3|` over the plant's lateral peak.
    pub peak_traction_ratio: f64,
    /// Time with a torque at its bound, s.
    pub saturation_time: f64,
}

/// A stage's capture time at the default steps and with the plant step and the control period
/// both halved.
#[derive(Debug, Clone, PartialEq, serde::Serialize)]
pub struct StepCheck {
    /// The stage (serialized as the name of its preset).
    #[serde(rename = "preset")]
    pub stage: Stage,
    /// At the default steps, s.
    pub default_steps: Option<f64>,
    /// With both steps halved, s.
    pub halved_steps: Option<f64>,
}

/// The preset that goes beyond the paper: Stage 3 guided by the game of the turn it can make.
pub const BEYOND: &str = "traction-aware";

/// Nodes a side of the matched games in the beyond-the-paper sensitivity row (one game per
/// surface and per model belief): the presets' 401², because the pursuer's capture time depends
/// on its guidance's grid (5.23 s with 201² on μ = 0.3 against 5.16 s with 401²), so that the
/// row agrees with Table I's. It costs `reproduce` about 12 s.
pub const BEYOND_SENSITIVITY_NODES: usize = 401;

/// One run of the traction-aware pursuer with the value of its matched game.
#[derive(Debug, Clone, PartialEq, serde::Serialize)]
pub struct BeyondRun {
    /// What is varied.
    pub variant: Variant,
    /// The matched game's turning radius (from the controller's belief), m.
    pub turn_radius: f64,
    /// The matched game's value at the start, `T_R(start)`, s.
    pub game_value: f64,
    /// Capture time, s.
    pub capture_time: Option<f64>,
    /// Largest `|F3|` over the plant's lateral peak.
    pub peak_traction_ratio: f64,
    /// Least forward speed of the run, m/s.
    pub least_speed: f64,
    /// On [`SURFACES`] (not the model-belief rows): the games of a pursuer that keeps its speed
    /// within the run's, [`top_speed_games`].
    pub top_speed: Option<TopSpeedGames>,
}

/// The two games under the traction limit for a pursuer whose speed stays within
/// `[least_speed, v_max]` ([`top_speed_games`]), each with its three-grid estimate at the start.
#[derive(Debug, Clone, PartialEq, serde::Serialize)]
pub struct TopSpeedGames {
    /// The speed band's lower end, m/s.
    pub least_speed: f64,
    /// Variant A on the band: the yaw rate chosen instantly (the matched game's pursuer, on this
    /// grid), s.
    pub instant_turn: RichardsonEstimate,
    /// Variant B on the band: the yaw rate built up by the wheels against the lateral force's
    /// moment, s.
    pub wheel_forces: RichardsonEstimate,
}

/// Speed nodes of [`top_speed_games`] over their speed band: 5, so that the coarsest of the three
/// Richardson grids keeps 2.
pub const TOP_SPEED_NODES: usize = 5;

/// [`top_speed_games`]' plane: half-width (m) and nodes a side. A pursuer that cannot slow down
/// loops wide (on μ = 0.2 the ±5 m plane of the braking game leaves the start uncaptured within
/// its horizon), so the classical game's ±8 m, with 135 nodes (the standard preset's spacing,
/// 0.12 m).
pub const TOP_SPEED_PLANE: (f64, usize) = (8.0, 135);

/// What the yaw-rate build-up under the torque bound costs a pursuer that, like the traction-aware
/// one, keeps within a band of speeds below its top speed (it slows only into curves, to 0.85 of
/// it at most): variants A and B of the game under the traction limit
/// ([`crate::game::traction`]) for the scenario's robot, its controller's model of the surface
/// and its torque bound, with the speed confined to `[least_speed, v_max]` (widened to
/// `[0.99·v_max, v_max]` when the run never slows below that), on the same grid. A is the matched
/// game's instant turn on that band; B builds the yaw rate up, but without slip-angle dynamics (its
/// lateral force follows the turn at once), so it is the pursuer's reference, not a strict bound.
pub fn top_speed_games(s: &Scenario, least_speed: f64) -> Result<TopSpeedGames, ScenarioError> {
    top_speed_games_with_progress(s, least_speed, &mut |_, _| {})
}

/// [`top_speed_games`], telling `progress` which of the two games it is solving (0: variant A,
/// 1: variant B) and how far its finest grid's solve has come.
pub fn top_speed_games_with_progress(
    s: &Scenario,
    least_speed: f64,
    progress: &mut dyn FnMut(usize, &Progress),
) -> Result<TopSpeedGames, ScenarioError> {
    use crate::game::traction::{TractionAccuracy, TractionSettings, TractionValue, Variant as Game};
    let z = crate::plan::reduced_start(s);
    let band_low = least_speed.clamp(0.0, 0.99 * s.game.pursuer_speed);
    let mut one = |game: Game| -> Result<RichardsonEstimate, ScenarioError> {
        let which = usize::from(game == Game::WheelForces);
        let mut limits = s.traction_limits(game);
        limits.min_speed = band_low;
        let (extent, nodes) = TOP_SPEED_PLANE;
        let settings = TractionSettings {
            extent,
            nodes,
            speed_nodes: TOP_SPEED_NODES,
            ..TractionSettings::preset(game, TractionAccuracy::Standard)
        };
        let v = TractionValue::solve_with_progress(game, &limits, &settings, &mut |p| progress(which, p))?;
        let speed = s.start.speed.clamp(limits.min_speed, limits.top_speed);
        Ok(v.richardson_at(z, speed, 0.0)?)
    };
    Ok(TopSpeedGames {
        least_speed: band_low,
        instant_turn: one(Game::InstantTurn)?,
        wheel_forces: one(Game::WheelForces)?,
    })
}

/// The traction-aware pursuer ([`BEYOND`]): its run on the base surface (with every row, on the
/// presets' grid) and its sensitivity row.
#[derive(Debug, Clone)]
pub struct Beyond {
    /// The run on the base surface.
    pub run: RecordedRun,
    /// Its matched game's turning radius, m.
    pub turn_radius: f64,
    /// `T_R(start)` on the presets' grid, s.
    pub game_value: f64,
    /// Over [`SURFACES`] and [`MODEL_MISMATCH`], on [`BEYOND_SENSITIVITY_NODES`]² games.
    pub sensitivity: Vec<BeyondRun>,
}

/// The optimum under the traction limit on one surface: variants A's and B's `T*` at
/// the paper's start, at the start speed, with their three-grid estimates.
#[derive(Debug, Clone, PartialEq, serde::Serialize)]
pub struct OptimumRow {
    /// The surface's μ (plant and the controller's model).
    pub mu: f64,
    /// `T*` (variant A, [`OPTIMUM_ACCURACY`] grid and two coarser), s.
    pub value: RichardsonEstimate,
    /// `T*` of variant B (the yaw rate a state, built up by the wheel forces;
    /// [`OPTIMUM_B_ACCURACY`] grid and two coarser) at the start's speed and zero yaw rate, s.
    pub wheel_forces: RichardsonEstimate,
    /// The least speed of the optimal play from the start, m/s (it brakes to turn).
    pub least_speed: f64,
    /// The `traction-optimal` pursuer's capture time on the slip plant from the same start, s.
    pub pursuer_capture: Option<f64>,
}

/// The grid of variant A in `reproduce` (85² × 33 speeds, about 3 s a surface; on μ = 0.3 its
/// value is within 1.5 % of the standard grid's).
pub const OPTIMUM_ACCURACY: crate::game::traction::TractionAccuracy = crate::game::traction::TractionAccuracy::Coarse;

/// The grid of variant B in `reproduce` (the standard preset, 85² × 17 × 17 at Courant number 3,
/// about 14 s a surface on 2 cores; on μ = 0.3 its value, 3.631 s, is 5 % above the fine grid's
/// extrapolated 3.46 s, and its three-grid estimate, ±0.13 s, says so).
pub const OPTIMUM_B_ACCURACY: crate::game::traction::TractionAccuracy =
    crate::game::traction::TractionAccuracy::Standard;

/// The pursuers of the worst-case table, by preset, all from the paper's start on the base
/// surface.
pub const WORST_CASE_PURSUERS: [&str; 5] =
    ["classical", "feedback", "near-optimal", "traction-aware", "traction-optimal"];

/// The adversary's runs per pursuer in `reproduce`: a quarter of `chauffeur challenge`'s default
/// 2 000, to keep the reproduction's time (about 40 s for the five pursuers on 2 cores); a longer
/// search finds later captures (Stage 3 on μ = 0.3: 7.618 s in 500 runs, 7.772 s in 2 000).
pub const WORST_CASE_BUDGET: usize = 500;

/// One pursuer against the evader's best response ([`crate::adversary`]).
#[derive(Debug, Clone, PartialEq, serde::Serialize)]
pub struct WorstCaseRow {
    /// The pursuer's preset.
    pub preset: &'static str,
    /// Its capture against its own game's evader (the time the other tables report), s.
    pub own: Option<f64>,
    /// Against flight, s.
    pub flee: Option<f64>,
    /// The latest capture the adversary found, s (`None`: an escape).
    pub worst: Option<f64>,
    /// The evader that made it.
    pub by: String,
    /// The adversary's runs.
    pub evaluations: usize,
}

/// Everything `chauffeur reproduce` reports.
#[derive(Debug, Clone)]
pub struct Reproduction {
    /// The classical game, shared by every run.
    pub value: Arc<ValueFunction>,
    /// The three stages, in [`Stage::ALL`] order, with every row.
    pub stages: Vec<RecordedRun>,
    /// Table I.
    pub table: Vec<TableRow>,
    /// `T` at the paper's start on this grid and two coarser ones, extrapolated.
    pub game_value: RichardsonEstimate,
    /// The sensitivity runs.
    pub sensitivity: Vec<SensitivityRun>,
    /// The base surface's μ (the plant's in the mismatch runs).
    pub base_mu: f64,
    /// The stages with both steps halved.
    pub step_check: Vec<StepCheck>,
    /// Stage 2 started from rest instead of the desired speed, capture time, s.
    pub feedback_from_rest: Option<f64>,
    /// Stage 3 with the paper's `λ` and `α` ([`PAPER_LAMBDA_ALPHA`]), capture time, s.
    pub near_optimal_paper_gains: Option<f64>,
    /// Beyond the paper: the traction-aware pursuer.
    pub beyond: Beyond,
    /// Beyond the paper: the optimum under the traction limit on each of [`SURFACES`].
    pub optimum: Vec<OptimumRow>,
    /// Beyond the paper: each of [`WORST_CASE_PURSUERS`] against the evader's best response on
    /// the base surface.
    pub worst_case: Vec<WorstCaseRow>,
    /// Beyond the paper: each of [`ROBUSTNESS_PURSUERS`] against its own evader under each of
    /// [`robustness_disturbances`].
    pub robustness: Vec<RobustnessRow>,
}

impl Reproduction {
    /// A stage's run.
    pub fn stage(&self, stage: Stage) -> &RecordedRun {
        &self.stages[stage.index()]
    }

    /// The counterparts of a stage's figures, from the stages themselves (no run is repeated):
    /// Stage 1 for the slipping pursuers, Stage 2 for Stage 3.
    pub fn counterparts(&self, stage: Stage) -> Counterparts {
        Counterparts {
            classical: (stage != Stage::Classical).then(|| self.stage(Stage::Classical).clone()),
            feedback: (stage == Stage::NearOptimal).then(|| self.stage(Stage::Feedback).clone()),
        }
    }

    /// A stage's sensitivity entry.
    pub fn sensitivity(&self, stage: Stage, variant: Variant) -> Option<&SensitivityRun> {
        self.sensitivity.iter().find(|r| r.preset == stage.preset() && r.variant == variant)
    }

    /// The reproduction's numbers as one record: what the Python package's `reproduce()` returns
    /// and `chauffeur reproduce` writes as `reproduction.json`, so that the two carry the same
    /// data by construction.
    pub fn data(&self) -> ReproductionData<'_> {
        ReproductionData {
            table: &self.table,
            game_value: &self.game_value,
            sensitivity: &self.sensitivity,
            base_mu: self.base_mu,
            optimum: &self.optimum,
            beyond: &self.beyond.sensitivity,
            worst_case: &self.worst_case,
            robustness: &self.robustness,
        }
    }
}

/// [`Reproduction::data`]: the tables of the reproduction without its runs' rows.
#[derive(Debug, Clone, Copy, serde::Serialize)]
pub struct ReproductionData<'a> {
    /// Table I.
    pub table: &'a [TableRow],
    /// `T` at the paper's start on three grids, extrapolated.
    pub game_value: &'a RichardsonEstimate,
    /// The sensitivity runs.
    pub sensitivity: &'a [SensitivityRun],
    /// The base surface's μ.
    pub base_mu: f64,
    /// The optimum under the traction limit per surface.
    pub optimum: &'a [OptimumRow],
    /// The traction-aware pursuer per surface and belief.
    pub beyond: &'a [BeyondRun],
    /// Each pursuer against the evader's best response.
    pub worst_case: &'a [WorstCaseRow],
    /// Each slip pursuer under each disturbance.
    pub robustness: &'a [RobustnessRow],
}

/// The count of a part's finished items, told to `pace` as each finishes: what a parallel job
/// calls when it is done.
fn job_done<'a>(
    finished: &'a std::sync::atomic::AtomicUsize,
    total: usize,
    part: &'static str,
    pace: &'a (dyn Fn(&Pace) + Sync),
) -> impl Fn() + 'a {
    move || {
        let done = finished.fetch_add(1, std::sync::atomic::Ordering::Relaxed) + 1;
        pace(&Pace { part, done, total, solve: None });
    }
}

/// The stage presets as scenarios.
pub fn stage_scenarios() -> Vec<Scenario> {
    Stage::ALL.map(Stage::scenario).to_vec()
}

/// What the reproduction is doing, for a progress display ([`reproduce_with_pace`]).
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Pace {
    /// The part under way: `"runs"` (the stages, the sensitivity, step-halving and comparison
    /// runs), `"traction-aware"` (its matched games and runs), `"top-speed games"` (the games
    /// on its speed band, two per surface), `"optimum"` (the games under the
    /// traction limit, two per surface), `"robustness"` (the slip pursuers under disturbances)
    /// or `"worst case"` (the pursuers against the adversary).
    pub part: &'static str,
    /// Items of the part done.
    pub done: usize,
    /// Items of the part.
    pub total: usize,
    /// The game being solved within the part, and how far it has come.
    pub solve: Option<Progress>,
}

/// Runs the reproduction with the presets' solved game (`value` must be their game).
pub fn reproduce(value: Arc<ValueFunction>) -> Result<Reproduction, ScenarioError> {
    reproduce_with_pace(value, &|_| {})
}

/// [`reproduce`], telling `pace` what it is doing (called from the worker threads: after each
/// run, and after each step of a game's solve).
pub fn reproduce_with_pace(
    value: Arc<ValueFunction>,
    pace: &(dyn Fn(&Pace) + Sync),
) -> Result<Reproduction, ScenarioError> {
    let scenarios = stage_scenarios();
    for s in &scenarios {
        crate::plan::check_game(s, &value)?;
    }
    let base_mu = scenarios[0].surface.mu;
    // Every run of the reproduction, as one parallel batch: the stages with rows, the rest
    // without.
    enum Job {
        Stage(Scenario),
        Sensitivity(&'static str, Variant, Scenario),
        Halved(Stage, Scenario),
        FromRest(Scenario),
        PaperGains(Scenario),
    }
    let mut jobs: Vec<Job> = scenarios.iter().cloned().map(Job::Stage).collect();
    for (stage, base) in Stage::ALL.into_iter().zip(&scenarios) {
        let name = stage.preset();
        for mu in SURFACES {
            let mut s = base.clone();
            s.surface.mu = mu;
            jobs.push(Job::Sensitivity(name, Variant::Surface(mu), s));
        }
        if base.pursuer.kind != PursuerKind::Classical {
            for m in MODEL_MISMATCH {
                let mut s = base.clone();
                let mut surface = s.surface;
                surface.mu = base.surface.mu * m;
                s.pursuer.model.surface = Some(surface);
                jobs.push(Job::Sensitivity(name, Variant::ModelMu(m), s));
            }
        }
        let mut halved = base.clone();
        halved.numerics.control_period *= 0.5;
        halved.numerics.plant_step *= 0.5;
        jobs.push(Job::Halved(stage, halved));
    }
    let mut rest = scenarios[Stage::Feedback.index()].clone();
    rest.start.speed = 0.0;
    jobs.push(Job::FromRest(rest));
    let mut paper = scenarios[Stage::NearOptimal.index()].clone();
    (paper.pursuer.near_optimal.lambda, paper.pursuer.near_optimal.alpha) =
        (PAPER_LAMBDA_ALPHA.0, Some(PAPER_LAMBDA_ALPHA.1));
    jobs.push(Job::PaperGains(paper));

    enum Done {
        Stage(Box<RecordedRun>),
        Sensitivity(SensitivityRun),
        Halved(Stage, Option<f64>),
        FromRest(Option<f64>),
        PaperGains(Option<f64>),
    }
    let capture = |s: &Scenario| -> Result<Option<f64>, ScenarioError> {
        Ok(run_scenario(s, Some(value.clone()), &mut ())?.capture_time)
    };
    let total = jobs.len();
    let finished = std::sync::atomic::AtomicUsize::new(0);
    pace(&Pace { part: "runs", done: 0, total, solve: None });
    let done: Vec<Done> = jobs
        .into_par_iter()
        .map(|job| {
            let done = job_done(&finished, total, "runs", pace);
            Ok(match job {
                Job::Stage(s) => Done::Stage(Box::new(record(s, Some(value.clone()))?)),
                Job::Sensitivity(preset, variant, s) => {
                    let mut stats = RunStats::for_scenario(&s);
                    let r = run_scenario(&s, Some(value.clone()), &mut stats)?;
                    Done::Sensitivity(SensitivityRun {
                        preset,
                        variant,
                        capture_time: r.capture_time,
                        peak_traction_ratio: stats.peak_traction_ratio,
                        saturation_time: stats.saturation_time,
                    })
                }
                Job::Halved(stage, s) => Done::Halved(stage, capture(&s)?),
                Job::FromRest(s) => Done::FromRest(capture(&s)?),
                Job::PaperGains(s) => Done::PaperGains(capture(&s)?),
            })
            .inspect(|_| done())
        })
        .collect::<Result<_, ScenarioError>>()?;
    let game_value = value.richardson_at(crate::plan::reduced_start(&scenarios[0])).map_err(ScenarioError::from)?;
    let beyond = beyond(&scenarios[Stage::NearOptimal.index()], pace)?;
    let (optimum, base_games) = optimum(&scenarios[Stage::NearOptimal.index()], pace)?;
    let (worst_case, robustness) = match base_games {
        Some((a, b)) => {
            let stage3 = &scenarios[Stage::NearOptimal.index()];
            let robustness = robustness(stage3, &value, a.clone(), b.clone(), pace)?;
            (worst_cases(stage3, &value, a, b, pace)?, robustness)
        }
        None => (Vec::new(), Vec::new()),
    };
    let mut out = Reproduction {
        value,
        stages: Vec::new(),
        table: Vec::new(),
        game_value,
        sensitivity: Vec::new(),
        base_mu,
        step_check: Vec::new(),
        feedback_from_rest: None,
        near_optimal_paper_gains: None,
        beyond,
        optimum,
        worst_case,
        robustness,
    };
    let mut halved = Vec::new();
    // The stages' jobs come first and in Stage::ALL order, and the parallel map keeps the order.
    for d in done {
        match d {
            Done::Stage(r) => out.stages.push(*r),
            Done::Sensitivity(r) => out.sensitivity.push(r),
            Done::Halved(p, t) => halved.push((p, t)),
            Done::FromRest(t) => out.feedback_from_rest = t,
            Done::PaperGains(t) => out.near_optimal_paper_gains = t,
        }
    }
    debug_assert_eq!(out.stages.len(), Stage::ALL.len(), "one run per stage, in Stage::ALL order");
    let times = Stage::ALL.map(|stage| out.stage(stage).summary.capture_time);
    let ours = |stage: Stage| times[stage.index()];
    out.table = Stage::ALL
        .map(|stage| TableRow { problem: stage.problem(), stage, paper: stage.paper_time(), ours: ours(stage) })
        .to_vec();
    out.step_check = halved
        .into_iter()
        .map(|(stage, halved_steps)| StepCheck { stage, default_steps: ours(stage), halved_steps })
        .collect();
    Ok(out)
}

/// Variants A's and B's optimum from Stage 3's start on each surface (the solver runs its rows
/// in parallel; the surfaces one after another).
/// Variant A's and B's solved games on one surface.
type TractionPair = (Arc<crate::game::traction::TractionValue>, Arc<crate::game::traction::TractionValue>);

/// The optimum table, and the base surface's two games (the adversary's candidates there).
fn optimum(
    stage3: &Scenario,
    pace: &(dyn Fn(&Pace) + Sync),
) -> Result<(Vec<OptimumRow>, Option<TractionPair>), ScenarioError> {
    use crate::game::traction::{TractionSettings, TractionValue, Variant as Game};
    let z = crate::plan::reduced_start(stage3);
    let total = 2 * SURFACES.len();
    let at = |done: usize| move |p: &Progress| pace(&Pace { part: "optimum", done, total, solve: Some(*p) });
    let mut base_games = None;
    let rows = SURFACES
        .iter()
        .enumerate()
        .map(|(k, &mu)| {
            let mut s = stage3.clone();
            s.surface.mu = mu;
            let limits = s.traction_limits(Game::InstantTurn);
            let speed = s.start.speed.clamp(limits.min_speed, limits.top_speed);
            let settings = TractionSettings::preset(Game::InstantTurn, OPTIMUM_ACCURACY);
            let v = TractionValue::solve_with_progress(Game::InstantTurn, &limits, &settings, &mut at(2 * k))?;
            let value = v.richardson_at(z, speed, 0.0)?;
            let horizon = if value.values[2].is_finite() { 3.0 * value.values[2] } else { 0.0 };
            let least_speed = v.play_out(z, speed, 0.0, horizon).iter().map(|p| p.speed).fold(speed, f64::min);
            let mut pursuer = preset("traction-optimal").expect("the preset exists");
            pursuer.start = stage3.start;
            pursuer.surface.mu = mu;
            let v = Arc::new(v);
            let mut sim = crate::run::traction_optimal_simulation_with(&pursuer, v.clone())?;
            let pursuer_capture = sim.run(&mut ()).capture_time;
            let limits_b = s.traction_limits(Game::WheelForces);
            let speed_b = s.start.speed.clamp(limits_b.min_speed, limits_b.top_speed);
            let b = TractionValue::solve_with_progress(
                Game::WheelForces,
                &limits_b,
                &TractionSettings::preset(Game::WheelForces, OPTIMUM_B_ACCURACY),
                &mut at(2 * k + 1),
            )?;
            // Variant B's value is at least variant A's (the same game with the yaw rate free).
            let wheel_forces = b.richardson_at(z, speed_b, 0.0)?;
            let wheel_forces = match value.extrapolation() {
                Some((t, e)) => wheel_forces.bounded(t - e, f64::INFINITY),
                None => wheel_forces,
            };
            pace(&Pace { part: "optimum", done: 2 * k + 2, total, solve: None });
            if mu == stage3.surface.mu {
                base_games = Some((v, Arc::new(b)));
            }
            Ok(OptimumRow { mu, value, wheel_forces, least_speed, pursuer_capture })
        })
        .collect::<Result<_, ScenarioError>>()?;
    Ok((rows, base_games))
}

/// The slip pursuers of the robustness table, by preset.
pub const ROBUSTNESS_PURSUERS: [&str; 4] = ["feedback", "near-optimal", "traction-aware", "traction-optimal"];

/// The noise of a wheel encoder's spin rate, rad/s: a 1024-line quadrature encoder (4096 edges a
/// revolution, common on small robots' drive motors) differentiated over one 1-ms period
/// quantises the rate in steps of 2π/4096/1 ms = 1.53 rad/s, a uniform error of standard
/// deviation 1.53/√12.
pub const ENCODER_NOISE: f64 = std::f64::consts::TAU / 4096.0 / 1e-3 / 3.464_101_615_137_754_6;

/// The noise of a MEMS gyroscope's yaw rate, rad/s: a noise density of 0.014 °/s/√Hz (the Bosch
/// BMI088's datasheet figure) over the 500-Hz band of a 1-kHz sample.
pub const GYRO_NOISE: f64 = 0.014 * std::f64::consts::PI / 180.0 * 22.360_679_774_997_898;

/// The noise of the heading an IMU gives (its gyroscope integrated and corrected), rad: 0.1°.
pub const HEADING_NOISE: f64 = 0.1 * std::f64::consts::PI / 180.0;

/// The noise of the odometry's position, m (5 mm), and of its forward and lateral speeds, m/s
/// (2 cm/s): figures chosen for a robot tracked by wheel odometry fused with the IMU.
pub const ODOMETRY_NOISE: (f64, f64) = (0.005, 0.02);

/// The noise of the evader's tracked position, m: 2 cm (a camera or a lidar at a few metres).
pub const EVADER_TRACKING_NOISE: f64 = 0.02;

/// The disturbances of the robustness table, each with its label: none, each sensor's noise
/// alone, all of them, a 5-ms measurement delay, a 10-ms actuator lag, and everything at once
/// (seed 1 for every noise).
pub fn robustness_disturbances() -> Vec<(&'static str, crate::sim::Disturbances)> {
    use crate::sim::Disturbances;
    let none = Disturbances { seed: 1, ..Disturbances::default() };
    let encoders = Disturbances { wheel_spin_noise: ENCODER_NOISE, ..none };
    let imu = Disturbances { yaw_rate_noise: GYRO_NOISE, heading_noise: HEADING_NOISE, ..none };
    let odometry = Disturbances { position_noise: ODOMETRY_NOISE.0, speed_noise: ODOMETRY_NOISE.1, ..none };
    let tracking = Disturbances { evader_noise: EVADER_TRACKING_NOISE, ..none };
    let noise = Disturbances {
        wheel_spin_noise: ENCODER_NOISE,
        yaw_rate_noise: GYRO_NOISE,
        heading_noise: HEADING_NOISE,
        position_noise: ODOMETRY_NOISE.0,
        speed_noise: ODOMETRY_NOISE.1,
        evader_noise: EVADER_TRACKING_NOISE,
        ..none
    };
    let delay = Disturbances { delay_periods: 5, ..none };
    let lag = Disturbances { actuator_lag: 0.01, ..none };
    let all = Disturbances { delay_periods: 5, actuator_lag: 0.01, ..noise };
    vec![
        ("none", none),
        ("encoder noise", encoders),
        ("IMU noise", imu),
        ("odometry noise", odometry),
        ("evader tracking noise", tracking),
        ("all sensor noise", noise),
        ("5-ms delay", delay),
        ("10-ms actuator lag", lag),
        ("all of them", all),
    ]
}

/// A slip pursuer under each of [`robustness_disturbances`], against its own evader.
#[derive(Debug, Clone, PartialEq, serde::Serialize)]
pub struct RobustnessRow {
    /// The pursuer's preset.
    pub preset: &'static str,
    /// Its capture time under each disturbance, in their order, s (`None`: not captured within
    /// the time limit).
    pub capture: Vec<Option<f64>>,
    /// With every disturbance on (the last of them), the latest capture the adversary found in
    /// [`ROBUSTNESS_BUDGET`] runs, s (`None`: an escape).
    pub worst_with_all: Option<f64>,
}

/// The adversary's runs per pursuer in the robustness table (with every disturbance on): a
/// tenth of `chauffeur challenge`'s default, to keep the reproduction's time.
pub const ROBUSTNESS_BUDGET: usize = 200;

/// Each of [`ROBUSTNESS_PURSUERS`] from Stage 3's start under each disturbance, against its own
/// evader, each pursuer's games solved once (the traction-optimal pursuer plays the optimum
/// table's variant A).
fn robustness(
    stage3: &Scenario,
    value: &Arc<ValueFunction>,
    a: Arc<crate::game::traction::TractionValue>,
    b: Arc<crate::game::traction::TractionValue>,
    pace: &(dyn Fn(&Pace) + Sync),
) -> Result<Vec<RobustnessRow>, ScenarioError> {
    let disturbances = robustness_disturbances();
    let total = ROBUSTNESS_PURSUERS.len() * (disturbances.len() + 1);
    pace(&Pace { part: "robustness", done: 0, total, solve: None });
    let mut jobs = Vec::new();
    let mut everything = Vec::new();
    for preset_name in ROBUSTNESS_PURSUERS {
        let s = at_stage3_start(preset_name, stage3);
        let games = crate::plan::Plan::new(&s)?.games(shared_games(&s, value, &a))?;
        for (_, d) in &disturbances {
            let mut sd = s.clone();
            sd.disturbance = *d;
            jobs.push((preset_name, sd, games.clone()));
        }
        let mut all = s.clone();
        all.disturbance = disturbances.last().expect("the table has its disturbances").1;
        everything.push((all, games));
    }
    let finished = std::sync::atomic::AtomicUsize::new(0);
    let captures: Vec<(&'static str, Option<f64>)> = jobs
        .into_par_iter()
        .map(|(name, s, games)| {
            let done = job_done(&finished, total, "robustness", pace);
            let t = crate::plan::Plan::new(&s)?.simulation(&games)?.run(&mut ()).capture_time;
            done();
            Ok((name, t))
        })
        .collect::<Result<_, ScenarioError>>()?;
    let mut rows = Vec::new();
    for (k, (&preset, (all, games))) in ROBUSTNESS_PURSUERS.iter().zip(everything).enumerate() {
        let capture: Vec<Option<f64>> = captures.iter().filter(|(n, _)| *n == preset).map(|(_, t)| *t).collect();
        // Against the adversary with every disturbance on, unless its own evader escapes
        // already (then so does the worst case).
        let worst = match capture.last().copied().flatten() {
            Some(_) => challenge_of(&all, games, value, &a, &b, ROBUSTNESS_BUDGET)?.worst_time(),
            None => None,
        };
        pace(&Pace { part: "robustness", done: total - ROBUSTNESS_PURSUERS.len() + k + 1, total, solve: None });
        rows.push(RobustnessRow { preset, capture, worst_with_all: worst });
    }
    Ok(rows)
}

/// Each of [`WORST_CASE_PURSUERS`] from Stage 3's start against the adversary, with the
/// candidates' games solved once: the classical game (the presets'), variants A and B of the
/// optimum table on the base surface. The traction-optimal pursuer plays that variant A too
/// (the optimum table's own run), so its own-evader time is the table's.
fn worst_cases(
    stage3: &Scenario,
    value: &Arc<ValueFunction>,
    a: Arc<crate::game::traction::TractionValue>,
    b: Arc<crate::game::traction::TractionValue>,
    pace: &(dyn Fn(&Pace) + Sync),
) -> Result<Vec<WorstCaseRow>, ScenarioError> {
    use crate::adversary::Evader;
    let total = WORST_CASE_PURSUERS.len();
    let mut rows = Vec::new();
    for (k, preset_name) in WORST_CASE_PURSUERS.into_iter().enumerate() {
        pace(&Pace { part: "worst case", done: k, total, solve: None });
        let s = at_stage3_start(preset_name, stage3);
        let c = challenge_of(&s, shared_games(&s, value, &a), value, &a, &b, WORST_CASE_BUDGET)?;
        rows.push(WorstCaseRow {
            preset: preset_name,
            own: c.own_time(),
            flee: c.time_against(&Evader::Flee.name()).flatten(),
            worst: c.worst_time(),
            by: c.worst_evader().to_string(),
            evaluations: c.evaluations,
        });
    }
    pace(&Pace { part: "worst case", done: total, total, solve: None });
    Ok(rows)
}

/// A preset of the tables from Stage 3's start, on its surface.
fn at_stage3_start(name: &str, stage3: &Scenario) -> Scenario {
    let mut s = preset(name).expect("the tables' presets exist");
    s.start = stage3.start;
    s.with_surface_mu(stage3.surface.mu)
}

/// The games of the reproduction a pursuer of the tables can share: variant A of the optimum
/// table for the traction-optimal pursuer, the presets' classical game for a pursuer that plays
/// it; the others' are solved when their runs are built.
fn shared_games(s: &Scenario, value: &Arc<ValueFunction>, a: &Arc<crate::game::traction::TractionValue>) -> GameSet {
    let mut games = GameSet::default();
    if s.pursuer.kind == PursuerKind::TractionOptimal {
        games.traction = Some(a.clone());
    } else if s.game_params() == value.game && s.solver == value.settings {
        games.classical = Some(value.clone());
    }
    games
}

/// The adversary against `s`'s pursuer with `budget` runs: the feedback evaders (flight, the
/// classical game's unless it is the pursuer's own, variants A's and B's) and the search.
fn challenge_of(
    s: &Scenario,
    games: GameSet,
    value: &Arc<ValueFunction>,
    a: &Arc<crate::game::traction::TractionValue>,
    b: &Arc<crate::game::traction::TractionValue>,
    budget: usize,
) -> Result<crate::adversary::Challenge, ScenarioError> {
    use crate::adversary::{ChallengeSettings, Evader, ScenarioArena, challenge};
    let speed = s.start.speed;
    let mut candidates = vec![Evader::Flee];
    // The classical game's evader, unless it is the pursuer's own already.
    if !(s.pursuer.kind.follows_classical_game() && s.evader_game_params() == value.game) {
        candidates.push(Evader::Classical {
            turn_radius: value.game.turn_radius,
            guidance: crate::plan::guidance(s, value.clone()),
        });
    }
    candidates.push(Evader::Traction { game: a.clone(), start_speed: speed });
    candidates.push(Evader::Traction { game: b.clone(), start_speed: speed });
    let arena = ScenarioArena::with_candidates(s, games, candidates)?;
    challenge(&arena, &ChallengeSettings { budget, ..Default::default() }, &mut |_| {})
}

/// The traction-aware pursuer from Stage 3's start: its run and its sensitivity row, each
/// matched game solved once.
fn beyond(stage3: &Scenario, pace: &(dyn Fn(&Pace) + Sync)) -> Result<Beyond, ScenarioError> {
    let base = {
        let mut s = preset(BEYOND).expect("the beyond preset exists");
        s.start = stage3.start;
        s
    };
    let mut jobs: Vec<(Option<Variant>, Scenario)> = vec![(None, base.clone())];
    let mut coarse = base.clone();
    coarse.solver.nodes = BEYOND_SENSITIVITY_NODES;
    for mu in SURFACES {
        let mut s = coarse.clone();
        s.surface.mu = mu;
        jobs.push((Some(Variant::Surface(mu)), s));
    }
    for m in MODEL_MISMATCH {
        let mut s = coarse.clone();
        let mut surface = s.surface;
        surface.mu = base.surface.mu * m;
        s.pursuer.model.surface = Some(surface);
        jobs.push((Some(Variant::ModelMu(m)), s));
    }
    let study_jobs: Vec<crate::study::Job> = jobs
        .iter()
        .enumerate()
        .map(|(index, (_, s))| crate::study::Job { index, values: Vec::new(), scenario: s.clone() })
        .collect();
    // Its matched games (one per surface and belief) count as one item, then each run.
    let total = jobs.len() + 1;
    pace(&Pace { part: "traction-aware", done: 0, total, solve: None });
    let mut games = crate::study::Games::default();
    games.solve_missing(&study_jobs)?;
    let finished = std::sync::atomic::AtomicUsize::new(1);
    pace(&Pace { part: "traction-aware", done: 1, total, solve: None });
    type Done = (Option<Variant>, Option<RecordedRun>, BeyondRun, Scenario);
    let done: Vec<Done> = jobs
        .into_par_iter()
        .map(|(variant, s)| {
            let done = job_done(&finished, total, "traction-aware", pace);
            let value = games.get(&s).expect("solved above");
            let game_value = crate::plan::value_at_start(&s, &value);
            let turn_radius = s.matched_turn_radius();
            let mut stats = RunStats::for_scenario(&s);
            let (recorded, capture_time) = if variant.is_none() {
                let r = record(s.clone(), Some(value))?;
                for row in &r.samples {
                    crate::trajectory::RowRecorder::record(&mut stats, row);
                }
                let t = r.summary.capture_time;
                (Some(r), t)
            } else {
                (None, run_scenario(&s, Some(value), &mut stats)?.capture_time)
            };
            let row = BeyondRun {
                variant: variant.unwrap_or(Variant::Surface(s.surface.mu)),
                turn_radius,
                game_value,
                capture_time,
                peak_traction_ratio: stats.peak_traction_ratio,
                least_speed: stats.least_speed,
                top_speed: None,
            };
            done();
            Ok((variant, recorded, row, s))
        })
        .collect::<Result<_, ScenarioError>>()?;
    let mut run = None;
    let mut sensitivity = Vec::new();
    let (mut turn_radius, mut game_value) = (f64::NAN, f64::NAN);
    let games = 2 * SURFACES.len();
    let mut solved = 0;
    for (variant, recorded, mut row, s) in done {
        match (variant, recorded) {
            (None, Some(r)) => {
                (turn_radius, game_value) = (row.turn_radius, row.game_value);
                run = Some(r);
            }
            _ => {
                // These solves run one after another (each is parallel inside).
                if let Variant::Surface(_) = row.variant {
                    let mut tell = |which: usize, p: &Progress| {
                        pace(&Pace { part: "top-speed games", done: solved + which, total: games, solve: Some(*p) })
                    };
                    row.top_speed = Some(top_speed_games_with_progress(&s, row.least_speed, &mut tell)?);
                    solved += 2;
                }
                sensitivity.push(row)
            }
        }
    }
    Ok(Beyond { run: run.expect("the base run is the first job"), turn_radius, game_value, sensitivity })
}
