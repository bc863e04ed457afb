//! The adversary against pursuers whose worst case is known.
//!
//! * Stage 1 (the kinematic pursuer playing the classical game's optimal strategy): the game's
//!   value `T(start)` is the most any evader can get, so the best response reaches it (within the
//!   grid's error) and never exceeds it by more than 1 %.
//! * A pure-pursuit kinematic pursuer with turning radius `R > l`: an evader that reaches the
//!   centre of the pursuer's turning circle and circles near it is never captured, so the
//!   adversary must find an escape.
//! * A pursuer that drives straight: its path is known in advance, and in its own (moving) frame
//!   the capture disk stands still while the evader's velocity ranges over a disk of radius `w2`
//!   about `(−w1, 0)`; the latest capture over straight evader paths is a closed form (the
//!   first root of a quadratic, maximised over the heading), which the adversary must reach.

use chauffeur::adversary::{
    Arena, CandidateGames, ChallengeSettings, Evader, Fidelity, Play, ScenarioArena, TraceSample, challenge,
};
use chauffeur::frame::{Point, Pose};
use chauffeur::plan::{GameSet, Plan};
use chauffeur::sim::{
    Action, Measurement, Pair, Pursuer, Sample, Simulation, SimulationSettings, Unicycle, UnicycleRecord,
};

/// A kinematic pursuer whose curvature is a function of what it sees.
#[derive(Clone, Copy)]
struct Steering(fn(&Measurement, Point, f64) -> f64);

impl Pursuer<f64> for Steering {
    fn act(&mut self, m: &Measurement, evader: Point) -> Action<f64> {
        Action::input((self.0)(m, evader, R))
    }
}

/// The kinematic pursuers' speed, turning radius, capture radius and the evader's speed (the
/// paper's), m/s and m.
const W1: f64 = 2.0;
const R: f64 = 2.0;
const L: f64 = 0.5;
const W2: f64 = 0.5;

/// Full turn toward the evader (a bang–bang pure pursuit).
fn pure_pursuit(m: &Measurement, evader: Point, r: f64) -> f64 {
    let los = (evader.y - m.pose.position.y).atan2(evader.x - m.pose.position.x);
    let bearing =
        (los - m.pose.heading + std::f64::consts::PI).rem_euclid(std::f64::consts::TAU) - std::f64::consts::PI;
    // Within a thousandth of a radian it holds the line (no chatter about it).
    (bearing / 1e-3).clamp(-1.0, 1.0) / r
}

fn straight(_: &Measurement, _: Point, _: f64) -> f64 {
    0.0
}

/// A kinematic pursuer against any evader, from a start.
struct Kinematic {
    steering: Steering,
    pursuer: [f64; 3],
    evader: Point,
    time_limit: f64,
}

impl Arena for Kinematic {
    fn play(&self, evader: &Evader, _fidelity: Fidelity, trace: bool) -> Play {
        let settings = SimulationSettings {
            control_period: 1e-3,
            plant_step: 1e-3,
            capture_radius: L,
            time_limit: self.time_limit,
            evader_speed: W2,
            integrator: Default::default(),
        };
        let policy = evader.policy().expect("the kinematic arena offers no own evader");
        let players = Pair { pursuer: self.steering, evader: policy };
        let mut sim =
            Simulation::new(Unicycle { speed: W1, min_radius: R }, players, settings, self.pursuer, self.evader);
        let mut rows: Vec<Sample<UnicycleRecord>> = Vec::new();
        let r = if trace { sim.run(&mut rows) } else { sim.run(&mut ()) };
        let trace = rows
            .iter()
            .map(|s| TraceSample {
                t: s.t,
                pursuer: Pose { position: Point::new(s.px, s.py), heading: s.phi },
                evader: Point::new(s.ex, s.ey),
            })
            .collect();
        Play { capture_time: r.capture_time(), trace }
    }
    fn time_limit(&self) -> f64 {
        self.time_limit
    }
    fn candidates(&self) -> Vec<Evader> {
        vec![Evader::Flee]
    }
    fn control_period(&self) -> f64 {
        1e-3
    }
}

#[test]
fn the_best_response_to_stage_1_is_the_game_s_value() {
    let s = chauffeur::paper::Stage::Classical.scenario();
    let plan = Plan::new(&s).unwrap();
    let games = plan.games(GameSet::default()).unwrap();
    let value = chauffeur::plan::game_value_at_start(&s, games.classical.as_ref().unwrap()).unwrap();
    let arena = ScenarioArena::new(&s, games, CandidateGames::NONE).unwrap();
    let settings = ChallengeSettings { budget: 600, ..Default::default() };
    let c = challenge(&arena, &settings, &mut |_| {}).unwrap();
    let worst = c.worst_time().expect("Stage 1 captures every evader from the paper's start");
    let own = c.time_against("own game's evader").unwrap().unwrap();
    eprintln!("T = {value}, own {own}, worst {worst} by {}: {:?}", c.worst_evader(), c.tried);
    // The grid's value is within its error estimate of the game's (about 0.01 s on the presets'
    // 401² grid, README "Convergence"), and the run's capture is sampled each millisecond.
    assert!(worst >= value - 0.02, "worst {worst} below T = {value}");
    assert!(worst <= 1.01 * value, "worst {worst} above T = {value} by more than 1 %");
    assert!(worst >= own);
    // The winner, as a scenario with a knot per control period, re-plays its run.
    let replay = arena.scenario_against(&c.worst_schedule);
    let again = chauffeur::run::run_scenario(&replay, arena.games().classical.clone(), &mut ()).unwrap();
    assert_eq!(again.capture_time, c.worst_schedule_time, "the scenario re-plays the schedule to the bit");
    assert!((again.capture_time.unwrap() - worst).abs() < 1e-9, "{:?} against {worst}", again.capture_time);
}

#[test]
fn pure_pursuit_is_escaped() {
    let arena = Kinematic {
        steering: Steering(pure_pursuit),
        pursuer: [0.0, 1.0, std::f64::consts::FRAC_PI_2],
        evader: Point::new(0.0, 0.0),
        time_limit: 20.0,
    };
    // Flight is captured: the search must find the way into the turning circle.
    let flee = arena.play(&Evader::Flee, Fidelity::Search, false).capture_time;
    assert!(flee.is_some(), "flight escapes pure pursuit; the case tests nothing");
    let settings = ChallengeSettings { budget: 2000, ..Default::default() };
    let c = challenge(&arena, &settings, &mut |_| {}).unwrap();
    eprintln!("flee {flee:?}; {:?} after {} evaluations", c.tried, c.evaluations);
    assert_eq!(c.worst_time(), None, "no escape found in {} evaluations: {:?}", c.evaluations, c.tried);
}

/// The capture of an evader on a straight line at heading `theta` (world frame) by the straight
/// pursuer from the origin heading +x, the evader starting at `e0`: the first root of
/// `|e0 + t·(w2·u − w1·e_x)| = l` (`None` if the line misses the capture disk).
fn straight_line_capture(e0: [f64; 2], theta: f64) -> Option<f64> {
    let (vx, vy) = (W2 * theta.cos() - W1, W2 * theta.sin());
    let (a, b, c) = (vx * vx + vy * vy, 2.0 * (e0[0] * vx + e0[1] * vy), e0[0] * e0[0] + e0[1] * e0[1] - L * L);
    let disc = b * b - 4.0 * a * c;
    (disc >= 0.0).then(|| (-b - disc.sqrt()) / (2.0 * a)).filter(|t| *t >= 0.0)
}

#[test]
fn a_straight_pursuer_s_worst_case_is_found() {
    // Off the pursuer's line, so that flight (along the turning line of sight) is not the answer.
    let e0 = [0.8, 0.3];
    // Every heading is captured from here: the evader's velocities relative to the pursuer make a
    // cone about −e_x of half-angle asin(w2/w1) = 14.5°, within the capture disk's as seen from
    // e0 (35.8° about the line to it, 20.6° off −e_x: 0.7° to spare). The latest over a fine
    // sweep: 0.320 s, where flight gives 0.299 s.
    let n = 200_000;
    let analytic = (0..n)
        .map(|k| straight_line_capture(e0, std::f64::consts::TAU * k as f64 / n as f64).expect("every line hits"))
        .fold(0.0, f64::max);
    let arena = Kinematic {
        steering: Steering(straight),
        pursuer: [0.0, 0.0, 0.0],
        evader: Point::new(e0[0], e0[1]),
        time_limit: 20.0,
    };
    let flee = arena.play(&Evader::Flee, Fidelity::Search, false).capture_time.unwrap();
    let settings = ChallengeSettings { budget: 2000, ..Default::default() };
    let c = challenge(&arena, &settings, &mut |_| {}).unwrap();
    let worst = c.worst_time().expect("captured");
    eprintln!("analytic {analytic}, flee {flee}, worst {worst}, {:?}", c.tried);
    assert!(flee < analytic - 0.01, "flight {flee} is already the worst case {analytic}: the case tests nothing");
    // The schedule, relative to the turning line of sight, draws the straight line only to its
    // knots' linear interpolation (measured 3·10⁻⁷ s short).
    assert!(worst >= analytic - 1e-4, "worst {worst} below the straight-line optimum {analytic}");
    assert!(worst <= analytic * 1.01, "worst {worst} above the straight-line optimum {analytic}");
}
