//! Input–output linearization of the slip model (Section IV of the paper), wheel torques as inputs.
//!
//! # Derivation
//!
//! In the body frame (see [`crate::frame`]) with `u` the forward and `w` the lateral speed of `Pc`,
//! `r = φ̇`, eqs. (1.1)–(1.2) read
//!
//! ```text
//! u̇ = (F1 + F2)/M + r·w,   ẇ = F3/M − r·u,   ṙ = ((F1 − F2)·b − F3·d)/I,   Iw·θ̈i = τi − Fi·rw
//! ```
//!
//! (`v = u`; eq. 17 of the paper is the first one, since `η̇ + d·r = w`). The forces depend on the
//! state only, through the slips: `Fi = Fx(sri)`, `sri = (rw·θ̇i − vi)/D(vi)` (regularised eq. 2),
//! `F3 = −Fy(sa)`, `sa = atan(η̇/D(u))`. So the torques do not appear in `v̇` or `ṙ`; they appear
//! one derivative later, through `θ̈i` in `Ḟi`:
//!
//! ```text
//! Ḟi  = ki·ṡri,   ki = ∂Fx/∂sr (sri)            (the Magic Formula's slope)
//! ṡri = (rw/D(vi))·θ̈i − ci·v̇i,   ci = (1 + sri·vi/D(vi))/D(vi),   v̇1,2 = u̇ ± b·ṙ
//!     ⇒ Ḟi = gi·τi + fi,   gi = ki·rw/(Iw·D(vi)),   fi = −ki·(rw²·Fi/(Iw·D(vi)) + ci·v̇i)
//! Ḟ3  = −(∂Fy/∂sa)·ṡa,   ṡa = (η̈·D(u) − η̇·(u/D(u))·u̇)/(D(u)² + η̇²),   η̈ = ẇ − d·ṙ   (no τ)
//! ```
//!
//! Hence, with `(v, r)` as outputs (curve segments), each has **relative degree 2**:
//!
//! ```text
//! v̈ = (g1·τ1 + g2·τ2)/M + [(f1 + f2)/M + ṙ·w + r·ẇ]
//! r̈ = b·(g1·τ1 − g2·τ2)/I + [(b·(f1 − f2) − d·Ḟ3)/I]
//! ```
//!
//! and with `(v, φ)` (straight segments) the degrees are 2 and **3** (`φ⃛ = r̈`). The decoupling
//! matrix `[[g1/M, g2/M], [b·g1/I, −b·g2/I]]` has determinant `−2·b·g1·g2/(M·I)`: it is singular
//! where a wheel's longitudinal slope `ki` vanishes (the traction peak) and changes sign beyond it;
//! without the regularisation `D(v) ≥ ε` its gains would also blow up as `vi → 0`. Solving for the
//! force rates `qi = gi·τi` is always possible:
//! `q1,2 = (M·α ± I·β/b)/2` with `α = ν1 − drift1`, `β = ν2 − drift2`.
//!
//! # Fallback near the singularity
//!
//! `τi = qi/max(gi, g_floor,i)` with `g_floor,i` = [`IoGains::gain_floor`] × the zero-slip gain
//! `B·C·D·rw/(Iw·D(vi))`: near and beyond the peak the controller keeps a small positive
//! authority instead of dividing by zero or reversing the torque. (With the paper's torque bound,
//! `τ/rw = 13 N` lies below the longitudinal peak `μ·Fz = 25 N` on μ = 0.3, so the bound is
//! reached before the peak.) Torques are then saturated at the bound. No NaN can arise: every
//! divisor is bounded away from 0.
//!
//! # Sampled data
//!
//! The wheel-spin modes are fast (`λi = ki·rw²/(Iw·D(vi))` ≈ 1.9·10³ s⁻¹ at 2 m/s on μ = 0.3)
//! against the control period (1 ms): over one zero-order hold each force relaxes as
//! `Fi(t) − Fi(0) = (gi·τi + fi)·(1 − e^{−λi t})/λi` (treating the slower terms as constant), so
//! a torque computed from the instantaneous `Ḟi = gi·τi + fi` would deliver only the fraction
//! `φ(λi·Δ) = (1 − e^{−λi Δ})/(λi Δ)` (0.45 at 1 ms) of the intended change. The law therefore
//! asks for the **mean** force rate over the hold: `gi·τi = (qi + fi)/φ(λi·Δ) − fi`. It reduces
//! to the continuous-time law as `Δ → 0`.
//!
//! # Error dynamics
//!
//! `ν` imposes, for `e = y − y_ref` with piecewise-constant references:
//! speed and yaw rate `ë + 2p·ė + p²·e = 0` (double pole at `−p`), heading
//! `e⃛ + 3p·ë + 3p²·ė + p³·e = 0` (triple pole). The output derivatives `v̇`, `ṙ` are computed
//! from the controller's own model at the measured state: the controller never sees the plant's
//! forces.

use crate::robot::{SlipRobot, Torques, slip_divisor};
use crate::sim::Measurement;
use serde::{Deserialize, Serialize};

/// Gains of the linearizing controller.
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields, default)]
pub struct IoGains {
    /// Pole of the speed error dynamics (double), rad/s (> 0). Default 5.
    pub speed_pole: f64,
    /// Pole of the yaw-rate error dynamics on curves (double), rad/s (> 0). Default 10.
    pub yaw_rate_pole: f64,
    /// Pole of the heading error dynamics on straights (triple), rad/s (> 0). Default 5.
    pub heading_pole: f64,
    /// Floor of each wheel's input gain, as a fraction of its zero-slip value, in (0, 1).
    /// Default 0.05.
    pub gain_floor: f64,
}

impl Default for IoGains {
    fn default() -> Self {
        Self { speed_pole: 5.0, yaw_rate_pole: 10.0, heading_pole: 5.0, gain_floor: 0.05 }
    }
}

/// The output derivatives and the affine torque map at a state, from a model.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct OutputDynamics {
    /// Forward speed `v = u`, m/s.
    pub v: f64,
    /// Yaw rate `r`, rad/s.
    pub r: f64,
    /// `v̇` from the model, m/s².
    pub v_dot: f64,
    /// `ṙ` from the model, rad/s².
    pub r_dot: f64,
    /// Drift of `v̈` (the part without torques), m/s³.
    pub v_drift: f64,
    /// Drift of `r̈`, rad/s³.
    pub r_drift: f64,
    /// Input gains `gi = ∂Ḟi/∂τi` after the floor, 1/(m·s).
    pub gains: [f64; 2],
    /// Drifts `fi` of the force rates `Ḟi = gi·τi + fi`, N/s.
    pub force_drift: [f64; 2],
    /// Rates `λi = ki·rw²/(Iw·D(vi)) ≥ 0` of the wheel-spin modes, 1/s.
    pub wheel_rates: [f64; 2],
    /// The model's lateral traction `F3`, N.
    pub f3: f64,
    /// The model's kinematics, slips and forces at the state.
    pub contact: crate::robot::Contact,
}

impl OutputDynamics {
    /// The same from a measurement (body-frame velocities: no rotation needed), with the wheel
    /// forces corrected by `bias` (N; see [`WheelForceBias`]).
    pub fn measured(model: &SlipRobot, m: &Measurement, gain_floor: f64, bias: [f64; 2]) -> Self {
        let omega = m.wheel_spin.unwrap_or([0.0, 0.0]);
        Self::at_body(model, m.forward_speed, m.lateral_speed, m.yaw_rate, omega, gain_floor, bias)
    }

    fn at_body(model: &SlipRobot, u: f64, w: f64, r: f64, omega: [f64; 2], gain_floor: f64, bias: [f64; 2]) -> Self {
        let p = &model.params;
        let mut c = model.contact_body(u, w, r, omega[0], omega[1]);
        c.forces.f1 += bias[0];
        c.forces.f2 += bias[1];
        let (f1, f2, f3) = (c.forces.f1, c.forces.f2, c.forces.f3);
        let (m, i, b, d, rw, iw) =
            (p.mass, p.yaw_inertia, p.half_track, p.axle_offset, p.wheel_radius, p.wheel_inertia);
        let eps = p.slip_speed_epsilon;
        let u_dot = (f1 + f2) / m + r * w;
        let w_dot = f3 / m - r * u;
        let r_dot = ((f1 - f2) * b - f3 * d) / i;
        let lon = &model.surface.longitudinal;
        let dw = model.wheel_peak();
        let wheel = |vi: f64, sri: f64, ki: f64, fi: f64, vi_dot: f64| {
            let di = slip_divisor(vi, eps);
            let ci = (1.0 + sri * vi / di) / di;
            let g = ki * rw / (iw * di);
            let g_min = gain_floor * lon.stiffness(dw) * rw / (iw * di);
            let f = -ki * (rw * rw * fi / (iw * di) + ci * vi_dot);
            (g.max(g_min), f, (ki * rw * rw / (iw * di)).max(0.0))
        };
        let (g1, f1d, l1) = wheel(c.kinematics.v1, c.slip.sr1, c.slopes[0], f1, u_dot + b * r_dot);
        let (g2, f2d, l2) = wheel(c.kinematics.v2, c.slip.sr2, c.slopes[1], f2, u_dot - b * r_dot);
        let eta = c.kinematics.eta_dot;
        let du = slip_divisor(u, eps);
        let eta_ddot = w_dot - d * r_dot;
        let sa_dot = (eta_ddot * du - eta * (u / du) * u_dot) / (du * du + eta * eta);
        let f3_dot = -c.slopes[2] * sa_dot;
        Self {
            v: u,
            r,
            v_dot: u_dot,
            r_dot,
            v_drift: (f1d + f2d) / m + r_dot * w + r * w_dot,
            r_drift: (b * (f1d - f2d) - d * f3_dot) / i,
            gains: [g1, g2],
            force_drift: [f1d, f2d],
            wheel_rates: [l1, l2],
            f3,
            contact: c,
        }
    }

    /// How each wheel's force relaxes over a hold of `period` s (one `expm1` per wheel, shared
    /// by the torque law and the prediction).
    pub fn hold(&self, period: f64) -> Hold {
        let mut h = Hold { period, mean: [1.0; 2], relax: [0.5; 2] };
        for i in 0..2 {
            let x = self.wheel_rates[i] * period;
            // φ(x) = (1 − e^{−x})/x → 1 − x/2, and (1 − φ(x))/x → 1/2 − x/6, as x → 0.
            (h.mean[i], h.relax[i]) = if x < 1e-6 {
                (1.0 - 0.5 * x, 0.5 - x / 6.0)
            } else {
                let phi = -(-x).exp_m1() / x;
                (phi, (1.0 - phi) / x)
            };
        }
        h
    }

    /// The mean wheel forces over the hold that this model predicts for torques `tau`:
    /// `Fi(0) + (gi·τi + fi)·(1 − φ(λiΔ))/λi` (the relaxation of the module docs), N.
    pub fn predicted_mean_forces(&self, tau: Torques, hold: &Hold) -> [f64; 2] {
        let f0 = [self.contact.forces.f1, self.contact.forces.f2];
        let t = [tau.tau1, tau.tau2];
        let mut out = [0.0; 2];
        for i in 0..2 {
            out[i] = f0[i] + (self.gains[i] * t[i] + self.force_drift[i]) * hold.period * hold.relax[i];
        }
        out
    }

    /// The torques, held over the control period, that give on average over it
    /// `v̈ = nu[0]` and `r̈ = nu[1]` (before saturation). See the module docs, "Sampled data".
    pub fn torques_for(&self, model: &SlipRobot, nu: [f64; 2], hold: &Hold) -> Torques {
        let p = &model.params;
        let alpha = nu[0] - self.v_drift;
        let beta = nu[1] - self.r_drift;
        let q = [
            0.5 * (p.mass * alpha + p.yaw_inertia * beta / p.half_track),
            0.5 * (p.mass * alpha - p.yaw_inertia * beta / p.half_track),
        ];
        let tau = |i: usize| {
            let f = self.force_drift[i];
            ((q[i] + f) / hold.mean[i] - f) / self.gains[i]
        };
        Torques { tau1: tau(0), tau2: tau(1) }
    }
}

/// The wheel forces' relaxation over one hold of the torques ([`OutputDynamics::hold`]).
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Hold {
    /// The hold `Δ`, s.
    pub period: f64,
    /// `φ(λiΔ) = (1 − e^{−λiΔ})/(λiΔ)`, the mean of `e^{−λi·t}` over the hold.
    pub mean: [f64; 2],
    /// `(1 − φ(λiΔ))/(λiΔ)`: how much of a force rate the mean force over the hold sees.
    pub relax: [f64; 2],
}

/// Learns what the controller's model misses in each wheel's longitudinal force. Over the last
/// hold the wheel equation gives the mean force exactly from measurements,
/// `F̄i = (τi − Iw·(θ̇i(t) − θ̇i(t − Δ))/Δ)/rw`; the model (with the current bias) predicted
/// [`OutputDynamics::predicted_mean_forces`]; the bias integrates the difference with time constant
/// `tc`. On the exact model the prediction is exact to the slow terms' change over a hold, so the
/// bias stays near 0; with a wrong μ it converges to the force error, and the linearizing law's
/// equilibrium torque `rw·(Fi,model + bias)` becomes right.
#[derive(Debug, Clone, Copy, PartialEq, Default)]
pub struct WheelForceBias {
    prev: Option<([f64; 2], [f64; 2], Torques)>,
    bias: [f64; 2],
    /// `(Δ, tc, 1 − e^{−Δ/tc})` of the last update (the weight is constant in a run).
    weight: (f64, f64, f64),
}

impl WheelForceBias {
    /// The current bias, N.
    pub fn bias(&self) -> [f64; 2] {
        self.bias
    }

    /// Updates with the measurement at a sample (after the hold of the last recorded torques).
    pub fn update(&mut self, model: &SlipRobot, m: &Measurement, period: f64, tc: f64) -> [f64; 2] {
        let p = &model.params;
        let omega = m.wheel_spin.unwrap_or([0.0, 0.0]);
        if let Some((w0, predicted, tau)) = self.prev.take() {
            if (self.weight.0, self.weight.1) != (period, tc) {
                self.weight = (period, tc, -(-period / tc).exp_m1());
            }
            let a = self.weight.2;
            let t = [tau.tau1, tau.tau2];
            for i in 0..2 {
                let measured = (t[i] - p.wheel_inertia * (omega[i] - w0[i]) / period) / p.wheel_radius;
                self.bias[i] += a * (measured - predicted[i]);
            }
        }
        self.bias
    }

    /// Records the torques applied from this sample and the model's prediction for the hold.
    pub fn record(&mut self, m: &Measurement, tau: Torques, predicted: [f64; 2]) {
        self.prev = Some((m.wheel_spin.unwrap_or([0.0, 0.0]), predicted, tau));
    }
}

/// Saturates both torques at `±limit`.
pub fn saturate(t: Torques, limit: f64) -> Torques {
    Torques { tau1: t.tau1.clamp(-limit, limit), tau2: t.tau2.clamp(-limit, limit) }
}

/// `ν` for a double-pole tracking of `y → y_ref` (constant reference): `−2p·ẏ − p²·(y − y_ref)`.
pub fn second_order(p: f64, y: f64, y_dot: f64, y_ref: f64) -> f64 {
    -2.0 * p * y_dot - p * p * (y - y_ref)
}

/// `ν` for a triple-pole tracking of the heading: `−3p·φ̈ − 3p²·(φ̇ − φ̇ref) − p³·(φ − φref)`,
/// with the reference heading moving at the constant rate `phidot_ref`.
pub fn third_order(p: f64, e: f64, e_dot: f64, e_ddot: f64) -> f64 {
    -3.0 * p * e_ddot - 3.0 * p * p * e_dot - p * p * p * e
}
/// Fits `(τ1, τ2)` in `±limit`, keeping the difference first: the yaw
/// moment, which steers, before the common force, which only changes the speed
/// ([`crate::control::near_optimal`]'s docs). A NaN request (a
/// law divided by a vanishing gain) gives no torque in that part, never a NaN or a panic.
pub fn allocate(tau1: f64, tau2: f64, limit: f64) -> Torques {
    let defined = |x: f64| if x.is_nan() { 0.0 } else { x };
    let diff = defined(tau1 - tau2).clamp(-2.0 * limit, 2.0 * limit);
    let room = limit - 0.5 * diff.abs();
    let common = defined(0.5 * (tau1 + tau2)).clamp(-room, room);
    Torques { tau1: common + 0.5 * diff, tau2: common - 0.5 * diff }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn allocation_keeps_the_difference_and_respects_the_bound() {
        let t = allocate(1.5, 0.2, 1.24);
        assert!((t.tau1 - t.tau2 - 1.3).abs() < 1e-12 && t.tau1 <= 1.24 && t.tau2 >= -1.24);
        let t = allocate(3.0, -3.0, 1.24);
        assert_eq!((t.tau1, t.tau2), (1.24, -1.24));
        // Feasible requests pass unchanged (to round-off of the sum/difference split).
        let t = allocate(0.3, 0.1, 1.24);
        assert!((t.tau1 - 0.3).abs() < 1e-15 && (t.tau2 - 0.1).abs() < 1e-15);
    }
}
