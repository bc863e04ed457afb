//! The two-wheeled robot with longitudinal and lateral wheel slip (Section III, eqs. 1–6).
//!
//! State `(xc, yc, φ, ẋc, ẏc, φ̇, θ̇1, θ̇2)`, inputs the wheel torques `(τ1, τ2)`. Geometry and
//! signs follow [`crate::frame`]. The equations implemented, with the corrections of docs/paper-notes.md:
//!
//! * (1.1) `M ẍc = (F1 + F2) cos φ − F3 sin φ`, `M ÿc = (F1 + F2) sin φ + F3 cos φ`,
//!   `I φ̈ = (F1 − F2) b − F3 d`;
//! * (1.2) `Iw θ̈i = τi − Fi r`;
//! * (2) slip ratio `sri = (r θ̇i − vi)/vi` and slip angle `sa = atan(η̇/v)`, regularised below;
//! * (3)–(5) wheel-centre speeds `v1, v2` and the lateral speed `η̇` of `P0` (speeds, not
//!   derivatives: docs/paper-notes.md);
//! * (6) `Fi = F_long(sri)` with `D = μ·Fz,i`, and `F3 = −F_lat(sa)` with `D = μ·(Fz,1 + Fz,2)`:
//!   the lateral force opposes lateral slip.
//!
//! # Normal loads
//!
//! A robot with `d ≠ 0` needs a caster; the paper gives no loads. By default the two drive
//! wheels carry the whole weight equally (`drive_load_fraction = 1`), which makes the total
//! lateral peak on μ = 0.3 equal to `μ·M·g ≈ 50 N`, consistent with the paper's `F3r = −57 N`
//! lying just beyond it. A fraction below 1 puts the rest on a frictionless caster.
//!
//! # Regularisation at standstill
//!
//! Eq. (2) divides by `vi` and `v`. We replace each divisor by the smooth, even, strictly
//! positive `D(v) = √(v² + ε²)` with `ε` = [`RobotParams::slip_speed_epsilon`] (default
//! 0.05 m/s, so at 2 m/s the change is 0.03 %):
//!
//! * `sri = (r θ̇i − vi)/D(vi)` — always finite; its sign is that of the contact-point slip
//!   velocity `r θ̇i − vi` in both directions of travel (locked wheel: `sri → −vi/D(vi) ≈ −1`;
//!   a wheel spinning on the spot: `sri = r θ̇i/ε`, large but finite, where the Magic Formula
//!   has saturated);
//! * `sa = atan(η̇/D(v))` — in (−π/2, π/2), odd in `η̇`, and it keeps opposing lateral slip when
//!   the robot reverses (the printed `atan(η̇/v)` would flip sign there).
//!
//! Both are C^∞ in the state, so the model is smooth everywhere and every force is bounded by
//! its peak factor: no NaN or infinity can leave the model for a finite state.

use crate::frame::{AxleGeometry, WheelKinematics};
use crate::tire::{MagicFormula, TyreModel};
use serde::{Deserialize, Serialize};

/// Physical parameters of the robot. Defaults are the paper's robot (Section VI).
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields, default)]
pub struct RobotParams {
    /// Mass `M`, kg (> 0). Default 17.
    pub mass: f64,
    /// Yaw moment of inertia about `Pc`, `I`, kg·m² (> 0). Default 0.6.
    pub yaw_inertia: f64,
    /// Moment of inertia of each wheel about its axis, `Iw`, kg·m² (> 0). Default 0.0011.
    pub wheel_inertia: f64,
    /// Wheel radius `r`, m (> 0). Default 0.095.
    pub wheel_radius: f64,
    /// Distance from each wheel centre to `P0`, `b`, m (> 0). Default 0.24.
    pub half_track: f64,
    /// Distance from `Pc` back to `P0`, `d`, m (≥ 0). Default 0.047.
    pub axle_offset: f64,
    /// Fraction of the weight carried by the two drive wheels, in [0.01, 1]; the rest rests on a
    /// frictionless caster. Default 1.
    pub drive_load_fraction: f64,
    /// Gravitational acceleration `g`, m/s² (> 0). Default 9.81.
    pub gravity: f64,
    /// Speed `ε` of the slip regularisation `D(v) = √(v² + ε²)`, m/s (> 0). Default 0.05.
    pub slip_speed_epsilon: f64,
}

impl Default for RobotParams {
    fn default() -> Self {
        Self {
            mass: 17.0,
            yaw_inertia: 0.6,
            wheel_inertia: 0.0011,
            wheel_radius: 0.095,
            half_track: 0.24,
            axle_offset: 0.047,
            drive_load_fraction: 1.0,
            gravity: 9.81,
            slip_speed_epsilon: 0.05,
        }
    }
}

impl RobotParams {
    /// Normal load on each drive wheel, N.
    pub fn wheel_load(&self) -> f64 {
        0.5 * self.drive_load_fraction * self.mass * self.gravity
    }

    /// The axle geometry.
    pub fn geometry(&self) -> AxleGeometry {
        AxleGeometry { half_track: self.half_track, axle_offset: self.axle_offset }
    }
}

/// The surface: friction coefficient and Magic-Formula shapes.
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields, default)]
pub struct Surface {
    /// Friction coefficient μ, in [0.01, 2]. Default 0.3 (the paper's slippery surface).
    pub mu: f64,
    /// Lateral Magic-Formula coefficients (argument: slip angle, rad); a coefficient left out
    /// of the file takes its default.
    #[serde(deserialize_with = "crate::tire::lateral_or_default")]
    pub lateral: MagicFormula,
    /// Longitudinal Magic-Formula coefficients (argument: slip ratio); a coefficient left out
    /// takes its default.
    #[serde(deserialize_with = "crate::tire::longitudinal_or_default")]
    pub longitudinal: MagicFormula,
    /// The traction curve through the coefficients: `magic-formula` (the default, eq. 6) or
    /// `linear-saturated` (the formula's slope at zero up to its peak, flat beyond).
    pub tyre: TyreModel,
    /// How longitudinal and lateral slip combine. Default `none`: independently, as in the
    /// paper's eq. (6), which lets a wheel's resultant force exceed `μ·F_z` in a driven turn.
    pub combined_slip: CombinedSlip,
}

impl Default for Surface {
    fn default() -> Self {
        Self {
            mu: 0.3,
            lateral: MagicFormula::LATERAL,
            longitudinal: MagicFormula::LONGITUDINAL,
            combined_slip: CombinedSlip::None,
            tyre: TyreModel::MagicFormula,
        }
    }
}

/// How the tyre combines longitudinal and lateral slip ([`SlipRobot::forces`]).
#[derive(Debug, Clone, Copy, PartialEq, Eq, Default, Serialize, Deserialize)]
#[serde(rename_all = "kebab-case")]
pub enum CombinedSlip {
    /// Independent forces (the paper's model).
    #[default]
    None,
    /// The friction circle (Kamm's circle; Pacejka, *Tire and Vehicle Dynamics*, the
    /// friction-ellipse limit with equal radii): each wheel carries its longitudinal force and
    /// half the axle's lateral force, and where their resultant exceeds the wheel's `μ·F_z`
    /// both are scaled down along it to `μ·F_z`. The pure-slip curves, their peaks and the
    /// directions of the forces are kept; only the magnitude is limited.
    FrictionCircle,
}

/// The robot's state, world frame (see [`crate::frame`]).
#[derive(Debug, Clone, Copy, PartialEq, Default)]
pub struct RobotState {
    /// x of the centre of mass `Pc`, m.
    pub x: f64,
    /// y of `Pc`, m.
    pub y: f64,
    /// Heading φ, rad.
    pub phi: f64,
    /// ẋc, m/s.
    pub vx: f64,
    /// ẏc, m/s.
    pub vy: f64,
    /// Yaw rate φ̇, rad/s.
    pub phidot: f64,
    /// Right wheel spin rate θ̇1, rad/s.
    pub omega1: f64,
    /// Left wheel spin rate θ̇2, rad/s.
    pub omega2: f64,
}

impl RobotState {
    /// The state as the integrator's vector.
    pub fn to_array(&self) -> [f64; 8] {
        [self.x, self.y, self.phi, self.vx, self.vy, self.phidot, self.omega1, self.omega2]
    }

    /// The state from the integrator's vector.
    pub fn from_array(a: &[f64; 8]) -> Self {
        Self { x: a[0], y: a[1], phi: a[2], vx: a[3], vy: a[4], phidot: a[5], omega1: a[6], omega2: a[7] }
    }

    /// Rolling without slip at forward speed `speed` (m/s) along heading `phi` from `(x, y)`.
    pub fn rolling(x: f64, y: f64, phi: f64, speed: f64, wheel_radius: f64) -> Self {
        let (vx, vy) = crate::frame::to_world(phi, speed, 0.0);
        let omega = speed / wheel_radius;
        Self { x, y, phi, vx, vy, phidot: 0.0, omega1: omega, omega2: omega }
    }
}

/// Wheel torques `(τ1, τ2)`, N·m: wheel 1 right, wheel 2 left.
#[derive(Debug, Clone, Copy, PartialEq, Default)]
pub struct Torques {
    /// Right wheel torque τ1, N·m.
    pub tau1: f64,
    /// Left wheel torque τ2, N·m.
    pub tau2: f64,
}

/// Slip quantities of eq. (2), regularised (module docs).
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Slip {
    /// Slip ratio of the right wheel.
    pub sr1: f64,
    /// Slip ratio of the left wheel.
    pub sr2: f64,
    /// Slip angle, rad.
    pub sa: f64,
}

/// Traction forces: `F1`, `F2` along `e_long` at the wheels, `F3` along `e_lat` at `P0`, N.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Forces {
    /// Right wheel longitudinal force, N.
    pub f1: f64,
    /// Left wheel longitudinal force, N.
    pub f2: f64,
    /// Total lateral force at `P0`, N (negative in a right turn).
    pub f3: f64,
}

/// Everything the model computes at one state: kinematics, slips, forces and the traction
/// curves' slopes.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Contact {
    /// Wheel-centre speeds and lateral speed of `P0`.
    pub kinematics: WheelKinematics,
    /// Slip ratios and slip angle.
    pub slip: Slip,
    /// Traction forces.
    pub forces: Forces,
    /// Magic-Formula slopes `∂F1/∂sr1`, `∂F2/∂sr2` (N) and `∂Flat/∂sa` (N/rad, of the positive
    /// lateral curve: `∂F3/∂sa` is its negative).
    pub slopes: [f64; 3],
}

/// The slip model: a robot on a surface. Also serves as a controller's *model* of the plant,
/// with its own parameters (no second copy of the dynamics).
#[derive(Debug, Clone, Copy, PartialEq, Default)]
pub struct SlipRobot {
    /// The robot.
    pub params: RobotParams,
    /// The surface.
    pub surface: Surface,
}

/// The smooth divisor `D(v) = √(v² + ε²)` of the regularised eq. (2).
///
/// Written as a square root rather than `f64::hypot` (3× faster here, and the model calls it three
/// times per evaluation); beyond |v| = 10¹⁰⁰, where `v²` could overflow, `D = |v|` to the last bit.
#[inline]
pub fn slip_divisor(v: f64, epsilon: f64) -> f64 {
    if v.abs() < 1e100 { (v * v + epsilon * epsilon).sqrt() } else { v.abs() }
}

impl SlipRobot {
    /// A model from its parts.
    pub fn new(params: RobotParams, surface: Surface) -> Self {
        Self { params, surface }
    }

    /// Longitudinal peak factor of one wheel, `μ·Fz,i`, N.
    pub fn wheel_peak(&self) -> f64 {
        MagicFormula::peak_factor(self.surface.mu, self.params.wheel_load())
    }

    /// Lateral peak factor of the axle, `μ·(Fz,1 + Fz,2)`, N.
    pub fn lateral_peak(&self) -> f64 {
        MagicFormula::peak_factor(self.surface.mu, 2.0 * self.params.wheel_load())
    }

    /// Slip quantities (regularised eq. 2) from the kinematics and wheel spin rates.
    pub fn slip(&self, k: &WheelKinematics, omega1: f64, omega2: f64) -> Slip {
        let ([sr1, sr2], q) = self.slip_ratios_and_tangent(k, omega1, omega2);
        Slip { sr1, sr2, sa: q.atan() }
    }

    /// The two slip ratios and the slip angle's tangent `η̇/D(v)` (regularised eq. 2).
    #[inline]
    fn slip_ratios_and_tangent(&self, k: &WheelKinematics, omega1: f64, omega2: f64) -> ([f64; 2], f64) {
        let p = &self.params;
        let eps = p.slip_speed_epsilon;
        let r = p.wheel_radius;
        (
            [(r * omega1 - k.v1) / slip_divisor(k.v1, eps), (r * omega2 - k.v2) / slip_divisor(k.v2, eps)],
            k.eta_dot / slip_divisor(k.v, eps),
        )
    }

    /// Traction forces (eq. 6 with the physical sign of `F3`) from the slip quantities.
    #[inline]
    pub fn forces(&self, slip: &Slip) -> Forces {
        let (dw, t) = (self.wheel_peak(), self.surface.tyre);
        let lon = &self.surface.longitudinal;
        let fl = t.force(&self.surface.lateral, slip.sa, self.lateral_peak());
        self.combined(t.force(lon, slip.sr1, dw), t.force(lon, slip.sr2, dw), fl)
    }

    /// The factors by which [`CombinedSlip`] scales the two longitudinal forces and the lateral
    /// one (1 without it). The axle's lateral force is shared equally (each wheel carries
    /// `F_lat/2`, as the model has one lateral force for the axle): the wheel nearest its limit
    /// sets the lateral factor, scaling both of its forces onto `μ·F_z` along their resultant;
    /// the other wheel's longitudinal force is then limited to what its circle leaves.
    #[inline]
    fn combined_scale(&self, f1: f64, f2: f64, f_lat: f64) -> [f64; 3] {
        match self.surface.combined_slip {
            CombinedSlip::None => [1.0, 1.0, 1.0],
            CombinedSlip::FrictionCircle => {
                let limit = self.wheel_peak();
                let half = 0.5 * f_lat;
                let circle = |f: f64| {
                    let r2 = f * f + half * half;
                    if r2 > limit * limit { limit / r2.sqrt() } else { 1.0 }
                };
                let lat = circle(f1).min(circle(f2));
                let room = (limit * limit - lat * lat * half * half).max(0.0).sqrt();
                let lon = |f: f64| if f.abs() > room { room / f.abs() } else { 1.0 };
                [lon(f1), lon(f2), lat]
            }
        }
    }

    /// Forces and the Magic Formula's slopes `(∂F1/∂sr1, ∂F2/∂sr2, ∂Flat/∂sa)` at the slips.
    #[inline]
    pub fn forces_and_slopes(&self, slip: &Slip) -> (Forces, [f64; 3]) {
        let (dw, t) = (self.wheel_peak(), self.surface.tyre);
        let lon = &self.surface.longitudinal;
        self.combined_with_slopes(
            t.force_and_slope(lon, slip.sr1, dw),
            t.force_and_slope(lon, slip.sr2, dw),
            t.force_and_slope(&self.surface.lateral, slip.sa, self.lateral_peak()),
        )
    }

    /// The forces and slopes from the curves' `(value, slope)` pairs, with [`CombinedSlip`]
    /// applied. The slopes are scaled with the forces (the scale's own derivative left out: the
    /// exponential integrator uses them only as its linear part, the rest is its remainder).
    #[inline]
    fn combined_with_slopes(
        &self,
        (f1, k1): (f64, f64),
        (f2, k2): (f64, f64),
        (fl, kl): (f64, f64),
    ) -> (Forces, [f64; 3]) {
        if self.surface.combined_slip == CombinedSlip::None {
            return (Forces { f1, f2, f3: -fl }, [k1, k2, kl]);
        }
        let [s1, s2, sl] = self.combined_scale(f1, f2, fl);
        (Forces { f1: s1 * f1, f2: s2 * f2, f3: -sl * fl }, [s1 * k1, s2 * k2, sl * kl])
    }

    /// Kinematics, slips and forces at a state.
    pub fn contact(&self, s: &RobotState) -> Contact {
        self.contact_with(s, s.phi.sin_cos())
    }

    /// [`SlipRobot::contact`] with `(sin φ, cos φ)` already at hand.
    #[inline]
    fn contact_with(&self, s: &RobotState, (sin, cos): (f64, f64)) -> Contact {
        let (u, w) = crate::frame::to_body_trig((sin, cos), s.vx, s.vy);
        self.contact_body(u, w, s.phidot, s.omega1, s.omega2)
    }

    /// Kinematics, slips and forces from the body-frame velocity `(u, w)` of `Pc`, the yaw rate
    /// and the wheel spin rates (what a controller measures, without the world frame).
    #[inline]
    pub fn contact_body(&self, u: f64, w: f64, phidot: f64, omega1: f64, omega2: f64) -> Contact {
        let kinematics = self.params.geometry().kinematics_body(u, w, phidot);
        let slip = self.slip(&kinematics, omega1, omega2);
        let (forces, slopes) = self.forces_and_slopes(&slip);
        Contact { kinematics, slip, forces, slopes }
    }

    /// Time derivative of the state under held torques (eqs. 1.1–1.2), with the contact used.
    #[inline]
    pub fn derivative_with_contact(&self, s: &RobotState, tau: Torques) -> (RobotState, Contact) {
        self.derivative_with_trig(s, tau, s.phi.sin_cos())
    }

    /// [`SlipRobot::derivative_with_contact`] with `(sin φ, cos φ)` of the state's heading given
    /// (an integrator's stages can get them cheaply from the step's start).
    #[inline]
    pub(crate) fn derivative_with_trig(
        &self,
        s: &RobotState,
        tau: Torques,
        (sin, cos): (f64, f64),
    ) -> (RobotState, Contact) {
        let c = self.contact_with(s, (sin, cos));
        (self.dynamics(s, tau, (sin, cos), &c.forces), c)
    }

    /// The time derivative alone, with `(sin φ, cos φ)` given: the forces without the slopes (an
    /// integrator's later stages need no more).
    #[cfg(test)]
    pub(crate) fn derivative_at_trig(&self, s: &RobotState, tau: Torques, (sin, cos): (f64, f64)) -> RobotState {
        let (u, w) = crate::frame::to_body_trig((sin, cos), s.vx, s.vy);
        let kinematics = self.params.geometry().kinematics_body(u, w, s.phidot);
        let forces = self.forces(&self.slip(&kinematics, s.omega1, s.omega2));
        self.dynamics(s, tau, (sin, cos), &forces)
    }

    /// [`SlipRobot::derivative_at_trig`] with the lateral curve read from its [`ShapeTable`](crate::tire::ShapeTable)
    /// (the same function to `3·10⁻¹³` of the peak): the integrator's later stages.
    #[inline]
    pub(crate) fn derivative_at_trig_tabled(
        &self,
        s: &RobotState,
        tau: Torques,
        (sin, cos): (f64, f64),
        lateral: &crate::tire::ShapeTable,
    ) -> RobotState {
        let (u, w) = crate::frame::to_body_trig((sin, cos), s.vx, s.vy);
        let k = self.params.geometry().kinematics_body(u, w, s.phidot);
        let ([sr1, sr2], q) = self.slip_ratios_and_tangent(&k, s.omega1, s.omega2);
        let (dw, t) = (self.wheel_peak(), self.surface.tyre);
        let lon = &self.surface.longitudinal;
        let fl = match t {
            TyreModel::MagicFormula => lateral.force(q, self.lateral_peak()),
            _ => t.force(&self.surface.lateral, q.atan(), self.lateral_peak()),
        };
        let forces = self.combined(t.force(lon, sr1, dw), t.force(lon, sr2, dw), fl);
        self.dynamics(s, tau, (sin, cos), &forces)
    }

    /// [`SlipRobot::derivative_with_trig`] with the lateral curve's value and slope read from its
    /// [`ShapeTable`](crate::tire::ShapeTable) ([`SlipRobot::contact_body_tabled`]):
    /// the first stage of an exponential step, whose contact gives the wheel-spin rates and the
    /// sample's record.
    #[inline]
    pub(crate) fn derivative_with_contact_tabled(
        &self,
        s: &RobotState,
        tau: Torques,
        (sin, cos): (f64, f64),
        lateral: &crate::tire::ShapeTable,
    ) -> (RobotState, Contact) {
        let (u, w) = crate::frame::to_body_trig((sin, cos), s.vx, s.vy);
        let contact = self.contact_body_tabled(u, w, s.phidot, s.omega1, s.omega2, lateral);
        (self.dynamics(s, tau, (sin, cos), &contact.forces), contact)
    }

    /// [`SlipRobot::contact_body`] with the lateral curve's value and slope read from its
    /// [`ShapeTable`](crate::tire::ShapeTable): the same kinematics and slips, the
    /// forces to `3·10⁻¹³` of the peak and the lateral slope to `3·10⁻¹⁰` of the peak slope
    /// (tests); the slip angle is `atan q` as there.
    #[inline]
    pub(crate) fn contact_body_tabled(
        &self,
        u: f64,
        w: f64,
        phidot: f64,
        omega1: f64,
        omega2: f64,
        lateral: &crate::tire::ShapeTable,
    ) -> Contact {
        let kinematics = self.params.geometry().kinematics_body(u, w, phidot);
        let ([sr1, sr2], q) = self.slip_ratios_and_tangent(&kinematics, omega1, omega2);
        let (dw, t) = (self.wheel_peak(), self.surface.tyre);
        let lon = &self.surface.longitudinal;
        let lat = match t {
            TyreModel::MagicFormula => lateral.force_and_slope(q, self.lateral_peak()),
            _ => t.force_and_slope(&self.surface.lateral, q.atan(), self.lateral_peak()),
        };
        let (forces, slopes) =
            self.combined_with_slopes(t.force_and_slope(lon, sr1, dw), t.force_and_slope(lon, sr2, dw), lat);
        Contact { kinematics, slip: Slip { sr1, sr2, sa: q.atan() }, forces, slopes }
    }

    /// The forces from the curves' values, with [`CombinedSlip`] applied.
    #[inline]
    fn combined(&self, f1: f64, f2: f64, fl: f64) -> Forces {
        let [s1, s2, sl] = self.combined_scale(f1, f2, fl);
        Forces { f1: s1 * f1, f2: s2 * f2, f3: -sl * fl }
    }

    /// Eqs. (1.1)–(1.2) given the forces.
    #[inline]
    fn dynamics(&self, s: &RobotState, tau: Torques, (sin, cos): (f64, f64), forces: &Forces) -> RobotState {
        let p = &self.params;
        let Forces { f1, f2, f3 } = *forces;
        RobotState {
            x: s.vx,
            y: s.vy,
            phi: s.phidot,
            vx: ((f1 + f2) * cos - f3 * sin) / p.mass,
            vy: ((f1 + f2) * sin + f3 * cos) / p.mass,
            phidot: ((f1 - f2) * p.half_track - f3 * p.axle_offset) / p.yaw_inertia,
            omega1: (tau.tau1 - f1 * p.wheel_radius) / p.wheel_inertia,
            omega2: (tau.tau2 - f2 * p.wheel_radius) / p.wheel_inertia,
        }
    }

    /// Eqs. (1.1)–(1.2) under held torques with the traction forces given: the rigid-body and
    /// wheel dynamics alone. The seam for another tyre model: [`SlipRobot::slip`] gives the
    /// slips at a state (from [`crate::frame::AxleGeometry::kinematics`]), the tyre model their
    /// forces (`F3` opposing the lateral slip, signs as in [`crate::frame`]), and this the
    /// motion. [`SlipRobot::derivative`] is this with the Magic Formula's forces.
    pub fn derivative_from_forces(&self, s: &RobotState, tau: Torques, forces: &Forces) -> RobotState {
        self.dynamics(s, tau, s.phi.sin_cos(), forces)
    }

    /// Time derivative of the state under held torques.
    pub fn derivative(&self, s: &RobotState, tau: Torques) -> RobotState {
        self.derivative_with_contact(s, tau).0
    }

    /// An upper bound on the magnitude of the Jacobian's eigenvalues at `s`, s⁻¹, used to pick a
    /// stable explicit substep. The wheel-spin modes dominate:
    /// `λ ≈ B·C·D·(r²/Iw + 2/M)/D(vi)`, growing as `1/v` (≈ 1.9·10³ s⁻¹ at 2 m/s on μ = 0.3);
    /// the lateral mode adds `B·C·D_lat·(1/M + d²/I)/D(v)`.
    pub fn stiffness_bound(&self, s: &RobotState) -> f64 {
        let (u, _) = crate::frame::to_body(s.phi, s.vx, s.vy);
        self.stiffness_bound_body(u, s.phidot)
    }

    /// [`SlipRobot::stiffness_bound`] from the forward speed `u` of `Pc` and the yaw rate (body
    /// frame: what [`SlipRobot::stiffness_bound`] rotates the state's velocity into).
    pub(crate) fn stiffness_bound_body(&self, u: f64, phidot: f64) -> f64 {
        let (cx, wheel_divisor, lateral) = self.stiffness_parts(u, phidot);
        let p = &self.params;
        cx * (p.wheel_radius * p.wheel_radius / p.wheel_inertia + 2.0 / p.mass) / wheel_divisor + lateral
    }

    /// The parts shared by the stiffness bounds: the longitudinal cornering stiffness `B·C·D`, the
    /// smaller wheel's slip divisor `D(vi)`, and the lateral mode `B·C·D_lat·(1/M + d²/I)/D(v)`.
    fn stiffness_parts(&self, u: f64, phidot: f64) -> (f64, f64, f64) {
        let p = &self.params;
        // The lateral speed does not enter the bounds.
        let k = p.geometry().kinematics_body(u, 0.0, phidot);
        let eps = p.slip_speed_epsilon;
        let cx = self.surface.longitudinal.stiffness(self.wheel_peak()).abs();
        let cy = self.surface.lateral.stiffness(self.lateral_peak()).abs();
        let lateral = cy * (1.0 / p.mass + p.axle_offset * p.axle_offset / p.yaw_inertia) / slip_divisor(k.v, eps);
        (cx, slip_divisor(k.v1.abs().min(k.v2.abs()), eps), lateral)
    }

    /// The wheel-spin modes' rates `λi = ki·rw²/(Iw·D(vi))`, s⁻¹, at a contact already computed,
    /// with `ki` the longitudinal slope at the current slip (negative beyond the peak, where the
    /// mode grows).
    pub(crate) fn wheel_spin_rates_at(&self, c: &Contact) -> [f64; 2] {
        let p = &self.params;
        let eps = p.slip_speed_epsilon;
        let rate = |k: f64, v: f64| k * p.wheel_radius * p.wheel_radius / (p.wheel_inertia * slip_divisor(v, eps));
        [rate(c.slopes[0], c.kinematics.v1), rate(c.slopes[1], c.kinematics.v2)]
    }

    /// What remains stiff once the wheel-spin diagonal is integrated exactly (ETDRK4), s⁻¹: the
    /// body's own traction modes `B·C·D·(2/M)/D(v)` and the lateral one, plus the wheel–body
    /// coupling, whose eigenvalues are `±B·C·D·rw·√(2/(Iw·M))/D(v)` (≈ 2·10² s⁻¹ at 2 m/s).
    pub fn explicit_stiffness_bound(&self, s: &RobotState) -> f64 {
        let (u, _) = crate::frame::to_body(s.phi, s.vx, s.vy);
        self.explicit_stiffness_bound_body(u, s.phidot)
    }

    /// [`SlipRobot::explicit_stiffness_bound`] from the forward speed `u` of `Pc` and the yaw
    /// rate.
    pub(crate) fn explicit_stiffness_bound_body(&self, u: f64, phidot: f64) -> f64 {
        let (cx, wheel_divisor, lateral) = self.stiffness_parts(u, phidot);
        let p = &self.params;
        let coupling = cx * p.wheel_radius * (2.0 / (p.wheel_inertia * p.mass)).sqrt();
        (cx * 2.0 / p.mass + coupling) / wheel_divisor + lateral
    }

    /// Kinetic energy of body and wheels, J.
    pub fn kinetic_energy(&self, s: &RobotState) -> f64 {
        let p = &self.params;
        0.5 * p.mass * (s.vx * s.vx + s.vy * s.vy)
            + 0.5 * p.yaw_inertia * s.phidot * s.phidot
            + 0.5 * p.wheel_inertia * (s.omega1 * s.omega1 + s.omega2 * s.omega2)
    }
}

#[cfg(test)]
mod tests;
