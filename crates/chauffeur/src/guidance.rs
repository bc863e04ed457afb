//! Guidance: the classical game's optimal play turned into the nominal action of a pursuer at
//! every control sample — straight or a turn, its direction and rate — and the evader's optimal
//! evasion. Any pursuer (kinematic or slipping) can use it; it depends only on poses. The
//! pursuers that follow it live in [`crate::control`].

use crate::frame::{Point, Pose, Turn};
use crate::game::GameParams;
use crate::game::solver::ValueFunction;
use crate::game::strategy::{Play, StrategySettings};
use crate::sim::{Action, EvaderPolicy, Measurement, Players, Segment};
use std::sync::Arc;

/// The game's optimal play as guidance. It holds no run state, so one value (or its clones, which
/// share the solved game) serves any number of runs on any threads: `Guidance` is `Send + Sync`.
#[derive(Debug, Clone)]
pub struct Guidance {
    /// The solved game (shared: solving is the expensive part).
    pub value: Arc<ValueFunction>,
    /// Strategy settings.
    pub settings: StrategySettings,
}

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
    /// `(sin ψ, cos ψ)` of the evader's optimal heading `ψ` in the world frame: the play's
    /// direction turned by the pursuer's heading, whose `sin_cos` the reduced state needed.
    pub evader_sin_cos: (f64, f64),
}

impl Guidance {
    /// Guidance from a solved game.
    pub fn new(value: Arc<ValueFunction>, settings: StrategySettings) -> Self {
        Self { value, settings }
    }

    /// The game parameters.
    pub fn game(&self) -> &GameParams {
        &self.value.game
    }

    /// The advice for a pursuer at `pose` against an evader at `evader`.
    pub fn advise(&self, pose: &Pose, evader: Point) -> Advice {
        self.advise_trig(pose, pose.heading.sin_cos(), evader)
    }

    /// [`Guidance::advise`] with `(sin φ, cos φ)` of the pursuer's heading given (a
    /// measurement's, [`Measurement::heading_trig`]).
    #[inline]
    pub fn advise_trig(&self, pose: &Pose, (s, c): (f64, f64), evader: Point) -> Advice {
        let z = crate::game::reduced_trig(pose, (s, c), evader);
        let play = self.value.play(z, &self.settings);
        let [dx, dy] = play.evader_direction;
        let turn = match play.segment {
            Segment::Straight => None,
            Segment::Curve => Some(if play.turn > 0.0 { Turn::Left } else { Turn::Right }),
        };
        Advice {
            play,
            segment: play.segment,
            turn,
            yaw_rate: self.game().max_turn_rate() * play.turn,
            reduced: z,
            evader_sin_cos: (s * dx + c * dy, c * dx - s * dy),
        }
    }
}

/// The evader's optimal evasion: heading along the gradient of the game's tube.
#[derive(Debug, Clone)]
pub struct OptimalEvasion(pub Guidance);

impl EvaderPolicy for OptimalEvasion {
    fn heading(&mut self, _t: f64, evader: Point, pursuer: &Pose) -> f64 {
        let a = self.0.advise(pursuer, evader);
        pursuer.heading + a.play.evader_heading()
    }
    fn heading_sin_cos(&mut self, _t: f64, evader: Point, pursuer: &Pose) -> (f64, f64) {
        self.0.advise(pursuer, evader).evader_sin_cos
    }
}

/// A pursuer that follows [`Guidance`]: it decides from the advice at its measured pose. Any
/// such pursuer is a [`Pursuer`](crate::sim::Pursuer) that asks its guidance itself, and pairs with the optimal evader
/// of the same game in [`OptimalPlay`], which asks once per sample for both.
pub trait GuidedPursuer<I> {
    /// The guidance it follows.
    fn guidance(&self) -> &Guidance;
    /// Decides the input for the period starting at `m.t`, given the advice at `m.pose`.
    fn act_advised(&mut self, m: &Measurement, evader: Point, advice: &Advice) -> Action<I>;
    /// Forgets the state of a run.
    fn reset(&mut self) {}
}

/// Implements [`Pursuer`](crate::sim::Pursuer) for a [`GuidedPursuer`]: it asks its guidance at the measured pose.
macro_rules! impl_pursuer_by_guidance {
    ($t:ty, $input:ty) => {
        impl Pursuer<$input> for $t {
            fn act(&mut self, m: &Measurement, evader: Point) -> Action<$input> {
                let advice = GuidedPursuer::guidance(self).advise_trig(&m.pose, m.heading_trig(), evader);
                self.act_advised(m, evader, &advice)
            }
            fn reset(&mut self) {
                GuidedPursuer::reset(self)
            }
        }
    };
}
pub(crate) use impl_pursuer_by_guidance;

/// A guided pursuer and the optimal evader of the same game, paired explicitly: the pursuer is
/// asked first, at its measured pose, and the evader — who asks the same question when the
/// measured pose is the true one — reuses that answer. One guidance look-up per sample instead
/// of two; the answer is the same either way (a look-up is a pure function of the poses).
#[derive(Debug, Clone)]
pub struct OptimalPlay<P> {
    /// The pursuer.
    pub pursuer: P,
    /// The pursuer's question at this sample (pose and evader bits) and the answer.
    last: Option<([u64; 5], Advice)>,
}

impl<P> OptimalPlay<P> {
    /// Pairs `pursuer` with the optimal evader of its guidance's game.
    pub fn new(pursuer: P) -> Self {
        Self { pursuer, last: None }
    }

    /// The advice at the evader's question: the pursuer's answer when the question is the
    /// same (the measured pose is the true one), else a fresh look-up.
    fn evader_advice<I>(&mut self, evader: Point, pursuer: &Pose) -> Advice
    where
        P: GuidedPursuer<I>,
    {
        let key = question(pursuer, evader);
        match self.last.take() {
            // Compared word by word (`==` on the array is a `memcmp` call, 2 % of a Stage 3 run).
            Some((k, a)) if k.iter().zip(&key).fold(0, |acc, (a, b)| acc | (a ^ b)) == 0 => a,
            _ => self.pursuer.guidance().advise(pursuer, evader),
        }
    }
}

fn question(pose: &Pose, evader: Point) -> [u64; 5] {
    [pose.position.x, pose.position.y, pose.heading, evader.x, evader.y].map(f64::to_bits)
}

impl<I, P: GuidedPursuer<I>> Players<I> for OptimalPlay<P> {
    fn pursue(&mut self, m: &Measurement, evader: Point) -> Action<I> {
        let advice = self.pursuer.guidance().advise_trig(&m.pose, m.heading_trig(), evader);
        self.last = Some((question(&m.pose, evader), advice));
        self.pursuer.act_advised(m, evader, &advice)
    }

    fn evade(&mut self, _t: f64, evader: Point, pursuer: &Pose) -> f64 {
        pursuer.heading + self.evader_advice::<I>(evader, pursuer).play.evader_heading()
    }

    fn evade_sin_cos(&mut self, _t: f64, evader: Point, pursuer: &Pose) -> (f64, f64) {
        self.evader_advice::<I>(evader, pursuer).evader_sin_cos
    }

    fn reset(&mut self) {
        self.last = None;
        self.pursuer.reset();
    }
}
