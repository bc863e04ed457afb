//! The adversary: the evader's best response to a pursuer, searched on the real plant.
//!
//! A pursuer is judged by its worst case. Every capture time a run reports is measured against
//! one evader, usually the optimal evader of the game the pursuer's guidance solves, which is
//! optimal only against a pursuer that obeys that game's model. [`challenge`] asks the question
//! the other way round: for one pursuer, robot, surface and start, which evader makes the
//! capture latest?
//!
//! It tries, on an [`Arena`] (a closed-loop run against any evader; [`ScenarioArena`] is a
//! scenario's pursuer on its plant):
//!
//! 1. **every feedback evader the library has** ([`Evader`]): the pursuer's own game's evader as
//!    the scenario pairs them, flight, the classical game's optimal evader at the paper's turning
//!    radius and at the radius the pursuer's traction allows, and the optimal evaders of the game
//!    under the traction limit, variants A and B ([`crate::control::traction_optimal::TractionEvasion`]);
//! 2. **an optimised heading schedule** ([`HeadingSchedule`]: the heading relative to the line
//!    of sight, piecewise linear over `knots` knots up to a horizon a quarter past the best
//!    feedback evader's capture), searched by CMA-ES ([`cmaes`]) warm-started from the best
//!    feedback evader's own headings, one generation's runs in parallel.
//!
//! Every evaluation is a full closed-loop run with the search's numerics (for a scenario: the
//! study integrator, ETDRK4 at the control period). Each candidate and the best schedule are then
//! re-played with the scenario's own numerics (RK4 at the paper's 0.1-ms step by default) and the
//! worst case is the latest of those re-played captures, so it is never below the pursuer's own
//! evader's time. The winner is given as a schedule with a knot per control period taken from its
//! re-played run ([`Challenge::worst_schedule`]): as a scenario's evader (`evader.policy =
//! "schedule"`, [`ScenarioArena::scenario_against`]) it re-plays that run, to the bit its own
//! capture time ([`Challenge::worst_schedule_time`]).
//!
//! Deterministic for a seed: candidates are drawn in a fixed order, evaluated in any order, and
//! told in theirs. A capture never reached within the time limit is an escape and scores the
//! limit; the search stops at the first escape, when its budget of evaluations is spent, or when
//! the distribution's spread falls below [`CONVERGED_SPREAD`] (and then restarts, while budget
//! remains). The search's [`HALL_OF_FAME`] best schedules are re-played, and the latest re-play
//! is its answer: a capture-maximising schedule can sit on a near miss, missed by a hair in the
//! search's numerics and captured a loop earlier in the reported ones (on Stage 3, μ = 0.3: a
//! schedule at 7.707 s in the search re-played at 7.386 s).

pub mod cmaes;

use crate::control::traction_optimal::TractionEvasion;
use crate::evader::{Flee, HeadingSchedule, line_of_sight};
use crate::frame::{Point, Pose};
use crate::game::traction::{TractionAccuracy, TractionSettings, TractionValue, Variant};
use crate::guidance::{Guidance, OptimalEvasion};
use crate::plan::{GameSet, Plan};
use crate::scenario::{EvaderPolicyKind, GuidanceGame, PursuerKind, Scenario, ScenarioError};
use crate::sim::{EvaderPolicy, Integrator};
use crate::tire::ShapeTable;
use crate::trajectory::{RowRecorder, TrajectoryRow};
use rayon::prelude::*;
use serde::Serialize;
use std::sync::Arc;

/// Below this spread of the search distribution (rad, [`cmaes::Cmaes::spread`]) the search has
/// converged: a hundredth of a degree changes a capture by well under the control period.
pub const CONVERGED_SPREAD: f64 = 2e-4;

/// The search's best schedules kept for the re-play ([`challenge`]).
pub const HALL_OF_FAME: usize = 8;

/// Constant relative headings tried as starts, evenly round the circle (flight, 0, is a
/// candidate already): one every 22.5°.
pub const CONSTANT_STARTS: usize = 16;

/// An evader the adversary tries.
#[derive(Clone)]
pub enum Evader {
    /// The evader the scenario itself pairs with its pursuer (`evader.policy = "optimal"`): the
    /// optimal evader of the pursuer's own game, seeing what that game's players see.
    Own,
    /// Straight away from the pursuer ([`Flee`]).
    Flee,
    /// The classical game's optimal evasion for turning radius `turn_radius`, m.
    Classical {
        /// The game's turning radius, m.
        turn_radius: f64,
        /// The solved game's play.
        guidance: Guidance,
    },
    /// The optimal evasion of the game under the traction limit.
    Traction {
        /// The solved game.
        game: Arc<TractionValue>,
        /// The pursuer's speed at the start, m/s.
        start_speed: f64,
    },
    /// An open-loop heading schedule relative to the line of sight.
    Schedule(HeadingSchedule),
}

impl Evader {
    /// A short name for tables.
    pub fn name(&self) -> String {
        match self {
            Self::Own => "own game's evader".into(),
            Self::Flee => "flee".into(),
            Self::Classical { turn_radius, .. } => format!("classical game, R = {turn_radius:.2} m"),
            Self::Traction { game, .. } => format!("traction game, variant {}", variant_letter(game.variant)),
            Self::Schedule(s) => format!("heading schedule ({} knots)", s.headings.len()),
        }
    }

    /// Its heading policy (`None` for [`Evader::Own`], which the arena builds).
    pub fn policy(&self) -> Option<Box<dyn EvaderPolicy + Send>> {
        Some(match self {
            Self::Own => return None,
            Self::Flee => Box::new(Flee),
            Self::Classical { guidance, .. } => Box::new(OptimalEvasion(guidance.clone())),
            Self::Traction { game, start_speed } => Box::new(TractionEvasion::new(game.clone(), *start_speed)),
            Self::Schedule(s) => Box::new(s.clone()),
        })
    }
}

fn variant_letter(v: Variant) -> &'static str {
    match v {
        Variant::InstantTurn => "A",
        Variant::WheelForces => "B",
    }
}

/// Which numerics a play uses.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum Fidelity {
    /// The search's: fast, converged enough to rank evaders (a study's integrator).
    Search,
    /// The reported run's (a scenario's own numerics).
    Replay,
}

/// One sample of a play: time, the pursuer's pose, the evader's position.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct TraceSample {
    /// Time, s.
    pub t: f64,
    /// The pursuer's pose.
    pub pursuer: Pose,
    /// The evader's position.
    pub evader: Point,
}

/// How one play ended.
#[derive(Debug, Clone, PartialEq)]
pub struct Play {
    /// Capture time, s, or `None` if not captured within the time limit.
    pub capture_time: Option<f64>,
    /// The samples, when asked for.
    pub trace: Vec<TraceSample>,
}

/// A pursuer to challenge: one closed-loop run against any evader.
pub trait Arena: Sync {
    /// Plays one run against `evader` with `fidelity`'s numerics, keeping its samples if `trace`.
    fn play(&self, evader: &Evader, fidelity: Fidelity, trace: bool) -> Play;
    /// The runs' time limit, s: a run not captured by then is an escape.
    fn time_limit(&self) -> f64;
    /// The evaders to try first (the search starts from the best of them).
    fn candidates(&self) -> Vec<Evader>;
    /// The period between samples, s: the re-playable schedule has a knot per period.
    fn control_period(&self) -> f64;
}

/// What the search is allowed.
#[derive(Debug, Clone, Copy, PartialEq, Serialize)]
pub struct ChallengeSettings {
    /// Closed-loop runs of the search in all: the feedback evaders, the warm start and the
    /// [`CONSTANT_STARTS`] always run (about 20), CMA-ES generations while they fit. The
    /// re-plays are not counted.
    pub budget: usize,
    /// The search's seed.
    pub seed: u64,
    /// Knots of the searched schedule (at least 2).
    pub knots: usize,
    /// CMA-ES's initial step size, rad.
    pub sigma: f64,
}

impl Default for ChallengeSettings {
    fn default() -> Self {
        Self { budget: 2000, seed: 0, knots: 24, sigma: 0.5 }
    }
}

impl ChallengeSettings {
    /// Checks the settings, naming the offending one.
    pub fn validate(&self) -> Result<(), ScenarioError> {
        let bad = |key: &str, value: String, allowed: &str| {
            Err(ScenarioError { key: key.into(), value, allowed: allowed.into() })
        };
        if !(1..=10_000_000).contains(&self.budget) {
            return bad("budget", self.budget.to_string(), "1 to 10⁷ evaluations");
        }
        if !(2..=1000).contains(&self.knots) {
            return bad("knots", self.knots.to_string(), "2 to 1000 knots");
        }
        if !(self.sigma.is_finite() && (1e-6..=10.0).contains(&self.sigma)) {
            return bad("sigma", self.sigma.to_string(), "a number in [10⁻⁶, 10] rad");
        }
        Ok(())
    }
}

/// One evader's result, re-played with the reported numerics.
#[derive(Debug, Clone, PartialEq, Serialize)]
pub struct Tried {
    /// The evader's name ([`Evader::name`]).
    pub evader: String,
    /// Its capture time in the search's numerics, s (`None`: escaped).
    pub search_time: Option<f64>,
    /// Its capture time re-played, s (`None`: escaped).
    pub capture_time: Option<f64>,
}

/// The best found after a number of evaluations.
#[derive(Debug, Clone, Copy, PartialEq, Serialize)]
pub struct ProgressPoint {
    /// Evaluations so far.
    pub evaluations: usize,
    /// The latest capture found so far in the search's numerics, s (the time limit for an
    /// escape).
    pub best: f64,
}

/// What the adversary found.
#[derive(Debug, Clone, PartialEq, Serialize)]
pub struct Challenge {
    /// The settings it ran with.
    pub settings: ChallengeSettings,
    /// Closed-loop runs used (the re-plays not counted).
    pub evaluations: usize,
    /// Every feedback evader, then the searched schedule, each re-played.
    pub tried: Vec<Tried>,
    /// Which of `tried` made the latest capture (an escape is latest).
    pub worst: usize,
    /// The searched schedule (its knots relative to the line of sight).
    pub schedule: HeadingSchedule,
    /// The winner as a schedule with a knot per control period, from its re-played run: with it
    /// as `evader.schedule` the scenario re-plays the worst case.
    pub worst_schedule: HeadingSchedule,
    /// [`Challenge::worst_schedule`]'s own capture, re-played, s: the winner's to rounding
    /// amplified by the closed loop (its headings are recovered from the evader's displacements;
    /// 10⁻¹⁴ s for the kinematic pursuer, up to 10⁻⁷ s for the sliding modes of Stage 3).
    pub worst_schedule_time: Option<f64>,
    /// The best so far against evaluations.
    pub progress: Vec<ProgressPoint>,
    /// The runs' time limit, s.
    pub time_limit: f64,
}

impl Challenge {
    /// The worst case's capture time, s (`None`: the evader escapes).
    pub fn worst_time(&self) -> Option<f64> {
        self.tried[self.worst].capture_time
    }

    /// The worst evader's name.
    pub fn worst_evader(&self) -> &str {
        &self.tried[self.worst].evader
    }

    /// The capture time against the scenario's own evader ([`Evader::Own`]), re-played, if it
    /// was tried and captured.
    pub fn own_time(&self) -> Option<f64> {
        self.time_against(&Evader::Own.name()).flatten()
    }

    /// The capture time against the evader named `name`, re-played, if it was tried.
    pub fn time_against(&self, name: &str) -> Option<Option<f64>> {
        self.tried.iter().find(|t| t.evader == name).map(|t| t.capture_time)
    }
}

/// What a run's end scores: its capture time, or the limit for an escape.
fn score(capture: Option<f64>, limit: f64) -> f64 {
    capture.unwrap_or(limit)
}

/// The index of the latest capture among `captures` (the first of equals; 0 if empty).
fn latest(captures: impl IntoIterator<Item = Option<f64>>, limit: f64) -> usize {
    let mut best = (0, f64::NEG_INFINITY);
    for (k, t) in captures.into_iter().enumerate() {
        if score(t, limit) > best.1 {
            best = (k, score(t, limit));
        }
    }
    best.0
}

/// The relative headings of a traced play: the evader's direction over each sample (its
/// displacement to the next) less the line of sight, unwrapped along the run.
pub fn relative_headings(trace: &[TraceSample]) -> Vec<(f64, f64)> {
    let tau = std::f64::consts::TAU;
    let mut out: Vec<(f64, f64)> = Vec::with_capacity(trace.len());
    for w in trace.windows(2) {
        let (a, b) = (w[0], w[1]);
        let (dx, dy) = (b.evader.x - a.evader.x, b.evader.y - a.evader.y);
        if dx == 0.0 && dy == 0.0 {
            continue;
        }
        let mut rel = dy.atan2(dx) - line_of_sight(a.evader, &a.pursuer);
        let last = out.last().map_or(0.0, |s| s.1);
        rel -= tau * ((rel - last) / tau).round();
        out.push((a.t, rel));
    }
    out
}

/// A schedule of `knots` knots `step` apart through `samples` (`(t, heading)`, sorted by time):
/// each knot the sample nearest its time.
pub fn schedule_through(samples: &[(f64, f64)], step: f64, knots: usize) -> HeadingSchedule {
    let headings = (0..knots)
        .map(|k| {
            let t = k as f64 * step;
            let i = samples.partition_point(|s| s.0 < t);
            match (i.checked_sub(1).map(|j| samples[j]), samples.get(i)) {
                (Some(a), Some(b)) => {
                    if t - a.0 <= b.0 - t {
                        a.1
                    } else {
                        b.1
                    }
                }
                (Some(a), None) => a.1,
                (None, Some(b)) => b.1,
                (None, None) => 0.0,
            }
        })
        .collect();
    HeadingSchedule { step, headings }
}

/// Searches for the evader that makes `arena`'s capture latest ([module docs](self)); `progress`
/// hears the best so far after each generation.
pub fn challenge(
    arena: &dyn Arena,
    settings: &ChallengeSettings,
    progress: &mut dyn FnMut(ProgressPoint),
) -> Result<Challenge, ScenarioError> {
    settings.validate()?;
    let limit = arena.time_limit();
    let candidates = arena.candidates();
    let mut history = Vec::new();
    // The feedback evaders, in parallel.
    let search: Vec<Option<f64>> =
        candidates.par_iter().map(|e| arena.play(e, Fidelity::Search, false).capture_time).collect();
    let mut evaluations = search.len();
    let best_k = latest(search.iter().copied(), limit);
    let mut best = score(search[best_k], limit);
    // The warm start: the best feedback evader's own headings, on a horizon a quarter past its
    // capture; against it, constant headings relative to the line of sight all round (what
    // reaches a region a feedback evader never tries, such as the inside of a turning circle).
    let horizon = (1.25 * best).min(limit);
    let step = horizon / (settings.knots - 1) as f64;
    let warm = arena.play(&candidates[best_k], Fidelity::Search, true);
    let mut starts = vec![schedule_through(&relative_headings(&warm.trace), step, settings.knots)];
    starts.extend((1..CONSTANT_STARTS).map(|k| {
        let angle = std::f64::consts::TAU * k as f64 / CONSTANT_STARTS as f64;
        let angle = if angle > std::f64::consts::PI { angle - std::f64::consts::TAU } else { angle };
        HeadingSchedule { step, headings: vec![angle; settings.knots] }
    }));
    let times: Vec<Option<f64>> = starts
        .par_iter()
        .map(|s| arena.play(&Evader::Schedule(s.clone()), Fidelity::Search, false).capture_time)
        .collect();
    evaluations += 1 + starts.len();
    let k_best = latest(times.iter().copied(), limit);
    // The first search starts from the feedback evader's headings (its neighbourhood holds the
    // better schedules more often than a constant's); the restarts from the best so far.
    let mut start = starts[0].headings.clone();
    // The best schedules of the search, latest first: `fame[0]` is the best so far. They are
    // kept for the re-play: a schedule that maximises the capture can sit on a near miss, where
    // the search's numerics miss by a hair and the reported ones capture a loop earlier, so the
    // reported schedule is the one of these whose re-play is latest.
    let mut fame: Vec<(f64, HeadingSchedule, Option<f64>)> =
        vec![(score(times[k_best], limit), starts.swap_remove(k_best), times[k_best])];
    best = best.max(fame[0].0);
    let point = ProgressPoint { evaluations, best };
    history.push(point);
    progress(point);
    // CMA-ES from the best start, restarted with a doubled population each time it converges
    // while budget remains (IPOP-CMA-ES: A. Auger and N. Hansen, "A restart CMA evolution strategy
    // with increasing population size", CEC 2005), each restart from the best schedule so far.
    let mut lambda = cmaes::Cmaes::new(start.clone(), settings.sigma, settings.seed).population();
    let mut restart = 0u64;
    while best < limit {
        let mut es = cmaes::Cmaes::with_population(
            std::mem::take(&mut start),
            settings.sigma,
            lambda,
            settings.seed.wrapping_add(restart),
        );
        if evaluations + es.population() > settings.budget {
            break;
        }
        while evaluations + es.population() <= settings.budget && best < limit && es.spread() > CONVERGED_SPREAD {
            let xs = es.ask();
            let times: Vec<Option<f64>> = xs
                .par_iter()
                .map(|h| {
                    let s = HeadingSchedule { step, headings: h.clone() };
                    arena.play(&Evader::Schedule(s), Fidelity::Search, false).capture_time
                })
                .collect();
            evaluations += xs.len();
            let fitness: Vec<f64> = times.iter().map(|t| -score(*t, limit)).collect();
            for (x, t) in xs.iter().zip(&times) {
                let sc = score(*t, limit);
                if fame.len() < HALL_OF_FAME || sc > fame[fame.len() - 1].0 {
                    let at = fame.partition_point(|f| f.0 >= sc);
                    fame.insert(at, (sc, HeadingSchedule { step, headings: x.clone() }, *t));
                    fame.truncate(HALL_OF_FAME);
                }
            }
            best = best.max(fame[0].0);
            es.tell(&fitness);
            let point = ProgressPoint { evaluations, best };
            history.push(point);
            progress(point);
        }
        lambda *= 2;
        restart += 1;
        start = fame[0].1.headings.clone();
    }
    // The kept schedules re-played; the latest re-play is the search's answer.
    let replayed: Vec<Option<f64>> = fame
        .par_iter()
        .map(|f| arena.play(&Evader::Schedule(f.1.clone()), Fidelity::Replay, false).capture_time)
        .collect();
    let (_, schedule, schedule_time) = fame.swap_remove(latest(replayed, limit));
    // Every candidate and the schedule re-played with the reported numerics.
    let mut finalists = candidates;
    finalists.push(Evader::Schedule(schedule.clone()));
    let mut search_times = search;
    search_times.push(schedule_time);
    let replays: Vec<Play> = finalists.par_iter().map(|e| arena.play(e, Fidelity::Replay, true)).collect();
    let worst = latest(replays.iter().map(|r| r.capture_time), limit);
    let period = arena.control_period();
    let per_period = relative_headings(&replays[worst].trace);
    let knots = per_period.len().max(1);
    let worst_schedule = schedule_through(&per_period, period, knots);
    let worst_schedule_time =
        arena.play(&Evader::Schedule(worst_schedule.clone()), Fidelity::Replay, false).capture_time;
    let tried = finalists
        .iter()
        .zip(search_times.iter().zip(&replays))
        .map(|(e, (s, r))| Tried { evader: e.name(), search_time: *s, capture_time: r.capture_time })
        .collect();
    Ok(Challenge {
        settings: *settings,
        evaluations,
        tried,
        worst,
        schedule,
        worst_schedule,
        worst_schedule_time,
        progress: history,
        time_limit: limit,
    })
}

/// Which games the scenario arena solves for its candidate evaders (the scenario's own games
/// are given or solved anyway).
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub struct CandidateGames {
    /// The classical game at the paper's turning radius and at the pursuer's matched radius.
    pub classical: bool,
    /// The traction game's variant A, on the scenario's `traction_game` grid.
    pub variant_a: bool,
    /// Variant B, at [`TractionAccuracy::Standard`] (about 15 s on 2 cores).
    pub variant_b: bool,
}

impl CandidateGames {
    /// Every candidate evader the library has.
    pub const ALL: Self = Self { classical: true, variant_a: true, variant_b: true };
    /// None beyond the scenario's own evader and flight.
    pub const NONE: Self = Self { classical: false, variant_a: false, variant_b: false };
}

/// A scenario's pursuer on its plant, against any evader: the search with the study integrator
/// (ETDRK4 with one step per control period, which tests hold converged to the paper's RK4
/// within a fraction of a control period), the re-play with the scenario's own numerics.
pub struct ScenarioArena {
    search: Scenario,
    replay: Scenario,
    games: GameSet,
    candidates: Vec<Evader>,
    table: Option<Arc<ShapeTable>>,
}

impl ScenarioArena {
    /// The arena of `scenario` (validated here; its evader policy is ignored: the candidates
    /// replace it) with its games from `games` (missing ones solved) and the candidate evaders'
    /// games `extra` solved. The scenario's own evader is always a candidate.
    pub fn new(scenario: &Scenario, games: GameSet, extra: CandidateGames) -> Result<Self, ScenarioError> {
        let own = Self::own(scenario);
        let games = Plan::new(&own)?.games(games)?;
        let mut candidates = vec![Evader::Flee];
        if extra.classical && own.evader.speed < own.game.pursuer_speed {
            let paper = own.paper_game_params();
            let mut radii = vec![paper.turn_radius];
            let slip = own.pursuer.kind.is_guided_slip() || own.pursuer.kind == PursuerKind::TractionOptimal;
            if slip {
                let matched = own.matched_turn_radius();
                if matched.is_finite() && (1e-3..=1e3).contains(&matched) && matched != paper.turn_radius {
                    radii.push(matched);
                }
            }
            // The pursuer's own game's evader is already `Own`.
            let own_radius = own.pursuer.kind.follows_classical_game().then(|| own.evader_game_params().turn_radius);
            for r in radii.into_iter().filter(|r| Some(*r) != own_radius) {
                let mut s = own.clone();
                s.pursuer.guidance = GuidanceGame::Paper;
                s.game.turn_radius = r;
                let value = match &games.classical {
                    Some(v) if v.game == s.game_params() && v.settings == s.solver => v.clone(),
                    _ => crate::plan::solve_game(&s)?,
                };
                candidates.push(Evader::Classical { turn_radius: r, guidance: crate::plan::guidance(&s, value) });
            }
        }
        let speed = own.start.speed;
        if extra.variant_a && own.evader.speed < own.game.pursuer_speed {
            let game = match &games.traction {
                Some(g) if g.variant == Variant::InstantTurn => g.clone(),
                _ => {
                    let limits = own.traction_limits(Variant::InstantTurn);
                    Arc::new(TractionValue::solve(Variant::InstantTurn, &limits, &own.traction_game)?)
                }
            };
            candidates.push(Evader::Traction { game, start_speed: speed });
        }
        if extra.variant_b && own.evader.speed < own.game.pursuer_speed {
            let limits = own.traction_limits(Variant::WheelForces);
            let grid = TractionSettings::preset(Variant::WheelForces, TractionAccuracy::Standard);
            let game = Arc::new(TractionValue::solve(Variant::WheelForces, &limits, &grid)?);
            candidates.push(Evader::Traction { game, start_speed: speed });
        }
        Self::with_candidates(scenario, games, candidates)
    }

    /// The arena of `scenario` with its games from `games` (missing ones solved) and the
    /// candidate evaders given (games solved elsewhere, shared by several pursuers); the
    /// scenario's own evader ([`Evader::Own`]) comes first.
    pub fn with_candidates(
        scenario: &Scenario,
        games: GameSet,
        candidates: Vec<Evader>,
    ) -> Result<Self, ScenarioError> {
        let own = Self::own(scenario);
        let games = Plan::new(&own)?.games(games)?;
        let mut search = own.clone();
        search.numerics.integrator = Integrator::Etdrk4;
        search.numerics.plant_step = search.numerics.control_period;
        search.validate()?;
        let candidates =
            std::iter::once(Evader::Own).chain(candidates.into_iter().filter(|e| !matches!(e, Evader::Own))).collect();
        let table = Some(Arc::new(ShapeTable::new(&own.surface.lateral)));
        Ok(Self { search, replay: own, games, candidates, table })
    }

    /// The scenario with its own evader (the optimal one of its game).
    fn own(scenario: &Scenario) -> Scenario {
        let mut own = scenario.clone();
        own.evader.policy = EvaderPolicyKind::Optimal;
        own.evader.schedule = None;
        own
    }

    /// The scenario re-played (its own numerics, evader policy "optimal").
    pub fn scenario(&self) -> &Scenario {
        &self.replay
    }

    /// The games the runs play.
    pub fn games(&self) -> &GameSet {
        &self.games
    }

    /// The scenario with `schedule` as its evader: what re-plays a challenge's worst case.
    pub fn scenario_against(&self, schedule: &HeadingSchedule) -> Scenario {
        let mut s = self.replay.clone();
        s.evader.policy = EvaderPolicyKind::Schedule;
        s.evader.schedule = Some(schedule.clone());
        s
    }
}

/// Keeps the samples a trace needs.
struct Tracer(Vec<TraceSample>);

impl RowRecorder for Tracer {
    fn record(&mut self, r: &TrajectoryRow) {
        self.0.push(TraceSample {
            t: r.t,
            pursuer: Pose { position: Point::new(r.px, r.py), heading: r.phi },
            evader: Point::new(r.ex, r.ey),
        });
    }
    fn needs_body(&self) -> bool {
        false
    }
}

impl Arena for ScenarioArena {
    fn play(&self, evader: &Evader, fidelity: Fidelity, trace: bool) -> Play {
        let s = match fidelity {
            Fidelity::Search => &self.search,
            Fidelity::Replay => &self.replay,
        };
        let plan = Plan::trusted(s).with_lateral_table(self.table.clone());
        // The games were solved for this scenario when the arena was built, so none is missing
        // and none is solved here: building the run cannot fail.
        let mut sim = plan
            .simulation_against(&self.games, evader.policy())
            .expect("the arena holds every game its scenario needs");
        let mut tracer = Tracer(Vec::new());
        let summary = if trace { sim.run(&mut tracer) } else { sim.run(&mut ()) };
        Play { capture_time: summary.capture_time, trace: tracer.0 }
    }

    fn time_limit(&self) -> f64 {
        self.replay.game.time_limit
    }

    fn candidates(&self) -> Vec<Evader> {
        self.candidates.clone()
    }

    fn control_period(&self) -> f64 {
        self.replay.numerics.control_period
    }
}
