//! The doors of the engine: what a body gives ([`Vehicle`]: its dynamics, its sensors'
//! [`Measurement`], its record), what a pursuer's controller and an evader's policy see and
//! return ([`Pursuer`], [`EvaderPolicy`], [`Action`]), how the two are paired ([`Players`]), and
//! what a recorder receives ([`Sample`], [`Recorder`]). A controller gets a [`Measurement`],
//! which has no force fields: never the plant's state or forces.

use super::ode::OdeVector;
use crate::frame::{Point, Pose};
use serde::Serialize;

/// What the pursuer's sensors give at a control sample. Contains no traction forces.
#[derive(Debug, Clone, Copy, PartialEq, Default)]
pub struct Measurement {
    /// Sample time, s.
    pub t: f64,
    /// Pose of the pursuer (`Pc` and heading φ).
    pub pose: Pose,
    /// Velocity of `Pc` along the heading, m/s.
    pub forward_speed: f64,
    /// Velocity of `Pc` along the left axis `e_lat`, m/s.
    pub lateral_speed: f64,
    /// Yaw rate φ̇, rad/s.
    pub yaw_rate: f64,
    /// Wheel spin rates `(θ̇1, θ̇2)`, rad/s, for a wheeled body.
    pub wheel_spin: Option<[f64; 2]>,
    /// The control period `Δ` over which the coming input will be held, s. Set by the engine
    /// (a vehicle's [`Vehicle::measure`] leaves it 0), so that a controller's assumed hold is
    /// always the engine's real one.
    pub period: f64,
    /// `(sin φ, cos φ)` of `pose.heading`, where the body computed it for its body-frame speeds
    /// (the guidance reads it instead of computing it again); `None`: whoever needs it computes
    /// it. It must be the heading's own, to the bit.
    pub heading_sin_cos: Option<(f64, f64)>,
}

impl Measurement {
    /// `(sin φ, cos φ)` of the measured heading.
    #[inline]
    pub fn heading_trig(&self) -> (f64, f64) {
        self.heading_sin_cos.unwrap_or_else(|| self.pose.heading.sin_cos())
    }
}

pub use crate::game::Segment;

/// Named scalar diagnostics a controller attaches to an action (an observer's estimate, a
/// sliding variable, …): at most [`Diagnostics::CAPACITY`] of them, stored inline (no
/// allocation per sample). Names are the controller's; a writer maps the names it knows to its
/// columns (trajectory.csv's `F3_hat` is the near-optimal pursuer's [`F3_HAT`]).
#[derive(Debug, Clone, Copy, PartialEq, Default)]
pub struct Diagnostics {
    names: [&'static str; Diagnostics::CAPACITY],
    values: [f64; Diagnostics::CAPACITY],
    len: usize,
}

/// The name of the lateral-traction observer's estimate `F̂3`, N.
pub const F3_HAT: &str = "F3_hat";

/// The name of a guided pursuer's turn direction on a curve: +1 left, −1 right, 0 straight.
pub const TURN: &str = "turn";

impl Diagnostics {
    /// How many values an action can carry.
    pub const CAPACITY: usize = 4;

    /// These diagnostics and one more (`name` replaces an earlier value of the same name; beyond
    /// the capacity the value is dropped, in debug builds a panic).
    pub fn with(mut self, name: &'static str, value: f64) -> Self {
        if let Some(i) = self.names[..self.len].iter().position(|n| *n == name) {
            self.values[i] = value;
        } else if self.len < Self::CAPACITY {
            self.names[self.len] = name;
            self.values[self.len] = value;
            self.len += 1;
        } else {
            debug_assert!(false, "more than {} diagnostics", Self::CAPACITY);
        }
        self
    }

    /// The value of `name`, if given.
    pub fn get(&self, name: &str) -> Option<f64> {
        self.names[..self.len].iter().position(|n| *n == name).map(|i| self.values[i])
    }

    /// The `(name, value)` pairs, in the order given.
    pub fn iter(&self) -> impl Iterator<Item = (&'static str, f64)> + '_ {
        self.names[..self.len].iter().copied().zip(self.values[..self.len].iter().copied())
    }

    /// Whether there are none.
    pub fn is_empty(&self) -> bool {
        self.len == 0
    }
}

/// A controller's decision for one control period.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Action<I> {
    /// The input, held over the period.
    pub input: I,
    /// The segment of the nominal pursuit, where the controller knows it.
    pub segment: Option<Segment>,
    /// The controller's diagnostics for the period.
    pub diagnostics: Diagnostics,
}

impl<I> Action<I> {
    /// An action with only an input.
    pub fn input(input: I) -> Self {
        Self { input, segment: None, diagnostics: Diagnostics::default() }
    }
}

/// A pursuer body the engine can integrate.
pub trait Vehicle {
    /// The integrator's state vector.
    type State: OdeVector;
    /// The held input (torques, curvature, …).
    type Input: Copy;
    /// Time derivative of the state under a held input.
    fn derivative(&self, state: &Self::State, input: &Self::Input) -> Self::State;
    /// The pose of the body's reference point.
    fn pose(&self, state: &Self::State) -> Pose;
    /// What the sensors measure.
    fn measure(&self, t: f64, state: &Self::State) -> Measurement;
    /// The input the actuators really apply (saturation); identity by default.
    fn actuate(&self, input: Self::Input) -> Self::Input {
        input
    }
    /// An upper bound on the Jacobian's spectral radius, s⁻¹ (0: not stiff).
    fn stiffness_bound(&self, _state: &Self::State) -> f64 {
        0.0
    }
    /// One exponential (ETDRK4) step with the vehicle's stiff diagonal rates, if it has any, and
    /// the stiffness bound left for the explicit part; `None`: the vehicle has no stiff diagonal.
    fn exponential_step(&self, _state: &Self::State, _input: &Self::Input, _h: f64) -> Option<Self::State> {
        None
    }
    /// [`Vehicle::exponential_step`] from the state a control sample measured, `m` being that
    /// measurement (a vehicle reuses what it computed there, the heading's `sin_cos`; the same
    /// bits as [`Vehicle::exponential_step`]).
    fn exponential_step_measured(
        &self,
        state: &Self::State,
        input: &Self::Input,
        h: f64,
        _m: &Measurement,
    ) -> Option<Self::State> {
        self.exponential_step(state, input, h)
    }
    /// [`Vehicle::exponential_step_measured`] and the [`Vehicle::record`] at `state` together: a
    /// vehicle whose step's first stage evaluates the contact the record reports overrides it, so
    /// that a run that records its body does not evaluate the tyre model twice at each sample.
    fn exponential_step_recorded(
        &self,
        state: &Self::State,
        input: &Self::Input,
        h: f64,
        m: &Measurement,
    ) -> Option<(Self::State, Self::Record)> {
        self.exponential_step_measured(state, input, h, m).map(|next| (next, self.record(state, input)))
    }
    /// The stiffness bound of what an exponential step treats explicitly, s⁻¹.
    fn explicit_stiffness_bound(&self, state: &Self::State) -> f64 {
        self.stiffness_bound(state)
    }
    /// [`Vehicle::measure`] and the bound the period's substeps are chosen by
    /// ([`Vehicle::explicit_stiffness_bound`] for `exponential`, else
    /// [`Vehicle::stiffness_bound`]) at the same `state`, together: a vehicle whose two share
    /// work (the heading's `sin_cos`) overrides it, with the same values.
    fn measure_with_bound(&self, t: f64, state: &Self::State, exponential: bool) -> (Measurement, f64) {
        let bound = if exponential { self.explicit_stiffness_bound(state) } else { self.stiffness_bound(state) };
        (self.measure(t, state), bound)
    }
    /// What the body records at a control sample beside the pose (velocities, forces, slips,
    /// the input applied): its own type, with field names that are its telemetry columns.
    type Record: Copy + Default + PartialEq + std::fmt::Debug + Serialize;
    /// The body's record at `state` with `input` applied.
    fn record(&self, state: &Self::State, input: &Self::Input) -> Self::Record;
}

impl<V: Vehicle + ?Sized> Vehicle for &V {
    type State = V::State;
    type Input = V::Input;
    #[inline]
    fn derivative(&self, state: &Self::State, input: &Self::Input) -> Self::State {
        (**self).derivative(state, input)
    }
    fn pose(&self, state: &Self::State) -> Pose {
        (**self).pose(state)
    }
    fn measure(&self, t: f64, state: &Self::State) -> Measurement {
        (**self).measure(t, state)
    }
    fn actuate(&self, input: Self::Input) -> Self::Input {
        (**self).actuate(input)
    }
    fn stiffness_bound(&self, state: &Self::State) -> f64 {
        (**self).stiffness_bound(state)
    }
    fn exponential_step(&self, state: &Self::State, input: &Self::Input, h: f64) -> Option<Self::State> {
        (**self).exponential_step(state, input, h)
    }
    fn exponential_step_measured(
        &self,
        state: &Self::State,
        input: &Self::Input,
        h: f64,
        m: &Measurement,
    ) -> Option<Self::State> {
        (**self).exponential_step_measured(state, input, h, m)
    }
    fn exponential_step_recorded(
        &self,
        state: &Self::State,
        input: &Self::Input,
        h: f64,
        m: &Measurement,
    ) -> Option<(Self::State, Self::Record)> {
        (**self).exponential_step_recorded(state, input, h, m)
    }
    fn explicit_stiffness_bound(&self, state: &Self::State) -> f64 {
        (**self).explicit_stiffness_bound(state)
    }
    fn measure_with_bound(&self, t: f64, state: &Self::State, exponential: bool) -> (Measurement, f64) {
        (**self).measure_with_bound(t, state, exponential)
    }
    type Record = V::Record;
    fn record(&self, state: &Self::State, input: &Self::Input) -> Self::Record {
        (**self).record(state, input)
    }
}

/// The pursuer's controller: measurement and evader position in, input out.
pub trait Pursuer<I> {
    /// Decides the input for the period starting at `m.t`, held for `m.period`.
    fn act(&mut self, m: &Measurement, evader: Point) -> Action<I>;
    /// Forgets everything learned in a run (observers, integrals, held references), as at a new
    /// run. Stateless controllers need not implement it.
    fn reset(&mut self) {}
}

/// The evader's heading policy (simple motion: constant speed, free heading).
pub trait EvaderPolicy {
    /// Heading of the evader's velocity, rad, for the period starting at `t`.
    fn heading(&mut self, t: f64, evader: Point, pursuer: &Pose) -> f64;
    /// `(sin ψ, cos ψ)` of that heading `ψ`: what the engine moves the evader along. A policy
    /// that has the direction as a vector overrides it and spares the angle's round trip (an
    /// `atan2` and a `sin_cos` per sample); it must give the same direction as
    /// [`EvaderPolicy::heading`].
    fn heading_sin_cos(&mut self, t: f64, evader: Point, pursuer: &Pose) -> (f64, f64) {
        self.heading(t, evader, pursuer).sin_cos()
    }
    /// Forgets the state of a run, if the policy has any.
    fn reset(&mut self) {}
}

impl<I, P: Pursuer<I> + ?Sized> Pursuer<I> for &mut P {
    fn act(&mut self, m: &Measurement, evader: Point) -> Action<I> {
        (**self).act(m, evader)
    }
    fn reset(&mut self) {
        (**self).reset()
    }
}

impl<I, P: Pursuer<I> + ?Sized> Pursuer<I> for Box<P> {
    fn act(&mut self, m: &Measurement, evader: Point) -> Action<I> {
        (**self).act(m, evader)
    }
    fn reset(&mut self) {
        (**self).reset()
    }
}

impl<E: EvaderPolicy + ?Sized> EvaderPolicy for &mut E {
    fn heading(&mut self, t: f64, evader: Point, pursuer: &Pose) -> f64 {
        (**self).heading(t, evader, pursuer)
    }
    fn heading_sin_cos(&mut self, t: f64, evader: Point, pursuer: &Pose) -> (f64, f64) {
        (**self).heading_sin_cos(t, evader, pursuer)
    }
    fn reset(&mut self) {
        (**self).reset()
    }
}

impl<E: EvaderPolicy + ?Sized> EvaderPolicy for Box<E> {
    fn heading(&mut self, t: f64, evader: Point, pursuer: &Pose) -> f64 {
        (**self).heading(t, evader, pursuer)
    }
    fn heading_sin_cos(&mut self, t: f64, evader: Point, pursuer: &Pose) -> (f64, f64) {
        (**self).heading_sin_cos(t, evader, pursuer)
    }
    fn reset(&mut self) {
        (**self).reset()
    }
}

/// Both players of a run, asked once per control sample: first the pursuer, then the evader
/// (in that order, so that two players who consult the same guidance can share one answer, see
/// [`crate::guidance::OptimalPlay`]).
pub trait Players<I> {
    /// The pursuer's action for the period starting at `m.t`.
    fn pursue(&mut self, m: &Measurement, evader: Point) -> Action<I>;
    /// The evader's heading, rad (world frame), for the period starting at `t`; `pursuer` is the
    /// pursuer's true pose.
    fn evade(&mut self, t: f64, evader: Point, pursuer: &Pose) -> f64;
    /// `(sin ψ, cos ψ)` of [`Players::evade`]'s heading `ψ`, which the engine moves the evader
    /// along (see [`EvaderPolicy::heading_sin_cos`]).
    fn evade_sin_cos(&mut self, t: f64, evader: Point, pursuer: &Pose) -> (f64, f64) {
        self.evade(t, evader, pursuer).sin_cos()
    }
    /// Both players forget the state of a run.
    fn reset(&mut self);
}

/// Any pursuer with any evader policy, each deciding on its own.
#[derive(Debug, Clone, Copy, PartialEq, Default)]
pub struct Pair<P, E> {
    /// The pursuer's controller.
    pub pursuer: P,
    /// The evader's policy.
    pub evader: E,
}

impl<I, P: Pursuer<I>, E: EvaderPolicy> Players<I> for Pair<P, E> {
    fn pursue(&mut self, m: &Measurement, evader: Point) -> Action<I> {
        self.pursuer.act(m, evader)
    }
    fn evade(&mut self, t: f64, evader: Point, pursuer: &Pose) -> f64 {
        self.evader.heading(t, evader, pursuer)
    }
    fn evade_sin_cos(&mut self, t: f64, evader: Point, pursuer: &Pose) -> (f64, f64) {
        self.evader.heading_sin_cos(t, evader, pursuer)
    }
    fn reset(&mut self) {
        self.pursuer.reset();
        self.evader.reset();
    }
}

impl<I, P: Players<I> + ?Sized> Players<I> for Box<P> {
    fn pursue(&mut self, m: &Measurement, evader: Point) -> Action<I> {
        (**self).pursue(m, evader)
    }
    fn evade(&mut self, t: f64, evader: Point, pursuer: &Pose) -> f64 {
        (**self).evade(t, evader, pursuer)
    }
    fn evade_sin_cos(&mut self, t: f64, evader: Point, pursuer: &Pose) -> (f64, f64) {
        (**self).evade_sin_cos(t, evader, pursuer)
    }
    fn reset(&mut self) {
        (**self).reset()
    }
}

/// One row of a trajectory: the pose of both players at a control sample, the controller's
/// segment and diagnostics for the period that starts there, and the body's own record `R`
/// ([`Vehicle::Record`]: velocities, forces, slips, the input applied).
#[derive(Debug, Clone, Copy, PartialEq, Default)]
pub struct Sample<R> {
    /// Sample time, s.
    pub t: f64,
    /// Pursuer's reference point x, m.
    pub px: f64,
    /// Pursuer's reference point y, m.
    pub py: f64,
    /// Pursuer's heading φ, rad.
    pub phi: f64,
    /// Evader x, m.
    pub ex: f64,
    /// Evader y, m.
    pub ey: f64,
    /// The controller's segment of the nominal pursuit.
    pub segment: Option<Segment>,
    /// The controller's diagnostics.
    pub diagnostics: Diagnostics,
    /// The body's record (its default when the recorder does not read it).
    pub body: R,
}

/// Receives each trajectory row as the loop produces it (the observer of the run).
pub trait Recorder<R> {
    /// Called once per control sample.
    fn record(&mut self, sample: &Sample<R>);
    /// Whether it reads the body's record; if not, the loop skips computing it (forces, slips)
    /// and the row carries the record's default.
    fn needs_body_record(&self) -> bool {
        true
    }
}

impl<R: Copy> Recorder<R> for Vec<Sample<R>> {
    fn record(&mut self, sample: &Sample<R>) {
        self.push(*sample);
    }
}

impl<R> Recorder<R> for () {
    fn record(&mut self, _sample: &Sample<R>) {}

    fn needs_body_record(&self) -> bool {
        false
    }
}
