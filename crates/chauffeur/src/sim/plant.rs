//! The slip robot as a body of the engine: the plant of Stages 2 and 3.

use super::interface::{Measurement, Vehicle};
use crate::frame::{Point, Pose, to_body_trig};
use crate::robot::{RobotState, SlipRobot, Torques};
use crate::tire::ShapeTable;
use serde::Serialize;
use std::sync::{Arc, OnceLock};

/// What the slip plant records at a control sample: its velocities, wheel spins, the torques
/// applied, the traction forces, the slips and the axle's speeds (signs as in [`crate::frame`]).
/// The field names are trajectory.csv's columns.
#[derive(Debug, Clone, Copy, PartialEq, Default, Serialize)]
pub struct SlipRecord {
    /// Velocity of `Pc`, world x, m/s.
    pub vx: f64,
    /// Velocity of `Pc`, world y, m/s.
    pub vy: f64,
    /// Yaw rate φ̇, rad/s.
    pub phidot: f64,
    /// Right wheel's spin rate θ̇1, rad/s.
    pub omega1: f64,
    /// Left wheel's spin rate θ̇2, rad/s.
    pub omega2: f64,
    /// Right wheel's applied torque τ1, N·m.
    pub tau1: f64,
    /// Left wheel's applied torque τ2, N·m.
    pub tau2: f64,
    /// Right wheel's longitudinal traction F1, N.
    #[serde(rename = "F1")]
    pub f1: f64,
    /// Left wheel's longitudinal traction F2, N.
    #[serde(rename = "F2")]
    pub f2: f64,
    /// Lateral traction F3 at `P0`, N (left positive).
    #[serde(rename = "F3")]
    pub f3: f64,
    /// Right wheel's slip ratio.
    pub sr1: f64,
    /// Left wheel's slip ratio.
    pub sr2: f64,
    /// Slip angle, rad.
    pub sa: f64,
    /// Forward speed of the axle centre `P0`, m/s.
    pub v: f64,
    /// Lateral slip velocity η̇ of `P0`, m/s.
    pub eta_dot: f64,
}

impl SlipRecord {
    /// The record of a sample from its state, the torques applied and the contact there (a
    /// plant with another tyre model builds its contact from its own forces).
    pub fn new(s: &RobotState, input: &Torques, c: &crate::robot::Contact) -> Self {
        SlipRecord {
            vx: s.vx,
            vy: s.vy,
            phidot: s.phidot,
            omega1: s.omega1,
            omega2: s.omega2,
            tau1: input.tau1,
            tau2: input.tau2,
            f1: c.forces.f1,
            f2: c.forces.f2,
            f3: c.forces.f3,
            sr1: c.slip.sr1,
            sr2: c.slip.sr2,
            sa: c.slip.sa,
            v: c.kinematics.v,
            eta_dot: c.kinematics.eta_dot,
        }
    }
}

/// The slipping robot with its actuators: the true plant.
///
/// It owns its lateral curve's [`ShapeTable`], from which every stage of an exponential step
/// reads the lateral force (the same function as the formula to `3·10⁻¹³` of the peak,
/// [`ShapeTable`]'s tests): built at the first such step (a fraction of a millisecond; a run with the RK4 integrator,
/// which evaluates the formula, never builds it) and shared by the plant's clones. A plant's physics
/// is its model's: [`SlipPlant::record`](Vehicle::record) and [`SlipRobot::contact`] evaluate the
/// formula itself.
#[derive(Debug, Clone)]
pub struct SlipPlant {
    model: SlipRobot,
    torque_limit: f64,
    lateral: Arc<OnceLock<Arc<ShapeTable>>>,
}

impl PartialEq for SlipPlant {
    /// Two plants are equal when their models and bounds are (the table is a function of the
    /// model).
    fn eq(&self, other: &Self) -> bool {
        self.model == other.model && self.torque_limit.to_bits() == other.torque_limit.to_bits()
    }
}

impl SlipPlant {
    /// The plant of a model (robot and surface) with the actuator bound `|τi| ≤ torque_limit`,
    /// N·m (∞: unbounded).
    pub fn new(model: SlipRobot, torque_limit: f64) -> Self {
        Self { model, torque_limit, lateral: Arc::new(OnceLock::new()) }
    }

    /// The true model (robot and surface).
    pub fn model(&self) -> &SlipRobot {
        &self.model
    }

    /// The actuator bound, N·m.
    pub fn torque_limit(&self) -> f64 {
        self.torque_limit
    }

    /// The plant of a model with a table of its lateral curve built elsewhere (a study builds
    /// one per curve for all its runs). A table of another curve is not used: the plant builds
    /// its own.
    pub fn with_lateral_table(model: SlipRobot, torque_limit: f64, table: Arc<ShapeTable>) -> Self {
        let lateral = OnceLock::new();
        if table.curve == model.surface.lateral {
            let _ = lateral.set(table);
        }
        Self { model, torque_limit, lateral: Arc::new(lateral) }
    }

    /// The lateral curve's table, built on first use.
    fn lateral_table(&self) -> &ShapeTable {
        self.lateral.get_or_init(|| Arc::new(ShapeTable::new(&self.model.surface.lateral)))
    }
}

/// `(sin δ, cos δ)` of a small turn: the Taylor series to `δ⁷` and `δ⁶` for `|δ| < 0.01` (the
/// first omitted terms are below 10⁻²⁰ there; a stage's turn is a few mrad), the library beyond.
/// Cheaper than the library's general routine, which the integrator would call three times a step.
#[inline]
fn small_turn_sin_cos(d: f64) -> (f64, f64) {
    if d.abs() < 0.01 {
        let d2 = d * d;
        (
            d * (1.0 - d2 / 6.0 * (1.0 - d2 / 20.0 * (1.0 - d2 / 42.0))),
            1.0 - d2 / 2.0 * (1.0 - d2 / 12.0 * (1.0 - d2 / 30.0)),
        )
    } else {
        d.sin_cos()
    }
}

impl Vehicle for SlipPlant {
    type State = [f64; 8];
    type Input = Torques;

    #[inline]
    fn derivative(&self, state: &[f64; 8], input: &Torques) -> [f64; 8] {
        self.model.derivative(&RobotState::from_array(state), *input).to_array()
    }

    fn pose(&self, state: &[f64; 8]) -> Pose {
        Pose { position: Point::new(state[0], state[1]), heading: state[2] }
    }

    fn measure(&self, t: f64, state: &[f64; 8]) -> Measurement {
        let s = RobotState::from_array(state);
        let trig = s.phi.sin_cos();
        let (u, w) = to_body_trig(trig, s.vx, s.vy);
        Measurement {
            t,
            pose: self.pose(state),
            forward_speed: u,
            lateral_speed: w,
            yaw_rate: s.phidot,
            wheel_spin: Some([s.omega1, s.omega2]),
            period: 0.0,
            heading_sin_cos: Some(trig),
        }
    }

    fn actuate(&self, input: Torques) -> Torques {
        let lim = self.torque_limit;
        // A NaN request (never produced by our controllers) is applied as zero torque.
        let clip = |x: f64| if x.is_nan() { 0.0 } else { x.clamp(-lim, lim) };
        Torques { tau1: clip(input.tau1), tau2: clip(input.tau2) }
    }

    fn stiffness_bound(&self, state: &[f64; 8]) -> f64 {
        self.model.stiffness_bound(&RobotState::from_array(state))
    }

    fn exponential_step(&self, state: &[f64; 8], input: &Torques, h: f64) -> Option<[f64; 8]> {
        Some(self.exponential_step_with_contact(state, input, h, state[2].sin_cos()).0)
    }

    fn exponential_step_measured(
        &self,
        state: &[f64; 8],
        input: &Torques,
        h: f64,
        m: &Measurement,
    ) -> Option<[f64; 8]> {
        Some(self.exponential_step_with_contact(state, input, h, m.heading_trig()).0)
    }

    fn exponential_step_recorded(
        &self,
        state: &[f64; 8],
        input: &Torques,
        h: f64,
        m: &Measurement,
    ) -> Option<([f64; 8], SlipRecord)> {
        let (next, contact) = self.exponential_step_with_contact(state, input, h, m.heading_trig());
        Some((next, SlipRecord::new(&RobotState::from_array(state), input, &contact)))
    }

    fn explicit_stiffness_bound(&self, state: &[f64; 8]) -> f64 {
        self.model.explicit_stiffness_bound(&RobotState::from_array(state))
    }

    /// One `sin_cos` of the heading for both: the bounds need only the body-frame forward speed
    /// and the yaw rate, which the (ideal) sensors measure.
    fn measure_with_bound(&self, t: f64, state: &[f64; 8], exponential: bool) -> (Measurement, f64) {
        let m = self.measure(t, state);
        let (u, r) = (m.forward_speed, m.yaw_rate);
        let bound = if exponential {
            self.model.explicit_stiffness_bound_body(u, r)
        } else {
            self.model.stiffness_bound_body(u, r)
        };
        (m, bound)
    }

    type Record = SlipRecord;

    fn record(&self, state: &[f64; 8], input: &Torques) -> SlipRecord {
        let s = RobotState::from_array(state);
        SlipRecord::new(&s, input, &self.model.contact(&s))
    }
}

impl SlipPlant {
    /// One ETDRK4 step and the contact at its start: the first stage's, which a recorded step
    /// reports (the lateral curve from its table, so within `3·10⁻¹³` of the peak of the
    /// formula's that [`SlipPlant::record`] evaluates). A recorded step and an unrecorded one are
    /// the same bits.
    /// `(s0, c0)` is `(sin φ, cos φ)` of the state's heading (the sample's measurement has it).
    fn exponential_step_with_contact(
        &self,
        state: &[f64; 8],
        input: &Torques,
        h: f64,
        (s0, c0): (f64, f64),
    ) -> ([f64; 8], crate::robot::Contact) {
        // The first stage's evaluation also gives the slips for the rates. Every stage reads the
        // lateral curve from the plant's table (two arctangents and a `sin_cos` fewer each; the
        // first stage keeps the slip angle's own arctangent for the record).
        let phi0 = state[2];
        let table = self.lateral_table();
        let y0 = RobotState::from_array(state);
        let (d0, contact) = self.model.derivative_with_contact_tabled(&y0, *input, (s0, c0), table);
        let rates = self.model.wheel_spin_rates_at(&contact);
        let mut first = Some(d0.to_array());
        let mut f = |y: &[f64; 8]| match first.take() {
            Some(d) => d,
            None => {
                // The stage's heading is the step's plus a small turn δ: rotate (sin, cos) by δ.
                let (sd, cd) = small_turn_sin_cos(y[2] - phi0);
                let trig = (s0 * cd + c0 * sd, c0 * cd - s0 * sd);
                let y = RobotState::from_array(y);
                self.model.derivative_at_trig_tabled(&y, *input, trig, table).to_array()
            }
        };
        let mut diag = [0.0; 8];
        diag[6] = rates[0];
        diag[7] = rates[1];
        (super::ode::etdrk4_step(&mut f, state, h, &diag), contact)
    }
}

#[cfg(test)]
mod tests {
    #[test]
    fn small_turn_sin_cos_matches_the_library() {
        for k in -200..=200 {
            let d = k as f64 * 6e-5; // ±0.012 rad, across the switch at 0.01
            let ((s, c), (s0, c0)) = (super::small_turn_sin_cos(d), d.sin_cos());
            // Within an ulp or two (both round).
            assert!((s - s0).abs() <= 2.0 * f64::EPSILON * s0.abs() && (c - c0).abs() <= f64::EPSILON, "{d}");
        }
    }
}
