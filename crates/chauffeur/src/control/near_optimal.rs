//! The Stage 3 near-optimal pursuer (Section V): on curves, sliding-mode extremum seeking of the
//! lateral traction with a sliding-mode speed loop, a sliding-mode lateral-traction observer and
//! longitudinal force tracking by the wheel torques; on straights, Stage 2's linearizing law.
//!
//! # Lateral traction observer (V.C)
//!
//! From eq. (1), `I·rw·φ̈ + Iw·b·(θ̈1 − θ̈2) = (τ1 − τ2)·b − F3·rw·d` (eq. 22, exact), so
//! `ζ = φ̇ + (Iw·b/(I·rw))·(θ̇1 − θ̇2)` obeys `I·rw·ζ̇ = (τ1 − τ2)·b − F3·rw·d` (eq. 23). The
//! estimate `I·rw·ζ̂' = (τ1 − τ2)·b − V·rw·d` (eq. 24) with `V = −N·sgn(ζ − ζ̂)` (eq. 25) slides on
//! `ζ̄ = ζ − ζ̂ = 0` when `N > |F3|`, where `V_eq = F3` (eq. 27), recovered by the low-pass filter
//! `1/(Tf·s + 1)` (eq. 28). It uses only the measured `φ̇`, `θ̇i` and the torques it applied.
//!
//! *Sampled data.* Measured every `Δ`, `ζ̄` obeys `ζ̄k+1 = ζ̄k + (Δ·d/I)·(Vk − F3)`. A pure sign
//! would chatter at `±N` every sample and leave an `N·Δ/Tf` ripple after the filter; instead `sgn`
//! is realised as `sat(ζ̄/φb)` with the boundary layer `φb = 2·Δ·d·N/I`, which makes the discrete
//! loop contract by ½ per sample and keeps the fixed point `V = F3` exactly (discrete-time sliding
//! mode). `N` = [`NearOptimalGains::observer_gain`] × the model's lateral peak `μ·M·g`.
//!
//! # Extremum seeking of `F3` (V.A)
//!
//! With `e = F3 − F3r` (`F3r` an unreachable bound beyond the peak: `−|F3r|` in a right turn,
//! `+|F3r|` in a left one), eqs. (7)–(10) give `ė = G·(A + B·u1) + ∂F3/∂t`,
//! `G = (∂F3/∂sa)·v/(v² + η̇²)`, `B = −d·b/I`, `u1 = F1 − F2` and
//! `A = −η̇·(F1 + F2)/(M·v) + F3·(1/M + d²/I) − φ̇·(v² + η̇² + d·φ̇·η̇)/v` (re-derived: the printed
//! eq. 7 misplaces a bracket, docs/paper-notes.md). The law `u1 = −B⁻¹·(Ā + γ·Φ(s))`,
//! `s = e + λ∫e`, `Φ(s) = sgn sin(2πs/α)`, `γ = δA + N` makes `s` slide on `s = kα` (`G > 0`) or
//! `(k + ½)α` (`G < 0`), where `ė = −λe`: `|F3|` climbs towards `|F3r|` until the gradient is too
//! small for the sliding condition `|G|·N > λ|e|` (eq. 16), i.e. at the peak, around which the
//! periodic switching then searches — without knowing where the peak is. `Ā` uses the measured
//! `v`, `η̇`, `φ̇`, the observer's `F̂3` and the model's `F1 + F2`.
//!
//! *Sampled data.* Both signs of this controller are realised smoothly: the periodic switching
//! function as `Φ(s) = sin(2πs/α)` itself (same zeros, same signs, so the same attracting surfaces
//! `kα` and repelling ones `(k + ½)α` for `G > 0`, and the reverse for `G < 0`), and the speed
//! loop's sign as `sat(s/0.01 m/s)`. Sampled at 1 ms, a pure sign — and even a 0.2-wide boundary
//! layer `sat(sin(2πs/α)/0.2)` — chatters across the surfaces and the capture time moved by up to
//! 16 ms when the control period was halved; with `sin` it moves by 0.8 ms on μ = 0.2 and 0.3.
//!
//! *Gains.* `|ΔA| ≤ δA` bounds what `Ā` misses: mainly the observer's error (< 0.6 N measured)
//! times `1/M + d²/I` = 0.062 kg⁻¹, 0.04 m/s²: `δA` = 0.05 m/s². `N` must meet two needs of the
//! sliding condition (16), `|G|·N > λ|e|` with `|G| ≈ |∂F3/∂sa|/v`:
//! * at the hand-over, `|e| = |F3r| − |F̂3|` on the linear part of the curve (`|∂F3/∂sa| ≈ Cα`,
//!   the cornering stiffness `B·C·D` of the model): `N ≥ 1.5·λ·|e|·v/Cα` (factor 1.5 for margin);
//! * next to the peak, `|e| ≈ |F3r| − μ̂·M·g`, where (16) fails on the region
//!   `|∂F3/∂sa| < λ|e|·v/N` around the peak. Asking that region to be `κ·Cα` with `κ` = 0.1
//!   gives `N = λ·|e|·v/(κ·Cα)`, which with the default `|F3r| = 1.14·μ̂Mg` is
//!   `λ·0.14·v/(κ·B·C)` = 0.36 m/s² at 2 m/s on every surface.
//!
//! The larger of the two is used (0.36 m/s² on μ = 0.2 … 0.7, 0.375 on μ = 1). Then
//! `γ·|B⁻¹| = (δA + N)·I/(d·b)` ≈ 22 N of differential force, within the 26 N the torque bound
//! gives. A smaller `N` leaves the seeking further from the peak: on μ = 0.2, where the nominal
//! turn already asks for more than the peak (`M·v²/R` = 34 N against `μMg` = 33.4 N) and Stage 2
//! drives the tyre to it, the entry rule alone (`N` = 0.125) held `|F3|` at 99.4 % of the peak and
//! lost to Stage 2 by 0.14 s.
//!
//! *Hand-over.* A curve starts on Stage 2's yaw-rate law (`φ̇ref = ±v/R`), and the extremum
//! seeking takes over once the observer's `F̂3` points into the turn with
//! `|F̂3| ≥ ρ·min(|F3r|, M·v_r²/R)` ([`NearOptimalGains::handover`]); it hands back if `F̂3` ever
//! points out of the turn. Started
//! cold (`F3 ≈ 0`, `|e| = |F3r|`), the sliding condition needs twice the gain, the torque bound
//! cannot give it, and with the lags of the observer and the force loop (≈ 5 ms) the switching
//! can lock the turn the wrong way. No knowledge of the peak is involved.
//!
//! # Speed (V.B)
//!
//! `s = v − vr`, `u2 = F1 + F2 = −M·C̄ − M·k·sgn(s)` (sign corrected, docs/paper-notes.md), `C = φ̇·(η̇ + d·φ̇)`
//! measured, `k = δC + μs`: `δC` covers the force-tracking error over `M` (≈ 0.1 m/s²); `k` = 0.3.
//!
//! # Longitudinal force tracking (V.D, omitted by the paper)
//!
//! The desired forces are `F1d = (u2 + u1)/2`, `F2d = (u2 − u1)/2`. Each wheel's force, computed by
//! the model from the measured slip, has `Ḟi = gi·τi + fi` (Stage 2's derivation). On the sliding
//! surface `σi = Fi − Fid` the reaching law `σ̇i = −K·sat(σi/Φ)` with `Φ/K` =
//! [`NearOptimalGains::force_time_constant`] (a boundary layer, linear inside), and the torque that
//! delivers the mean force rate over the hold (as in Stage 2):
//! `gi·τi = (Ḟi,des + fi)/φ(λiΔ) − fi`.
//!
//! *Infeasible requests.* When a torque exceeds the bound, **yaw gives way last**: the torque
//! difference (the yaw moment the extremum seeking asks for) is kept, clipped only at `2·τmax`, and
//! the common part (speed) is reduced until both torques fit. Losing the yaw moment would lose the
//! lateral peak and risk a spin-out in the turn, whose shortening is the whole point of Stage 3; a
//! speed deficit only costs time and even tightens the friction-limited radius `v²/(μg)`.
//!
//! # Braking into a curve (beyond the paper)
//!
//! Stage 3 holds the game's speed `v` throughout. On the paper's tyre the lateral peak `μ̂·M·g` does
//! not depend on the speed (nor on the longitudinal force), so a turn held at the peak has the yaw
//! rate `ω = μ̂g/v`: a slower pursuer turns faster. With [`NearOptimalGains::curve_speed`] `= κ`,
//! the pursuer decides at each curve's hand-over, by the controller's model alone
//! ([`NearOptimalGains::curve_speed_target`]), whether to aim at `v_c = κ·v` until the seeking ends
//! (the speed loop's gain `k` is then [`NearOptimalGains::curve_deceleration`]). It does when what
//! slowing saves on the turn still to make is more than what it costs:
//! * turning through the evader's bearing `ψ` (the angle from the heading to the line of sight) at
//!   `v_c` instead of `v` saves `ψ·(v − v_c)/(μ̂g)`;
//! * the extra yaw rate `Δω = μ̂g·(1/v_c − 1/v)` must be built with the yaw acceleration the torque
//!   bound leaves while the peak's moment is held, `α = (2·τmax·b/rw − μ̂Mg·d)/I` (eq. 1, the
//!   wheels' inertia neglected): `Δω/α`;
//! * the turn at `v_c` covers less path, `(v − v_c)·ψ·v_c/(μ̂g)`; as the heading swings from `ψ`
//!   to the line of sight, the part of it that closes in on the evader is `sin ψ/ψ` on average,
//!   so it costs `(v − v_c)·v_c·sin ψ/(μ̂g·v)` (nothing for a turn-around, `ψ = π`);
//! * after the curve the speed comes back at the bound's acceleration `a = 2·τmax/(rw·M)`, which
//!   loses the distance `(v − v_c)²/(2a)`: `(v − v_c)²/(2·a·v)`.
//!
//! With `α ≤ 0` (the peak's moment needs the whole bound, μ = 1 on the presets' robot) it never
//! brakes. On that robot (`α` = 6.5, 3.9 and 1.3 rad/s² on μ = 0.3, 0.5 and 0.7) with `κ = 0.85`,
//! a half turn pays on μ ≤ 0.5 (μ = 0.5: 0.13 s of cost against 0.19 s saved) and not on μ = 0.7
//! (0.48 s against 0.14 s); an evader 45° off the heading is not worth braking for (μ = 0.3: 0.12 s
//! against 0.08 s). Deciding once per curve keeps a braked turn braked: its build-up is paid
//! once the speed is down, and re-deciding as `ψ` shrinks would give up what it bought. The rule does
//! not model the friction circle, where braking takes from the lateral force; measured there, the
//! traction-aware pursuer on μ = 0.3 still captures sooner with it than without (README).

use super::feedback::{HeadingHold, IoController, Reference, guided_reference};
use super::io_linearization::{Hold, OutputDynamics, WheelForceBias, allocate};
use crate::frame::Point;
use crate::guidance::{Advice, Guidance, GuidedPursuer, impl_pursuer_by_guidance};
use crate::robot::{SlipRobot, Torques};
use crate::sim::{Action, Diagnostics, F3_HAT, Measurement, Pursuer, Segment, TURN};
use crate::tire::{MagicFormula, TyreModel};
use serde::{Deserialize, Serialize};

/// Boundary layer of the speed loop's sign, m/s: `sgn(s)` is realised as `sat(s/φv)`, so the
/// speed loop does not chatter at the sampling rate (which made the capture time depend on the
/// control period at the millisecond level).
const SPEED_LAYER: f64 = 0.01;

/// `κ`: the extremum seeking's gain `N` is at least the one that confines the failure of the
/// sliding condition (16) next to the peak to `|∂F3/∂sa| < κ·Cα` (module docs, "Gains").
const PEAK_REGION: f64 = 0.1;

/// `|F3r|` as a multiple of the model's lateral peak `μ·M·g`, dimensionless: the paper's
/// −57 N on μ = 0.3 (57.03 N = 1.14 × 50.03 N), scaled with the surface.
pub const F3_BOUND_FACTOR: f64 = 1.14;

/// The switching period `α` as a fraction of `|F3r|`, dimensionless (2.3 N on μ = 0.3).
pub const ALPHA_FRACTION: f64 = 0.04;

/// Safety factor of the hand-over rule for `N`, dimensionless (module docs, "Gains").
pub const HANDOVER_GAIN_MARGIN: f64 = 1.5;

/// Gains of the near-optimal pursuer (defaults: the paper's λ, α and our choices, module docs).
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields, default)]
pub struct NearOptimalGains {
    /// `|F3r|`, N: the unreachable bound. `None`: 1.14 × the model's lateral peak `μ·M·g`
    /// (the paper's 57 N on μ = 0.3 is 1.14 × 50 N).
    #[serde(skip_serializing_if = "Option::is_none")]
    pub f3_bound: Option<f64>,
    /// `λ` of the sliding surface, 1/s. Default 2 (paper: 0.5; module docs, "Gains").
    pub lambda: f64,
    /// `α`, the period of the switching function in `s`, N. `None`: `0.04·|F3r|` (2.3 N on
    /// μ = 0.3; paper: 0.5; module docs, "Gains").
    #[serde(skip_serializing_if = "Option::is_none")]
    pub alpha: Option<f64>,
    /// `δA`, the bound of the unknown part of `A`, m/s². Default 0.05.
    pub delta_a: f64,
    /// `N` of the extremum seeking, m/s². `None`: from the sliding condition (16), the larger of
    /// the hand-over rule `1.5·λ·|e|·v_r/Cα` and the peak rule `λ·(|F3r| − μ̂Mg)·v_r/(0.1·Cα)`
    /// with the model's cornering stiffness `Cα = B·C·D` (module docs, "Gains").
    #[serde(skip_serializing_if = "Option::is_none")]
    pub esc_gain: Option<f64>,
    /// `k` of the speed loop, m/s². Default 0.3.
    pub speed_gain: f64,
    /// Observer gain `N` as a multiple of the model's lateral peak (> 1). Default 1.5.
    pub observer_gain: f64,
    /// Observer filter time constant `Tf`, s. Default 2 ms.
    pub observer_filter: f64,
    /// Time constant of the force-tracking reaching law, s. Default 2 ms.
    pub force_time_constant: f64,
    /// Hand-over fraction `ρ`: a curve starts on Stage 2's yaw-rate law, and the extremum seeking
    /// takes over once the observer's `F̂3` points into the turn with
    /// `|F̂3| ≥ ρ·min(|F3r|, M·v_r²/R)` (the nominal turn's lateral force). Default 0.8.
    pub handover: f64,
    /// Pole of the yaw-rate law on a curve's entry, before the hand-over, rad/s, with the yaw
    /// moment kept first at the torque bound. `None` (the paper's Stage 3): Stage 2's law as it
    /// is (`pursuer.gains.yaw_rate_pole`, torques clipped each on its own).
    #[serde(skip_serializing_if = "Option::is_none")]
    pub entry_pole: Option<f64>,
    /// With `entry_pole`: the gain from the slip-angle shortfall (the model's peak slip angle
    /// minus the measured one) to extra yaw rate on a curve's entry, 1/s. Default 10.
    pub entry_slip_gain: f64,
    /// Braking into a curve (beyond the paper, module docs): the speed aimed at while the
    /// extremum seeking holds the peak, as a fraction `κ` of the game's speed in [0.01, 1], where
    /// [`NearOptimalGains::curve_speed_target`] finds that slowing pays. `None` (the paper's
    /// Stage 3): the game's speed throughout.
    #[serde(skip_serializing_if = "Option::is_none")]
    pub curve_speed: Option<f64>,
    /// With `curve_speed`: the speed loop's `k` while it brakes to the curve speed, m/s².
    /// Default 1.5 (the torque bound's 1.5 m/s² of deceleration on the presets' robot).
    pub curve_deceleration: f64,
}

impl Default for NearOptimalGains {
    fn default() -> Self {
        Self {
            f3_bound: None,
            lambda: 2.0,
            alpha: None,
            delta_a: 0.05,
            esc_gain: None,
            speed_gain: 0.3,
            observer_gain: 1.5,
            observer_filter: 2e-3,
            force_time_constant: 2e-3,
            handover: 0.8,
            entry_pole: None,
            entry_slip_gain: 10.0,
            curve_speed: None,
            curve_deceleration: 1.5,
        }
    }
}

impl NearOptimalGains {
    /// `|F3r|` for a model: the given bound or [`F3_BOUND_FACTOR`] × its lateral peak.
    pub fn f3_bound_for(&self, model: &SlipRobot) -> f64 {
        self.f3_bound.unwrap_or(F3_BOUND_FACTOR * model.lateral_peak())
    }

    /// `α` for a model: the given period or [`ALPHA_FRACTION`]`·|F3r|`.
    pub fn alpha_for(&self, model: &SlipRobot) -> f64 {
        self.alpha.unwrap_or(ALPHA_FRACTION * self.f3_bound_for(model))
    }

    /// The lateral force `|F̂3|` at which the extremum seeking takes over, N.
    pub fn handover_force(&self, model: &SlipRobot, speed: f64, turn_radius: f64) -> f64 {
        let nominal = model.params.mass * speed * speed / turn_radius;
        self.handover * self.f3_bound_for(model).min(nominal)
    }

    /// The speed to aim at in a curve while the extremum seeking holds the peak, m/s:
    /// `curve_speed × speed` when slowing pays on the turn still to make (`remaining_turn`, the
    /// evader's bearing from the heading at the hand-over, rad), by the controller's `model` and
    /// the torque bound (module docs, "Braking into a curve"); otherwise `speed`.
    pub fn curve_speed_target(&self, model: &SlipRobot, torque_limit: f64, speed: f64, remaining_turn: f64) -> f64 {
        let Some(fraction) = self.curve_speed else { return speed };
        let p = &model.params;
        let slow = fraction * speed;
        let peak = model.lateral_peak();
        // μ̂·g, the model's lateral acceleration at the peak, m/s².
        let lateral = peak / p.mass;
        // The yaw acceleration left while the peak's moment is held, rad/s².
        let spare = (2.0 * torque_limit * p.half_track / p.wheel_radius - peak * p.axle_offset) / p.yaw_inertia;
        if !(spare > 0.0 && slow > 0.0 && slow < speed) {
            return speed;
        }
        let psi = remaining_turn.abs();
        let saves = psi * (speed - slow) / lateral;
        let build = lateral * (1.0 / slow - 1.0 / speed) / spare;
        let acceleration = 2.0 * torque_limit / (p.wheel_radius * p.mass);
        let recover = (speed - slow).powi(2) / (2.0 * acceleration * speed);
        let closing = (speed - slow) * slow * psi.sin() / (lateral * speed);
        if build + recover + closing < saves { slow } else { speed }
    }

    /// `N` for a model, desired speed and nominal turning radius: the given gain or the larger of
    /// the sliding-condition rules (16) at the hand-over and next to the peak (module docs).
    pub fn esc_gain_for(&self, model: &SlipRobot, speed: f64, turn_radius: f64) -> f64 {
        let c_alpha = model.surface.lateral.stiffness(model.lateral_peak());
        let e_entry = self.f3_bound_for(model) - self.handover_force(model, speed, turn_radius);
        let entry = HANDOVER_GAIN_MARGIN * self.lambda * e_entry * speed.abs() / c_alpha;
        let e_peak = self.f3_bound_for(model) - model.lateral_peak();
        let peak = self.lambda * e_peak * speed.abs() / (PEAK_REGION * c_alpha);
        self.esc_gain.unwrap_or(entry.max(peak))
    }
}

/// The sliding-mode lateral traction observer (V.C).
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct TractionObserver {
    gain: f64,
    filter_time_constant: f64,
    /// The boundary layer `2·Δ·d·N/I` for the sampling period `Δ`.
    layer: f64,
    /// `1 − e^{−Δ/Tf}`: the filter's weight of a new sample (exact discretisation).
    filter_weight: f64,
    /// The sampling period `Δ` the two above are for (0 until the first sample), s.
    period: f64,
    zeta_hat: Option<f64>,
    v: f64,
    estimate: f64,
}

impl TractionObserver {
    /// An observer for `model`; its sampling period is the measurements' ([`Measurement::period`]).
    pub fn new(model: &SlipRobot, gains: &NearOptimalGains) -> Self {
        let gain = gains.observer_gain * model.lateral_peak();
        let filter_time_constant = gains.observer_filter;
        Self {
            gain,
            filter_time_constant,
            layer: 0.0,
            filter_weight: 0.0,
            period: 0.0,
            zeta_hat: None,
            v: 0.0,
            estimate: 0.0,
        }
    }

    /// Updates with the measurement at a sample and the torques applied over the last period;
    /// returns the filtered estimate of `F3`, N.
    pub fn update(&mut self, model: &SlipRobot, m: &Measurement, applied: Torques) -> f64 {
        let p = &model.params;
        if m.period != self.period {
            self.period = m.period;
            self.layer = 2.0 * m.period * p.axle_offset * self.gain / p.yaw_inertia;
            self.filter_weight = -(-m.period / self.filter_time_constant).exp_m1();
        }
        let [w1, w2] = m.wheel_spin.unwrap_or([0.0, 0.0]);
        let zeta = m.yaw_rate + p.wheel_inertia * p.half_track / (p.yaw_inertia * p.wheel_radius) * (w1 - w2);
        let zeta_hat = match self.zeta_hat {
            None => zeta,
            Some(z) => {
                let drive = (applied.tau1 - applied.tau2) * p.half_track - self.v * p.wheel_radius * p.axle_offset;
                z + self.period * drive / (p.yaw_inertia * p.wheel_radius)
            }
        };
        // With the axle centre at the centre of mass (d = 0) F3 has no yaw moment and cannot be
        // observed from the yaw rate: the estimate stays 0 (the pursuer then keeps Stage 2's
        // law on curves, as the hand-over never comes), rather than 0/0. Just above 0 it is
        // observable only in principle: its moment d·F3 is a few per cent of the drive's yaw
        // moment, so the estimate carries the model's errors of the drive, the hand-over comes
        // at the wrong time and the seeking climbs a wrong signal. From the paper's start on
        // μ = 0.3 the capture takes 9.31 s at d = 0 (Stage 2's law), about 19.5 s for d from
        // 10⁻⁶ to 5 mm, and 7.62 s at 1 cm (7.58 s at the robot's 4.7 cm).
        self.v = if self.layer > 0.0 { -self.gain * ((zeta - zeta_hat) / self.layer).clamp(-1.0, 1.0) } else { 0.0 };
        self.zeta_hat = Some(zeta_hat);
        self.estimate += self.filter_weight * (self.v - self.estimate);
        self.estimate
    }
}

/// Sliding-mode extremum seeking of the lateral traction on a curve (V.A).
#[derive(Debug, Clone, Copy, PartialEq, Default)]
pub struct ExtremumSeeking {
    integral: f64,
}

impl ExtremumSeeking {
    /// Restarts the integral (entering a curve).
    pub fn reset(&mut self) {
        self.integral = 0.0;
    }

    /// `u1 = F1 − F2`, N, for the turn direction `sign` (+1 left, −1 right).
    #[allow(clippy::too_many_arguments)]
    pub fn differential_force(
        &mut self,
        model: &SlipRobot,
        g: &NearOptimalGains,
        gamma: f64,
        sign: f64,
        f3_hat: f64,
        od: &OutputDynamics,
        eta_dot: f64,
        f_sum: f64,
        period: f64,
    ) -> f64 {
        let p = &model.params;
        let f3r = sign * g.f3_bound_for(model);
        let e = f3_hat - f3r;
        self.integral += e * period;
        let s = e + g.lambda * self.integral;
        let phi = (std::f64::consts::TAU * s / g.alpha_for(model)).sin();
        let v = od.v.abs().max(p.slip_speed_epsilon).copysign(od.v);
        let (m, i, d) = (p.mass, p.yaw_inertia, p.axle_offset);
        let a_bar = -eta_dot * f_sum / (m * v) + f3_hat * (1.0 / m + d * d / i)
            - od.r * (v * v + eta_dot * eta_dot + d * od.r * eta_dot) / v;
        let b = -d * p.half_track / i;
        -(a_bar + gamma * phi) / b
    }
}

/// The torques that make the wheel forces track `(f1d, f2d)` (V.D), yaw kept first at the bound.
pub fn force_tracking(
    od: &OutputDynamics,
    current: [f64; 2],
    desired: [f64; 2],
    tc: f64,
    hold: &Hold,
    limit: f64,
) -> Torques {
    let tau = |i: usize| {
        let rate = (desired[i] - current[i]) / tc;
        // `rate` is the whole mean force rate wanted: gi·τi = rate/φ(λiΔ) − fi.
        (rate / hold.mean[i] - od.force_drift[i]) / od.gains[i]
    };
    allocate(tau(0), tau(1), limit)
}

/// The near-optimal pursuer of Stage 3.
#[derive(Debug, Clone)]
pub struct NearOptimalPursuer {
    /// Stage 2's law, for straight segments (its model is the controller's model).
    pub straight: IoController,
    /// Gains of the curve controllers.
    pub gains: NearOptimalGains,
    /// Guidance from the classical game.
    pub guidance: Guidance,
    /// Desired forward speed, m/s.
    pub speed_ref: f64,
    observer: TractionObserver,
    esc: ExtremumSeeking,
    hold: HeadingHold,
    applied: Torques,
    seeking: bool,
    /// The speed the seeking aims at in this curve (braking into a curve), decided at its
    /// hand-over; `None` outside the seeking.
    curve_target: Option<f64>,
    bias: WheelForceBias,
    /// The model's peak slip angle and the lateral curve it was solved for (a Newton solve, 3 %
    /// of a traction-aware run if done at every curve sample; re-solved if the model changes).
    peak_slip: ((MagicFormula, TyreModel), f64),
}

impl NearOptimalPursuer {
    /// A pursuer from its parts.
    pub fn new(straight: IoController, gains: NearOptimalGains, guidance: Guidance, speed_ref: f64) -> Self {
        let observer = TractionObserver::new(&straight.model, &gains);
        Self {
            straight,
            gains,
            guidance,
            speed_ref,
            observer,
            esc: ExtremumSeeking::default(),
            hold: HeadingHold::default(),
            applied: Torques::default(),
            seeking: false,
            curve_target: None,
            peak_slip: Self::peak_slip_of(&straight.model),
            bias: WheelForceBias::default(),
        }
    }

    /// The model's peak slip angle, rad (remembered).
    fn model_peak_slip(&mut self) -> f64 {
        let surface = &self.straight.model.surface;
        if self.peak_slip.0 != (surface.lateral, surface.tyre) {
            self.peak_slip = Self::peak_slip_of(&self.straight.model);
        }
        self.peak_slip.1
    }

    /// A model's lateral curve and tyre, and the curve's peak slip angle.
    fn peak_slip_of(model: &SlipRobot) -> ((MagicFormula, TyreModel), f64) {
        let s = &model.surface;
        ((s.lateral, s.tyre), s.tyre.peak_slip(&s.lateral))
    }

    /// The measured slip angle into a turn, rad: the model's slip (regularised eq. 2) from the
    /// measured velocities, without evaluating its forces.
    fn entry_slip(model: &SlipRobot, m: &Measurement, turn: crate::frame::Turn) -> f64 {
        let k = model.params.geometry().kinematics_body(m.forward_speed, m.lateral_speed, m.yaw_rate);
        let [w1, w2] = m.wheel_spin.unwrap_or([0.0, 0.0]);
        -turn.sign() * model.slip(&k, w1, w2).sa
    }
}

impl GuidedPursuer<Torques> for NearOptimalPursuer {
    fn guidance(&self) -> &Guidance {
        &self.guidance
    }

    fn reset(&mut self) {
        self.observer = TractionObserver::new(&self.straight.model, &self.gains);
        self.esc = ExtremumSeeking::default();
        self.hold = HeadingHold::default();
        self.applied = Torques::default();
        self.seeking = false;
        self.curve_target = None;
        self.bias = WheelForceBias::default();
    }

    fn act_advised(&mut self, m: &Measurement, _evader: Point, advice: &Advice) -> Action<Torques> {
        let model = self.straight.model;
        let f3_hat = self.observer.update(&model, m, self.applied);
        let period = m.period;
        let bias = self.bias.update(&model, m, period, super::feedback::BIAS_TIME_CONSTANT);
        let r = self.guidance.game().turn_radius;
        let (reference, segment) = guided_reference(advice, m, self.speed_ref, r, &mut self.hold);
        let seek = match (segment, advice.turn) {
            (Segment::Curve, Some(turn)) => {
                let into_turn = f3_hat * turn.sign();
                // Start (or restart, if the turn has gone the wrong way) on the yaw-rate law.
                // With the entry law, also once the slip angle its feed-forward aims at (the
                // model's peak slip angle) is reached: on a surface that gives less than the
                // model believes, `F̂3` never reaches the hand-over force, and the seeking must
                // still take over to find the true peak.
                let ready = into_turn >= self.gains.handover_force(&model, self.speed_ref, r)
                    || (self.gains.entry_pole.is_some() && Self::entry_slip(&model, m, turn) >= self.model_peak_slip());
                let go = if self.seeking { into_turn > 0.0 } else { ready };
                if go && !self.seeking {
                    self.esc.reset();
                }
                go.then_some(turn)
            }
            _ => None,
        };
        self.seeking = seek.is_some();
        if !self.seeking {
            self.curve_target = None;
        }
        let (tau, predicted) = match seek {
            Some(turn) => {
                let od = OutputDynamics::measured(&model, m, self.straight.gains.gain_floor, bias);
                let c = od.contact;
                let f = [c.forces.f1, c.forces.f2];
                let g = &self.gains;
                let dt = period;
                let eta = c.kinematics.eta_dot;
                let gamma = g.delta_a + g.esc_gain_for(&model, self.speed_ref, r);
                let u1 = self.esc.differential_force(&model, g, gamma, turn.sign(), f3_hat, &od, eta, f[0] + f[1], dt);
                let (target, k) = match g.curve_speed {
                    Some(_) => {
                        // Decided once per curve, at the hand-over, and held until the seeking ends;
                        // the evader's bearing from the reduced state (x ahead, y to the left).
                        let v = *self.curve_target.get_or_insert_with(|| {
                            let bearing = advice.reduced[1].atan2(advice.reduced[0]);
                            g.curve_speed_target(&model, self.straight.torque_limit, self.speed_ref, bearing)
                        });
                        (v, if v < self.speed_ref { g.curve_deceleration } else { g.speed_gain })
                    }
                    None => (self.speed_ref, g.speed_gain),
                };
                let sv = od.v - target;
                let c_bar = od.r * (eta + model.params.axle_offset * od.r);
                let u2 = -model.params.mass * c_bar - model.params.mass * k * (sv / SPEED_LAYER).clamp(-1.0, 1.0);
                let desired = [0.5 * (u2 + u1), 0.5 * (u2 - u1)];
                let hold = od.hold(dt);
                let tau = force_tracking(&od, f, desired, g.force_time_constant, &hold, self.straight.torque_limit);
                (tau, od.predicted_mean_forces(tau, &hold))
            }
            _ => match (segment, self.gains.entry_pole) {
                (Segment::Curve, Some(pole)) => {
                    let mut entry = self.straight;
                    entry.gains.yaw_rate_pole = pole;
                    let reference = match (reference, advice.turn) {
                        (Reference::YawRate { speed, yaw_rate }, Some(turn)) => {
                            // Feed-forward of the model's peak slip angle: the yaw rate of the
                            // turn plus what builds the slip angle towards the peak's.
                            let od = OutputDynamics::measured(&model, m, self.straight.gains.gain_floor, bias);
                            let into_turn = -turn.sign() * od.contact.slip.sa;
                            let target = self.model_peak_slip();
                            let extra = self.gains.entry_slip_gain * (target - into_turn);
                            Reference::YawRate { speed, yaw_rate: yaw_rate + turn.sign() * extra }
                        }
                        (r, _) => r,
                    };
                    entry.torques_allocated(m, &reference, bias, true)
                }
                _ => self.straight.torques_with_bias(m, &reference, bias),
            },
        };
        self.bias.record(m, tau, predicted);
        self.applied = tau;
        let turn = match (segment, advice.turn) {
            (Segment::Curve, Some(t)) => t.sign(),
            _ => 0.0,
        };
        let diagnostics = Diagnostics::default().with(F3_HAT, f3_hat).with(TURN, turn);
        Action { input: tau, segment: Some(segment), diagnostics }
    }
}

impl_pursuer_by_guidance!(NearOptimalPursuer, Torques);

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn braking_into_a_curve_pays_on_a_long_turn_with_yaw_moment_to_spare_only() {
        use crate::robot::{RobotParams, Surface};
        let model = |mu: f64| SlipRobot::new(RobotParams::default(), Surface { mu, ..Surface::default() });
        let gains = NearOptimalGains { curve_speed: Some(0.85), ..NearOptimalGains::default() };
        let half_turn = std::f64::consts::PI;
        // Without a curve speed (the paper's Stage 3): the game's speed, whatever the turn.
        assert_eq!(NearOptimalGains::default().curve_speed_target(&model(0.3), 1.24, 2.0, half_turn), 2.0);
        // μ = 0.5, a half turn still to make: 0.19 s saved against 0.13 s of build-up and
        // recovery (module docs), so it brakes to 0.85 × 2 m/s.
        assert_eq!(gains.curve_speed_target(&model(0.5), 1.24, 2.0, half_turn), 0.85 * 2.0);
        // The evader almost in the line of sight: nothing left to save.
        assert_eq!(gains.curve_speed_target(&model(0.5), 1.24, 2.0, 0.1), 2.0);
        // Turning left or right is the same.
        assert_eq!(gains.curve_speed_target(&model(0.3), 1.24, 2.0, -half_turn), 0.85 * 2.0);
        // μ = 0.7: the peak's moment leaves 1.3 rad/s² of yaw acceleration, too little.
        assert_eq!(gains.curve_speed_target(&model(0.7), 1.24, 2.0, half_turn), 2.0);
        // μ = 1: the peak's moment needs more than the bound gives (α < 0): never.
        assert_eq!(gains.curve_speed_target(&model(1.0), 1.24, 2.0, half_turn), 2.0);
        // One break-even bearing on μ = 0.5: it brakes for every bearing above it and none below.
        // By hand (module docs' terms, v = 2, v_c = 1.7, μ̂g = 4.905 m/s², α = 3.91 rad/s²,
        // a = 1.54 m/s²): 0.0612·ψ s saved against 0.1253 s of build-up and recovery plus
        // 0.0520·sin ψ s of path, equal at ψ = 2.534 rad (the scan steps by 0.003 rad).
        let m = model(0.5);
        let brakes: Vec<bool> =
            (0..=1000).map(|k| gains.curve_speed_target(&m, 1.24, 2.0, k as f64 * half_turn / 1000.0) < 2.0).collect();
        let first = brakes.iter().position(|&b| b).expect("a half turn pays on μ = 0.5");
        assert!(brakes[first..].iter().all(|&b| b), "one break-even bearing");
        let even = first as f64 * half_turn / 1000.0;
        assert!((even - 2.534).abs() < 0.01, "break-even at {even} rad");
        // 45° on μ = 0.3: not worth braking for (module docs).
        assert_eq!(gains.curve_speed_target(&model(0.3), 1.24, 2.0, std::f64::consts::FRAC_PI_4), 2.0);
    }
}
