//! The traction-optimal pursuer: the slip robot playing the
//! optimal play of the game under the traction limit ([`crate::game::traction`], variant A),
//! against the evader playing that game's optimal evasion.
//!
//! Each control period the pursuer reads its pose and forward speed, forms the reduced state
//! (the evader in its frame), and asks the game for both players' choice
//! ([`TractionValue::play`]): the tangential acceleration and the yaw rate it wants. The Stage 2
//! controller ([`IoController`], input–output linearization with the per-wheel force bias) tracks
//! them: the yaw rate directly, the acceleration as the speed target `v + 2·a_t/p` (the
//! double-pole speed law with pole `p` then settles at `v̇ = a_t`). The torques are fitted into
//! their bound keeping their difference, the yaw moment, first
//! ([`crate::control::io_linearization::allocate`], as Stage 3 does): braking into a turn, the
//! lateral force's moment `F3·d` about the centre opposes the turn and takes part of the wheels'
//! torque difference, which variant A does not model; clipping each wheel on its own would
//! give up the turn, this gives up braking. The controller sees measurements only, never the
//! plant's forces.
//!
//! Off the game's plane (the evader beyond 90 % of its half-width along either axis of the
//! pursuer's frame, where the grid's values are clamped) both players fall back: the pursuer
//! closes in at its limits, turning toward the evader, and the evader runs straight away.
//!
//! Variant A turns instantly and has no slip-angle dynamics, so the plant lags it: its capture
//! time is measured against `T*`, not equal to it.
//!
//! Given a variant-B game (a saved one with `run --game`, or from the library; the preset solves
//! variant A), the pursuer reads its measured yaw rate into the game's state and tracks the
//! play's yaw acceleration `α` with the yaw-rate law's reference `r + 2α/p` (the double pole then
//! settles at `ṙ = α`), and the evader sees the same yaw rate. Measured from the paper's start
//! with the preset's poles: capture at 3.698 s on μ = 0.3 on the standard 85² × 17 × 17 game (its
//! `T*` 3.631 s, itself 5 % above the extrapolated optimum) and 4.095 s on μ = 0.2 (`T*` 4.105 s);
//! variant A's play gives 3.524 and 4.115 s. The plant builds its lateral force up over about
//! 0.3 s of slip-angle dynamics, which neither variant models, and a B grid fine enough to play
//! near its optimum costs minutes instead of seconds, so the preset keeps variant A.

use super::feedback::{BIAS_TIME_CONSTANT, IoController, Reference};
use super::io_linearization::WheelForceBias;
use crate::frame::{Point, Pose};
use crate::game::reduced;
use crate::game::traction::{TractionValue, Variant};
use crate::robot::Torques;
use crate::sim::{Action, EvaderPolicy, Measurement, Players, Segment};
use std::sync::Arc;

/// Yaw rates below this are a straight run in the recorded segment, rad/s.
pub const STRAIGHT_YAW_RATE: f64 = 0.05;

/// Both players of the game under the traction limit: the slip robot's controller and the
/// optimal evader (or another evader policy), sharing one solved game.
pub struct TractionOptimalPlay {
    /// The tracking controller.
    pub controller: IoController,
    /// The solved game (variant A or B).
    pub game: Arc<TractionValue>,
    /// The evader's policy when it does not play the game's optimal evasion.
    pub evader: Option<Box<dyn EvaderPolicy + Send>>,
    bias: WheelForceBias,
    /// The pursuer's last measured forward speed (the optimal evader sees it), m/s.
    speed: f64,
    /// The pursuer's last measured yaw rate (variant B's evader sees it), rad/s.
    yaw_rate: f64,
    start_speed: f64,
}

impl TractionOptimalPlay {
    /// Both players, the pursuer starting at `speed`; `evader` `None` plays the optimal evasion.
    pub fn new(
        controller: IoController,
        game: Arc<TractionValue>,
        speed: f64,
        evader: Option<Box<dyn EvaderPolicy + Send>>,
    ) -> Self {
        Self { controller, game, evader, bias: WheelForceBias::default(), speed, yaw_rate: 0.0, start_speed: speed }
    }

    fn speed_in_game(&self, v: f64) -> f64 {
        v.clamp(self.game.limits.min_speed, self.game.limits.top_speed)
    }

    /// Whether the reduced state lies well inside the game's plane (beyond
    /// [`GRID_MARGIN`]·extent its values are the edge's, clamped, and say nothing).
    fn on_grid(&self, z: [f64; 2]) -> bool {
        on_plane(&self.game, z)
    }

    /// Far from the evader (off the game's plane): closing in at the limits, the yaw rate
    /// [`FAR_TURN_GAIN`]·bearing within the traction's turn rate, accelerating when the evader
    /// is ahead and braking to turn when it is behind. `(accel, yaw rate)`.
    fn close_in(&self, z: [f64; 2], v: f64) -> (f64, f64) {
        let l = &self.game.limits;
        let bearing = z[1].atan2(z[0]);
        let turn = l.traction_accel.min(l.max_yaw_rate * v) / v;
        let w = (FAR_TURN_GAIN * bearing).clamp(-turn, turn);
        let a = if bearing.abs() < std::f64::consts::FRAC_PI_2 { 1.0 } else { -1.0 } * l.tangential_accel();
        (a, w)
    }
}

/// The part of the game's plane whose optimal play is used (the edge's values are clamped).
pub const GRID_MARGIN: f64 = 0.9;

/// Whether the reduced state `z` lies within [`GRID_MARGIN`] of the game's plane.
fn on_plane(game: &TractionValue, z: [f64; 2]) -> bool {
    let e = GRID_MARGIN * game.grid.plane.extent;
    z[0].abs() <= e && z[1].abs() <= e
}

/// The game's optimal evasion (world heading, rad) against a pursuer at `pursuer` with forward
/// speed `speed` (clamped into the game's band) and yaw rate `yaw_rate`; off the game's plane,
/// straight away from the pursuer.
fn evasion(game: &TractionValue, pursuer: &Pose, evader: Point, speed: f64, yaw_rate: f64) -> f64 {
    let z = reduced(pursuer, evader);
    if !on_plane(game, z) {
        return pursuer.heading + z[1].atan2(z[0]);
    }
    let v = speed.clamp(game.limits.min_speed, game.limits.top_speed);
    pursuer.heading + game.play(z, v, yaw_rate).evader_heading
}

/// Yaw rate per radian of bearing when closing in from off the game's plane, 1/s.
pub const FAR_TURN_GAIN: f64 = 4.0;

impl Players<Torques> for TractionOptimalPlay {
    fn pursue(&mut self, m: &Measurement, evader: Point) -> Action<Torques> {
        self.speed = m.forward_speed;
        self.yaw_rate = m.yaw_rate;
        let z = reduced(&m.pose, evader);
        let v = self.speed_in_game(m.forward_speed);
        let wheel_forces = self.game.variant == Variant::WheelForces;
        let (accel, turn) = if self.on_grid(z) {
            let play = self.game.play(z, v, m.yaw_rate);
            if wheel_forces {
                // Variant B's control is the yaw acceleration α: the double-pole yaw-rate law
                // settles at ṙ = p·(r_ref − r)/2, so r_ref = r + 2α/p.
                (play.accel, m.yaw_rate + 2.0 * play.turn / self.controller.gains.yaw_rate_pole)
            } else {
                (play.accel, play.turn)
            }
        } else {
            self.close_in(z, v)
        };
        let c = &self.controller;
        // The double-pole speed law ν = −2p·v̇ − p²·(v − v_ref) settles at v̇ = p·(v_ref − v)/2.
        let speed = m.forward_speed + 2.0 * accel / c.gains.speed_pole;
        let reference = Reference::YawRate { speed, yaw_rate: turn };
        let bias = self.bias.update(&c.model, m, m.period, BIAS_TIME_CONSTANT);
        // The yaw moment first, as in Stage 3: at the torque bound the turn the game asks for is
        // kept and the braking or drive gives way.
        let (tau, predicted) = c.torques_allocated(m, &reference, bias, true);
        self.bias.record(m, tau, predicted);
        let segment = if turn.abs() > STRAIGHT_YAW_RATE { Segment::Curve } else { Segment::Straight };
        Action { input: tau, segment: Some(segment), diagnostics: Default::default() }
    }

    fn evade(&mut self, t: f64, evader: Point, pursuer: &Pose) -> f64 {
        if let Some(policy) = self.evader.as_mut() {
            return policy.heading(t, evader, pursuer);
        }
        evasion(&self.game, pursuer, evader, self.speed, self.yaw_rate)
    }

    fn reset(&mut self) {
        self.bias = WheelForceBias::default();
        self.speed = self.start_speed;
        self.yaw_rate = 0.0;
        if let Some(policy) = self.evader.as_mut() {
            policy.reset();
        }
    }
}

/// The optimal evasion of the game under the traction limit against *any* pursuer, as an
/// [`EvaderPolicy`]: what lets a game's evader face a pursuer that does not play that game (the
/// adversary's candidates, [`crate::adversary`]).
///
/// The evader sees the pursuer's pose only (as every evader policy does), so it estimates the
/// game's other state from successive poses: the forward speed from the displacement along the
/// mean heading over the last sample, and the yaw rate (variant B) from the heading's change.
/// Off the game's plane it runs straight away, as [`TractionOptimalPlay`]'s evader.
pub struct TractionEvasion {
    /// The solved game (variant A or B).
    pub game: Arc<TractionValue>,
    start_speed: f64,
    speed: f64,
    yaw_rate: f64,
    last: Option<(f64, Pose)>,
}

impl TractionEvasion {
    /// The evader of `game`, which assumes the pursuer starts at `speed`, m/s.
    pub fn new(game: Arc<TractionValue>, speed: f64) -> Self {
        Self { game, start_speed: speed, speed, yaw_rate: 0.0, last: None }
    }
}

impl EvaderPolicy for TractionEvasion {
    fn heading(&mut self, t: f64, evader: Point, pursuer: &Pose) -> f64 {
        if let Some((t0, p0)) = self.last {
            let dt = t - t0;
            if dt > 0.0 {
                let mean = 0.5 * (p0.heading + pursuer.heading);
                let (sin, cos) = mean.sin_cos();
                let dx = pursuer.position.x - p0.position.x;
                let dy = pursuer.position.y - p0.position.y;
                self.speed = (dx * cos + dy * sin) / dt;
                self.yaw_rate = (pursuer.heading - p0.heading) / dt;
            }
        }
        self.last = Some((t, *pursuer));
        evasion(&self.game, pursuer, evader, self.speed, self.yaw_rate)
    }

    fn reset(&mut self) {
        self.speed = self.start_speed;
        self.yaw_rate = 0.0;
        self.last = None;
    }
}
