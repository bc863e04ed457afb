//! Guidance: the classical game's optimal play turned into the nominal action of a pursuer at
//! every control sample — straight or a turn, its direction and rate — and the evader's optimal
//! evasion. Any pursuer (kinematic or slipping) can use it; it depends only on poses.

use crate::frame::{Point, Pose, Turn};
use crate::game::GameParams;
use crate::game::solver::ValueFunction;
use crate::game::strategy::{Play, StrategySettings};
use crate::sim::{Action, EvaderPolicy, Measurement, Pursuer, Segment};
use std::cell::Cell;
use std::rc::Rc;
use std::sync::Arc;

/// The game's optimal play as guidance.
#[derive(Debug, Clone)]
pub struct Guidance {
    /// The solved game (shared: solving is the expensive part).
    pub value: Arc<ValueFunction>,
    /// Strategy settings.
    pub settings: StrategySettings,
    /// The last question and answer, shared by the clones of one run: the pursuer and the
    /// evader's policy ask the same question at every sample. A run lives on one thread, so the
    /// cache is an `Rc<Cell>` (a `Mutex` cost 4 % of a Stage 3 run); hence `Guidance` is not
    /// `Send`: build one per run from the shared `Arc<ValueFunction>` (cheap).
    last: Rc<Cell<Option<LastAdvice>>>,
}

/// A question to guidance (the bits of the pursuer's pose and the evader's position) and its answer.
type LastAdvice = ([u64; 5], Advice);

/// What guidance tells a pursuer.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Advice {
    /// The game's optimal play at the current reduced state.
    pub play: Play,
    /// Straight or curve.
    pub segment: Segment,
    /// Turn direction on a curve.
    pub turn: Option<Turn>,
    /// Nominal yaw rate `w1·u/R`, rad/s.
    pub yaw_rate: f64,
    /// The reduced state `z` (evader in the pursuer's frame), m.
    pub reduced: [f64; 2],
}

impl Guidance {
    /// Guidance from a solved game.
    pub fn new(value: Arc<ValueFunction>, settings: StrategySettings) -> Self {
        Self { value, settings, last: Rc::default() }
    }

    /// The game parameters.
    pub fn game(&self) -> &GameParams {
        &self.value.game
    }

    /// The advice for a pursuer at `pose` against an evader at `evader`.
    pub fn advise(&self, pose: &Pose, evader: Point) -> Advice {
        let key = [pose.position.x, pose.position.y, pose.heading, evader.x, evader.y].map(f64::to_bits);
        // Compared word by word (`==` on the array is a `memcmp` call, 2 % of a Stage 3 run).
        if let Some((k, a)) = self.last.get()
            && k.iter().zip(&key).fold(0, |acc, (a, b)| acc | (a ^ b)) == 0
        {
            return a;
        }
        let a = self.compute(pose, evader);
        self.last.set(Some((key, a)));
        a
    }

    fn compute(&self, pose: &Pose, evader: Point) -> Advice {
        let z = crate::game::reduced(pose, evader);
        let play = self.value.play(z, &self.settings);
        let turn = match play.segment {
            Segment::Straight => None,
            Segment::Curve => Some(if play.turn > 0.0 { Turn::Left } else { Turn::Right }),
        };
        Advice { play, segment: play.segment, turn, yaw_rate: self.game().max_turn_rate() * play.turn, reduced: z }
    }
}

/// The evader's optimal evasion: heading along the gradient of the game's tube.
#[derive(Debug, Clone)]
pub struct OptimalEvasion(pub Guidance);

impl EvaderPolicy for OptimalEvasion {
    fn heading(&mut self, _t: f64, evader: Point, pursuer: &Pose) -> f64 {
        let a = self.0.advise(pursuer, evader);
        pursuer.heading + a.play.evader_heading
    }
}

/// The kinematic pursuer of Stage 1: curvature `u/R` from the game's optimal play.
#[derive(Debug, Clone)]
pub struct ClassicalPursuer(pub Guidance);

impl Pursuer<f64> for ClassicalPursuer {
    fn act(&mut self, m: &Measurement, evader: Point) -> Action<f64> {
        let a = self.0.advise(&m.pose, evader);
        Action { input: a.play.turn / self.0.game().turn_radius, segment: Some(a.segment), f3_hat: None }
    }
}

/// One closed-loop play of the classical game from reduced state `z0`: the kinematic pursuer
/// and the evader both with the optimal strategies, sampled every `control_period`.
#[derive(Debug, Clone, PartialEq)]
pub struct PlayOut {
    /// Times of the samples, s.
    pub t: Vec<f64>,
    /// Reduced states at the samples, m.
    pub reduced: Vec<[f64; 2]>,
    /// Capture time, s, if captured within the time limit.
    pub capture_time: Option<f64>,
}

/// Plays the game out from reduced state `z0` (pursuer at the origin heading +x).
pub fn play_out(guidance: &Guidance, z0: [f64; 2], control_period: f64, time_limit: f64) -> PlayOut {
    use crate::sim::{SimulationSettings, Unicycle, simulate};
    let g = *guidance.game();
    let body = Unicycle { speed: g.pursuer_speed, min_radius: g.turn_radius };
    let settings = SimulationSettings {
        control_period,
        plant_step: control_period,
        capture_radius: g.capture_radius,
        time_limit,
        evader_speed: g.evader_speed,
        integrator: Default::default(),
    };
    let mut rows = Vec::new();
    let mut pursuer = ClassicalPursuer(guidance.clone());
    let mut evader = OptimalEvasion(guidance.clone());
    let r = simulate(&body, &mut pursuer, &mut evader, &settings, [0.0, 0.0, 0.0], Point::new(z0[0], z0[1]), &mut rows);
    let reduced = rows
        .iter()
        .map(|s| {
            let pose = Pose { position: Point::new(s.px, s.py), heading: s.phi };
            crate::game::reduced(&pose, Point::new(s.ex, s.ey))
        })
        .collect();
    PlayOut { t: rows.iter().map(|s| s.t).collect(), reduced, capture_time: r.capture_time() }
}
