//! The Stage 2 pursuer: the game's guidance followed on the slip model by input–output
//! linearization ([`super::io_linearization`]).
//!
//! * **Curve** segments: outputs `(v, φ̇)`, references `v_ref` and `φ̇_ref = u·v/R` with the
//!   guidance's turn `u` (`±1` on a full turn: `±v/R`, the paper's).
//! * **Straight** segments: outputs `(v, φ)`, the heading reference is the heading the nominal path
//!   holds: on the run away, the measured heading when the segment starts, advanced at the nominal
//!   rate `u·v/R` of the guidance (0 on a pure straight); on the tail chase near the universal line
//!   ahead, the direction of the evader (the nominal pursuer keeps it on its nose). The kinematic
//!   chase law's high-gain turn would make a lagging, slipping robot hunt around the line.
//!
//! *Model error.* The linearizing law cancels the wheels' fast slip dynamics with the model's
//! wheel forces; a wrong μ there sets a wrong equilibrium torque and the turn is lost. A
//! [`WheelForceBias`] learns, from the measured wheel accelerations and the applied torques, what
//! the model misses in each wheel's force (time constant [`BIAS_TIME_CONSTANT`]) and the law uses
//! the corrected forces; on the exact model it stays near zero.
//!
//! Switching is smooth: the torques map to force *rates* (relative degree ≥ 2), so a jump of `ν`
//! at a switch moves the torques by `Δν·M/g ≈ 10⁻² N·m`, and the heading reference starts at the
//! measured heading (zero error).

use super::io_linearization::{IoGains, OutputDynamics, WheelForceBias, saturate, second_order, third_order};
use crate::frame::Point;
use crate::guidance::{Advice, Guidance, GuidedPursuer, impl_pursuer_by_guidance};
use crate::robot::{SlipRobot, Torques};
use crate::sim::{Action, Measurement, Pursuer, Segment};

/// Wraps an angle into (−π, π].
pub fn wrap_angle(a: f64) -> f64 {
    let t = std::f64::consts::TAU;
    let w = a - t * (a / t).round();
    if w <= -std::f64::consts::PI { w + t } else { w }
}

/// What the linearizing controller tracks during one control period.
#[derive(Debug, Clone, Copy, PartialEq)]
pub enum Reference {
    /// Curve segment: outputs `(v, φ̇)`.
    YawRate {
        /// Forward speed, m/s.
        speed: f64,
        /// Yaw rate, rad/s.
        yaw_rate: f64,
    },
    /// Straight segment: outputs `(v, φ)`.
    Heading {
        /// Forward speed, m/s.
        speed: f64,
        /// Heading, rad.
        heading: f64,
        /// Rate at which the reference heading moves, rad/s.
        rate: f64,
    },
}

/// The input–output linearizing torque law with its model, gains and bound.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct IoController {
    /// The controller's model of the plant (its own parameters).
    pub model: SlipRobot,
    /// Gains.
    pub gains: IoGains,
    /// Torque bound, N·m.
    pub torque_limit: f64,
}

impl IoController {
    /// The saturated torques that impose the designed error dynamics on the reference.
    pub fn torques(&self, m: &Measurement, reference: &Reference) -> Torques {
        self.torques_with_bias(m, reference, [0.0, 0.0]).0
    }

    /// The same with the wheel forces corrected by `bias` (N), and the model's prediction of the
    /// mean wheel forces over the hold.
    pub fn torques_with_bias(&self, m: &Measurement, reference: &Reference, bias: [f64; 2]) -> (Torques, [f64; 2]) {
        self.torques_allocated(m, reference, bias, false)
    }

    /// [`IoController::torques_with_bias`], with the torques fitted into the bound either each
    /// on its own (`yaw_first = false`, Stage 2) or keeping their difference — the yaw moment —
    /// first ([`crate::control::io_linearization::allocate`]).
    pub fn torques_allocated(
        &self,
        m: &Measurement,
        reference: &Reference,
        bias: [f64; 2],
        yaw_first: bool,
    ) -> (Torques, [f64; 2]) {
        let od = OutputDynamics::measured(&self.model, m, self.gains.gain_floor, bias);
        let g = &self.gains;
        let (nu_v, nu_r) = match *reference {
            Reference::YawRate { speed, yaw_rate } => (
                second_order(g.speed_pole, od.v, od.v_dot, speed),
                second_order(g.yaw_rate_pole, od.r, od.r_dot, yaw_rate),
            ),
            Reference::Heading { speed, heading, rate } => (
                second_order(g.speed_pole, od.v, od.v_dot, speed),
                third_order(g.heading_pole, wrap_angle(m.pose.heading - heading), od.r - rate, od.r_dot),
            ),
        };
        let hold = od.hold(m.period);
        let wanted = od.torques_for(&self.model, [nu_v, nu_r], &hold);
        let tau = if yaw_first {
            super::io_linearization::allocate(wanted.tau1, wanted.tau2, self.torque_limit)
        } else {
            saturate(wanted, self.torque_limit)
        };
        (tau, od.predicted_mean_forces(tau, &hold))
    }
}

/// The heading the nominal path holds on a straight run: the measured heading when the segment
/// starts, advanced at the guidance's nominal rate (shared by Stages 2 and 3).
#[derive(Debug, Clone, Copy, PartialEq, Default)]
pub struct HeadingHold {
    /// The reference heading and the time it was last advanced.
    reference: Option<(f64, f64)>,
}

impl HeadingHold {
    /// Forgets the reference (leaving a straight segment).
    pub fn release(&mut self) {
        self.reference = None;
    }

    /// The reference heading at time `t`, moving at `rate`.
    pub fn reference(&mut self, t: f64, heading: f64, rate: f64) -> f64 {
        let phi_ref = match self.reference {
            Some((phi, t0)) => phi + rate * (t - t0),
            None => heading,
        };
        self.reference = Some((phi_ref, t));
        phi_ref
    }
}

/// The reference that follows the guidance: the paper's segments, as in the module docs.
pub fn guided_reference(
    advice: &Advice,
    m: &Measurement,
    speed: f64,
    turn_radius: f64,
    hold: &mut HeadingHold,
) -> (Reference, Segment) {
    let rate = advice.play.turn * m.forward_speed.max(0.0) / turn_radius;
    match (advice.play.chase_bearing, advice.segment) {
        (Some(bearing), _) => {
            hold.release();
            (Reference::Heading { speed, heading: m.pose.heading + bearing, rate: 0.0 }, Segment::Straight)
        }
        (None, Segment::Curve) => {
            hold.release();
            (Reference::YawRate { speed, yaw_rate: rate }, Segment::Curve)
        }
        (None, Segment::Straight) => {
            let heading = hold.reference(m.t, m.pose.heading, rate);
            (Reference::Heading { speed, heading, rate }, Segment::Straight)
        }
    }
}

/// The input–output linearizing pursuer of Stage 2.
#[derive(Debug, Clone)]
pub struct FeedbackPursuer {
    /// The torque law.
    pub controller: IoController,
    /// Guidance from the classical game.
    pub guidance: Guidance,
    /// Desired forward speed, m/s.
    pub speed_ref: f64,
    hold: HeadingHold,
    bias: WheelForceBias,
}

/// Time constant of the wheel-force bias, s.
pub const BIAS_TIME_CONSTANT: f64 = 0.01;

impl FeedbackPursuer {
    /// A pursuer from its parts.
    pub fn new(controller: IoController, guidance: Guidance, speed_ref: f64) -> Self {
        Self { controller, guidance, speed_ref, hold: HeadingHold::default(), bias: WheelForceBias::default() }
    }
}

impl GuidedPursuer<Torques> for FeedbackPursuer {
    fn guidance(&self) -> &Guidance {
        &self.guidance
    }

    fn act_advised(&mut self, m: &Measurement, _evader: Point, advice: &Advice) -> Action<Torques> {
        let r = self.guidance.game().turn_radius;
        let (reference, segment) = guided_reference(advice, m, self.speed_ref, r, &mut self.hold);
        let c = &self.controller;
        let bias = self.bias.update(&c.model, m, m.period, BIAS_TIME_CONSTANT);
        let (tau, predicted) = c.torques_with_bias(m, &reference, bias);
        self.bias.record(m, tau, predicted);
        Action { input: tau, segment: Some(segment), diagnostics: Default::default() }
    }

    fn reset(&mut self) {
        self.hold = HeadingHold::default();
        self.bias = WheelForceBias::default();
    }
}

impl_pursuer_by_guidance!(FeedbackPursuer, Torques);

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn wrap_angle_maps_into_the_half_open_interval() {
        let tau = std::f64::consts::TAU;
        for (a, w) in [(0.0, 0.0), (3.5, 3.5 - tau), (-3.5, -3.5 + tau), (7.0, 7.0 - tau)] {
            assert!((wrap_angle(a) - w).abs() < 1e-12);
        }
        assert_eq!(wrap_angle(-std::f64::consts::PI), std::f64::consts::PI);
    }
}
