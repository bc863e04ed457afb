//! The sampled-data pursuit loop.
//!
//! Each control period `Δ` (default 1 ms) the pursuer's controller reads a [`Measurement`] —
//! what sensors give: pose, body velocities, yaw rate, wheel spin rates — and the evader's
//! position, and returns an input held over the period (zero-order hold). The evader's policy
//! picks a heading, also held. The plant then integrates over the period in `n` equal RK4
//! substeps, `n = max(⌈Δ/h⌉, ⌈Δ·λ/ρ⌉)` with `h` the configured plant step, `λ` the vehicle's
//! stiffness bound at the start of the period and `ρ = 2` (inside RK4's real stability limit
//! 2.785): the configured step is used unless the wheel-spin modes, stiff as `1/v` near
//! standstill, need a smaller one.
//!
//! Capture: after every substep the distance `|PE|` is checked; when it first falls to `l` or
//! below, the capture instant is located inside the substep by linear interpolation of the
//! distance (error `O(h²)`, far below a microsecond at the default steps).
//!
//! With [`Integrator::Etdrk4`] each substep is an exponential RK4 step that integrates the
//! vehicle's stiff diagonal modes (the wheel spins) exactly, and the substep count only has to
//! keep the remaining explicit part stable.
//!
//! The controller never sees the plant's state or forces directly: it gets a [`Measurement`],
//! built by the vehicle from its state, which has no force fields.

use super::ode::{OdeVector, RK4};
use crate::frame::{Point, Pose};
use serde::{Deserialize, Serialize};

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
}

/// Which kind of segment of the nominal pursuit the pursuer is on.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Serialize, Deserialize)]
#[serde(rename_all = "lowercase")]
pub enum Segment {
    /// A straight run.
    Straight,
    /// A turn.
    Curve,
}

impl Segment {
    /// The name used in output files.
    pub fn as_str(self) -> &'static str {
        match self {
            Segment::Straight => "straight",
            Segment::Curve => "curve",
        }
    }
}

/// A controller's decision for one control period.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Action<I> {
    /// The input, held over the period.
    pub input: I,
    /// The segment of the nominal pursuit, where the controller knows it.
    pub segment: Option<Segment>,
    /// An observer's estimate of the lateral traction `F3`, N, where the controller has one.
    pub f3_hat: Option<f64>,
}

impl<I> Action<I> {
    /// An action with only an input.
    pub fn input(input: I) -> Self {
        Self { input, segment: None, f3_hat: None }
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
    /// The stiffness bound of what an exponential step treats explicitly, s⁻¹.
    fn explicit_stiffness_bound(&self, state: &Self::State) -> f64 {
        self.stiffness_bound(state)
    }
    /// Fills the body's columns of a trajectory row.
    fn fill_sample(&self, state: &Self::State, input: &Self::Input, row: &mut Sample);
}

/// The pursuer's controller: measurement and evader position in, input out.
pub trait Pursuer<I> {
    /// Decides the input for the period starting at `m.t`.
    fn act(&mut self, m: &Measurement, evader: Point) -> Action<I>;
}

/// The evader's heading policy (simple motion: constant speed, free heading).
pub trait EvaderPolicy {
    /// Heading of the evader's velocity, rad, for the period starting at `t`.
    fn heading(&mut self, t: f64, evader: Point, pursuer: &Pose) -> f64;
}

/// One row of a trajectory: the state at a control sample and the input held from then on.
/// Fields a run does not have stay `None`.
#[derive(Debug, Clone, Copy, PartialEq, Default)]
#[allow(missing_docs)]
pub struct Sample {
    pub t: f64,
    pub px: f64,
    pub py: f64,
    pub phi: f64,
    pub vx: f64,
    pub vy: f64,
    pub phidot: f64,
    pub omega1: Option<f64>,
    pub omega2: Option<f64>,
    pub tau1: Option<f64>,
    pub tau2: Option<f64>,
    pub f1: Option<f64>,
    pub f2: Option<f64>,
    pub f3: Option<f64>,
    pub f3_hat: Option<f64>,
    pub sr1: Option<f64>,
    pub sr2: Option<f64>,
    pub sa: Option<f64>,
    pub v: Option<f64>,
    pub eta_dot: Option<f64>,
    pub ex: f64,
    pub ey: f64,
    pub segment: Option<Segment>,
    /// Curvature input of a kinematic pursuer, 1/m (not a CSV column).
    pub curvature: Option<f64>,
}

/// Receives each trajectory row as the loop produces it (the observer of the run).
pub trait Recorder {
    /// Called once per control sample.
    fn record(&mut self, sample: &Sample);
    /// Whether it reads the vehicle's columns (forces, slips, …); if not, the loop skips computing
    /// them.
    fn needs_vehicle_columns(&self) -> bool {
        true
    }
}

impl Recorder for Vec<Sample> {
    fn record(&mut self, sample: &Sample) {
        self.push(*sample);
    }
}

impl Recorder for () {
    fn record(&mut self, _sample: &Sample) {}

    fn needs_vehicle_columns(&self) -> bool {
        false
    }
}

/// Timing and game settings of a run.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct SimulationSettings {
    /// Control period `Δ`, s.
    pub control_period: f64,
    /// Largest plant substep `h`, s.
    pub plant_step: f64,
    /// Capture radius `l`, m.
    pub capture_radius: f64,
    /// Time limit, s.
    pub time_limit: f64,
    /// Evader speed `w2`, m/s.
    pub evader_speed: f64,
    /// The plant integrator.
    pub integrator: Integrator,
}

/// The plant integrator of the sampled-data loop.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Serialize, Deserialize, Default)]
#[serde(rename_all = "lowercase")]
pub enum Integrator {
    /// Classical RK4 (substeps shrink where the wheel-spin modes are stiff).
    #[default]
    Rk4,
    /// Exponential time-differencing RK4 with the wheel-spin modes' rates: the stiff modes are
    /// integrated exactly, so a substep can be as long as the control period.
    Etdrk4,
}

/// How a run ended.
#[derive(Debug, Clone, Copy, PartialEq)]
pub enum Outcome {
    /// `|PE| ≤ l` at this time, s (located inside the substep).
    Captured(f64),
    /// The time limit was reached first.
    TimeLimit,
    /// The state became non-finite at this time (never expected; reported rather than hidden).
    Diverged(f64),
}

/// The result of a run.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct RunResult<S> {
    /// How it ended.
    pub outcome: Outcome,
    /// Time at which the run stopped, s.
    pub end_time: f64,
    /// Distance `|PE|` at the end, m (`l` at a capture).
    pub final_distance: f64,
    /// Smallest distance seen, m.
    pub min_distance: f64,
    /// Pursuer state at the end.
    pub final_state: S,
    /// Evader position at the end.
    pub final_evader: Point,
}

impl<S> RunResult<S> {
    /// Capture time, s, if captured.
    pub fn capture_time(&self) -> Option<f64> {
        match self.outcome {
            Outcome::Captured(t) => Some(t),
            _ => None,
        }
    }
}

/// RK4 step budget `h·λ ≤ ρ` for the stiff modes.
const STABILITY_BUDGET: f64 = 2.0;

/// ETDRK4 step budget `h·λe ≤ ρ` for what it treats explicitly (the body's traction modes and
/// the wheel–body coupling, [`Vehicle::explicit_stiffness_bound`]). Stability would allow about 2;
/// this is set by accuracy. `λe` grows with μ (≈ 270 s⁻¹ on μ = 0.3 at 2 m/s, 900 s⁻¹ on μ = 1),
/// and with one 1 ms step everywhere the capture time of Stage 3 was 0.7 ms off a fine RK4 run on
/// μ = 0.3 but 14 ms on μ = 0.5 and 173 ms on μ = 1. With `ρ = 0.35`, μ = 0.3 keeps one step per
/// millisecond down to 1.55 m/s, and higher μ takes 2–3 substeps.
const EXPONENTIAL_ACCURACY_BUDGET: f64 = 0.35;

/// Runs the pursuit from `state` and `evader` until capture or the time limit.
pub fn simulate<V: Vehicle>(
    vehicle: &V,
    pursuer: &mut dyn Pursuer<V::Input>,
    evader_policy: &mut dyn EvaderPolicy,
    settings: &SimulationSettings,
    mut state: V::State,
    mut evader: Point,
    recorder: &mut dyn Recorder,
) -> RunResult<V::State> {
    let l = settings.capture_radius;
    let dt = settings.control_period;
    let periods = (settings.time_limit / dt - 1e-9).ceil().max(0.0) as u64;
    let base_substeps = (dt / settings.plant_step - 1e-9).ceil().max(1.0) as u64;
    let mut dist = vehicle.pose(&state).position.distance(evader);
    let mut min_distance = dist;
    let finish = |outcome, end_time, final_distance, min_distance, state, evader| RunResult {
        outcome,
        end_time,
        final_distance,
        min_distance,
        final_state: state,
        final_evader: evader,
    };
    if dist <= l {
        return finish(Outcome::Captured(0.0), 0.0, dist, dist, state, evader);
    }
    for k in 0..periods {
        let t = k as f64 * dt;
        let m = vehicle.measure(t, &state);
        let pose = m.pose;
        let action = pursuer.act(&m, evader);
        let input = vehicle.actuate(action.input);
        let heading = evader_policy.heading(t, evader, &pose);
        let (hs, hc) = heading.sin_cos();
        let mut row = Sample {
            t,
            px: pose.position.x,
            py: pose.position.y,
            phi: pose.heading,
            ex: evader.x,
            ey: evader.y,
            segment: action.segment,
            f3_hat: action.f3_hat,
            ..Default::default()
        };
        if recorder.needs_vehicle_columns() {
            vehicle.fill_sample(&state, &input, &mut row);
        }
        recorder.record(&row);

        let exponential = settings.integrator == Integrator::Etdrk4;
        let lambda =
            if exponential { vehicle.explicit_stiffness_bound(&state) } else { vehicle.stiffness_bound(&state) };
        let budget = if exponential { EXPONENTIAL_ACCURACY_BUDGET } else { STABILITY_BUDGET };
        let stiff_substeps = (dt * lambda / budget).ceil();
        let n = if stiff_substeps.is_finite() { base_substeps.max(stiff_substeps as u64) } else { base_substeps };
        let h = dt / n as f64;
        let mut rhs = |_t: f64, y: &V::State| vehicle.derivative(y, &input);
        for j in 0..n {
            let tj = t + j as f64 * h;
            state = match exponential.then(|| vehicle.exponential_step(&state, &input, h)).flatten() {
                Some(next) => next,
                None => RK4.step(&mut rhs, tj, &state, h),
            };
            // Evader: simple motion, exact over the substep from its position at the period start.
            let travelled = settings.evader_speed * (j + 1) as f64 * h;
            let e_new = Point::new(evader.x + travelled * hc, evader.y + travelled * hs);
            if !state.is_finite() {
                return finish(Outcome::Diverged(tj + h), tj + h, dist, min_distance, state, e_new);
            }
            let p = vehicle.pose(&state).position;
            let d_new = ((p.x - e_new.x).powi(2) + (p.y - e_new.y).powi(2)).sqrt();
            min_distance = min_distance.min(d_new);
            if d_new <= l {
                let frac = ((dist - l) / (dist - d_new)).clamp(0.0, 1.0);
                let tc = tj + frac * h;
                if tc <= settings.time_limit {
                    return finish(Outcome::Captured(tc), tj + h, d_new, min_distance, state, e_new);
                }
            }
            dist = d_new;
            if j + 1 == n {
                evader = e_new;
            }
        }
    }
    let end = periods as f64 * dt;
    finish(Outcome::TimeLimit, end, dist, min_distance, state, evader)
}
