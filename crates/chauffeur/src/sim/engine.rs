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

use super::interface::{Action, EvaderPolicy, Measurement, Pair, Players, Pursuer, Recorder, Sample, Vehicle};
use super::ode::{OdeVector, RK4};
use super::outcome::{Outcome, RunResult};
use crate::frame::Point;
use serde::{Deserialize, Serialize};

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

impl Default for SimulationSettings {
    /// The paper's game (`l` = 0.5 m, `w2` = 0.5 m/s) with the default steps (1 ms control
    /// period, 0.1 ms RK4 substeps) and a 40-s time limit.
    fn default() -> Self {
        Self {
            control_period: 1e-3,
            plant_step: 1e-4,
            capture_radius: 0.5,
            time_limit: 40.0,
            evader_speed: 0.5,
            integrator: Integrator::Rk4,
        }
    }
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

/// RK4 step budget `h·λ ≤ ρ` for the stiff modes.
pub const STABILITY_BUDGET: f64 = 2.0;

/// The most plant substeps one control period may take. Scenario validation refuses a plant
/// whose stiffness would ask for more ([`crate::scenario::Scenario::validate`]); the engine
/// also clamps to it, so that no input can make a step run without end.
pub const MAX_SUBSTEPS_PER_PERIOD: u64 = 100_000;

/// ETDRK4 step budget `h·λe ≤ ρ` for what it treats explicitly (the body's traction modes and
/// the wheel–body coupling, [`Vehicle::explicit_stiffness_bound`]). Stability would allow about 2;
/// this is set by accuracy. `λe` grows with μ (≈ 270 s⁻¹ on μ = 0.3 at 2 m/s, 900 s⁻¹ on μ = 1),
/// and with one 1 ms step everywhere the capture time of Stage 3 was 0.7 ms off a fine RK4 run on
/// μ = 0.3 but 14 ms on μ = 0.5 and 173 ms on μ = 1. With `ρ = 0.35`, μ = 0.3 keeps one step per
/// millisecond down to 1.55 m/s, and higher μ takes 2–3 substeps.
pub const EXPONENTIAL_ACCURACY_BUDGET: f64 = 0.35;

/// What comes from outside the library for one control period: a pursuer input, an evader
/// heading, or both. A field left `None` is decided by the simulation's own player.
#[derive(Debug, Clone, Copy, PartialEq, Default)]
pub struct Control<I> {
    /// The pursuer's input for the period (then the simulation's pursuer is not asked).
    pub pursuer: Option<I>,
    /// The evader's heading, rad, world frame (then the simulation's evader is not asked).
    pub evader_heading: Option<f64>,
}

/// The last control sample of a stepped run: the row without the body's record, the state and
/// the input applied (the record is computed when asked for).
#[derive(Debug, Clone, Copy)]
struct LastSample<S, I, R> {
    row: Sample<R>,
    state: S,
    input: I,
}

/// A run that is driven one control period at a time: it owns the vehicle, the players, the
/// clock and the state. [`simulate`] is a loop over [`Simulation::step`]; a program that steps
/// a run itself gets the same trajectory bit for bit.
///
/// ```
/// use chauffeur::frame::Point;
/// use chauffeur::sim::{Control, Pair, Simulation, SimulationSettings, Unicycle};
/// use chauffeur::evader::Flee;
/// # use chauffeur::sim::{Action, Measurement, Pursuer};
/// # struct Straight;
/// # impl Pursuer<f64> for Straight {
/// #     fn act(&mut self, _m: &Measurement, _e: Point) -> Action<f64> { Action::input(0.0) }
/// # }
/// let body = Unicycle { speed: 2.0, min_radius: 2.0 };
/// let settings = SimulationSettings { time_limit: 10.0, ..SimulationSettings::default() };
/// let players = Pair { pursuer: Straight, evader: Flee };
/// let mut sim = Simulation::new(body, players, settings, [0.0, 0.0, 0.0], Point::new(3.0, 0.0));
/// // The evader's heading comes from outside for the first second (along +x, as the pursuer),
/// // then from its policy (straight away from the pursuer: +x again).
/// while sim.outcome().is_none() {
///     let heading = (sim.time() < 1.0).then_some(0.0);
///     sim.step_with(Control { pursuer: None, evader_heading: heading }, &mut ());
/// }
/// // The gap of 3 m closes at 2 − 0.5 m/s down to the capture radius 0.5 m.
/// let t = sim.outcome().unwrap().capture_time().unwrap();
/// assert!((t - 2.5 / 1.5).abs() < 1e-9);
/// ```
pub struct Simulation<V: Vehicle, P> {
    vehicle: V,
    players: P,
    settings: SimulationSettings,
    initial: (V::State, Point),
    state: V::State,
    evader: Point,
    /// Control periods completed.
    periods_done: u64,
    /// Control periods until the time limit.
    periods: u64,
    base_substeps: u64,
    dist: f64,
    min_distance: f64,
    result: Option<RunResult<V::State>>,
    last: Option<LastSample<V::State, V::Input, V::Record>>,
}

impl<V: Vehicle, P: Players<V::Input>> Simulation<V, P> {
    /// A run from the pursuer's `state` and the evader's position (time 0). A start inside the
    /// capture radius is a capture at 0.
    pub fn new(vehicle: V, players: P, settings: SimulationSettings, state: V::State, evader: Point) -> Self {
        let dt = settings.control_period;
        let mut sim = Self {
            vehicle,
            players,
            settings,
            initial: (state, evader),
            state,
            evader,
            periods_done: 0,
            periods: (settings.time_limit / dt - 1e-9).ceil().max(0.0) as u64,
            base_substeps: (dt / settings.plant_step - 1e-9).ceil().max(1.0) as u64,
            dist: 0.0,
            min_distance: 0.0,
            result: None,
            last: None,
        };
        sim.restart(state, evader);
        sim
    }

    fn restart(&mut self, state: V::State, evader: Point) {
        self.state = state;
        self.evader = evader;
        self.periods_done = 0;
        self.last = None;
        self.dist = self.vehicle.pose(&state).position.distance(evader);
        self.min_distance = self.dist;
        self.result = (self.dist <= self.settings.capture_radius).then(|| self.finish(Outcome::Captured(0.0), 0.0));
    }

    /// Back to the initial conditions at time 0; the players forget the run.
    pub fn reset(&mut self) {
        let (state, evader) = self.initial;
        self.reset_to(state, evader);
    }

    /// A new run from the given state and evader position (which become the initial conditions).
    pub fn reset_to(&mut self, state: V::State, evader: Point) {
        self.initial = (state, evader);
        self.players.reset();
        self.restart(state, evader);
    }

    fn finish(&self, outcome: Outcome, end_time: f64) -> RunResult<V::State> {
        RunResult {
            outcome,
            end_time,
            final_distance: self.dist,
            min_distance: self.min_distance,
            final_state: self.state,
            final_evader: self.evader,
        }
    }

    /// The time of the next control sample, s.
    pub fn time(&self) -> f64 {
        self.periods_done as f64 * self.settings.control_period
    }

    /// The pursuer's state now.
    pub fn state(&self) -> &V::State {
        &self.state
    }

    /// The evader's position now.
    pub fn evader(&self) -> Point {
        self.evader
    }

    /// What the pursuer's sensors give now (with the period of the coming hold).
    pub fn measurement(&self) -> Measurement {
        let mut m = self.vehicle.measure(self.time(), &self.state);
        m.period = self.settings.control_period;
        m
    }

    /// The distance `|PE|` now, m.
    pub fn distance(&self) -> f64 {
        self.dist
    }

    /// The vehicle.
    pub fn vehicle(&self) -> &V {
        &self.vehicle
    }

    /// The players.
    pub fn players(&self) -> &P {
        &self.players
    }

    /// The players, to change them between steps.
    pub fn players_mut(&mut self) -> &mut P {
        &mut self.players
    }

    /// The settings.
    pub fn settings(&self) -> &SimulationSettings {
        &self.settings
    }

    /// How the run ended, once it has; `None` while it goes on.
    pub fn outcome(&self) -> Option<&RunResult<V::State>> {
        self.result.as_ref()
    }

    /// The row of the last control sample (with the body's record), if a step was taken.
    pub fn last_sample(&self) -> Option<Sample<V::Record>> {
        self.last.as_ref().map(|l| Sample { body: self.vehicle.record(&l.state, &l.input), ..l.row })
    }

    /// One control period with both players deciding; returns the result once the run has ended
    /// (capture inside the period, divergence, or the time limit). After the end, a step does
    /// nothing and returns the same result.
    pub fn step(&mut self, recorder: &mut dyn Recorder<V::Record>) -> Option<&RunResult<V::State>> {
        self.step_with(Control { pursuer: None, evader_heading: None }, recorder)
    }

    /// One control period with the pursuer's input and/or the evader's heading given from
    /// outside (`None`: the simulation's player decides).
    pub fn step_with(
        &mut self,
        control: Control<V::Input>,
        recorder: &mut dyn Recorder<V::Record>,
    ) -> Option<&RunResult<V::State>> {
        if self.result.is_some() {
            return self.result.as_ref();
        }
        if self.periods_done >= self.periods {
            let end = self.periods as f64 * self.settings.control_period;
            self.result = Some(self.finish(Outcome::TimeLimit, end));
            return self.result.as_ref();
        }
        let settings = self.settings;
        let (l, dt) = (settings.capture_radius, settings.control_period);
        let t = self.time();
        let exponential = settings.integrator == Integrator::Etdrk4;
        let (mut m, lambda) = self.vehicle.measure_with_bound(t, &self.state, exponential);
        m.period = settings.control_period;
        let pose = m.pose;
        let evader = self.evader;
        let action = match control.pursuer {
            Some(input) => Action::input(input),
            None => self.players.pursue(&m, evader),
        };
        let input = self.vehicle.actuate(action.input);
        let (hs, hc) = match control.evader_heading {
            Some(h) => h.sin_cos(),
            None => self.players.evade_sin_cos(t, evader, &pose),
        };
        let row = Sample {
            t,
            px: pose.position.x,
            py: pose.position.y,
            phi: pose.heading,
            ex: evader.x,
            ey: evader.y,
            segment: action.segment,
            diagnostics: action.diagnostics,
            body: V::Record::default(),
        };
        let sampled = self.state;
        let vehicle = &self.vehicle;
        let budget = if exponential { EXPONENTIAL_ACCURACY_BUDGET } else { STABILITY_BUDGET };
        let stiff_substeps = (dt * lambda / budget).ceil();
        let n = if stiff_substeps.is_finite() {
            self.base_substeps.max(stiff_substeps as u64).min(MAX_SUBSTEPS_PER_PERIOD)
        } else {
            self.base_substeps
        };
        let h = dt / n as f64;
        // The body's record at the sample; an exponential step's first stage evaluates the same
        // contact, so the first substep is taken here with it (the same bits either way).
        let mut first_substep = None;
        if recorder.needs_body_record() {
            let body = match exponential.then(|| vehicle.exponential_step_recorded(&sampled, &input, h, &m)).flatten() {
                Some((next, body)) => {
                    first_substep = Some(next);
                    body
                }
                None => vehicle.record(&sampled, &input),
            };
            recorder.record(&Sample { body, ..row });
        } else {
            recorder.record(&row);
        }
        self.last = Some(LastSample { row, state: sampled, input });

        let mut rhs = |_t: f64, y: &V::State| vehicle.derivative(y, &input);
        let mut state = sampled;
        let mut dist = self.dist;
        for j in 0..n {
            let tj = t + j as f64 * h;
            state = match first_substep.take() {
                Some(next) => next,
                None => match exponential
                    .then(|| {
                        if j == 0 {
                            vehicle.exponential_step_measured(&state, &input, h, &m)
                        } else {
                            vehicle.exponential_step(&state, &input, h)
                        }
                    })
                    .flatten()
                {
                    Some(next) => next,
                    None => RK4.step(&mut rhs, tj, &state, h),
                },
            };
            // Evader: simple motion, exact over the substep from its position at the period start.
            let travelled = settings.evader_speed * (j + 1) as f64 * h;
            let e_new = Point::new(evader.x + travelled * hc, evader.y + travelled * hs);
            // A non-finite evader (a heading that is not a number) ends the run as one too.
            if !(state.is_finite() && e_new.x.is_finite() && e_new.y.is_finite()) {
                self.state = state;
                self.evader = e_new;
                self.dist = dist;
                self.result = Some(self.finish(Outcome::Diverged(tj + h), tj + h));
                return self.result.as_ref();
            }
            let p = vehicle.pose(&state).position;
            let d_new = ((p.x - e_new.x).powi(2) + (p.y - e_new.y).powi(2)).sqrt();
            if !d_new.is_finite() {
                // Finite positions too far apart to measure (≈ 10¹⁵⁴ m): as good as diverged.
                self.state = state;
                self.evader = e_new;
                self.result = Some(self.finish(Outcome::Diverged(tj + h), tj + h));
                return self.result.as_ref();
            }
            self.min_distance = self.min_distance.min(d_new);
            if d_new <= l {
                let frac = ((dist - l) / (dist - d_new)).clamp(0.0, 1.0);
                let tc = tj + frac * h;
                if tc <= settings.time_limit {
                    self.state = state;
                    self.evader = e_new;
                    self.dist = d_new;
                    self.result = Some(self.finish(Outcome::Captured(tc), tj + h));
                    return self.result.as_ref();
                }
            }
            dist = d_new;
            if j + 1 == n {
                self.evader = e_new;
            }
        }
        self.state = state;
        self.dist = dist;
        self.periods_done += 1;
        None
    }

    /// Steps until the run ends.
    pub fn run(&mut self, recorder: &mut dyn Recorder<V::Record>) -> RunResult<V::State> {
        loop {
            if let Some(r) = self.step(recorder) {
                return *r;
            }
        }
    }
}

/// Runs the pursuit from `state` and `evader` until capture or the time limit, with a pursuer
/// and an evader policy that decide independently.
pub fn simulate<V: Vehicle>(
    vehicle: &V,
    pursuer: &mut dyn Pursuer<V::Input>,
    evader_policy: &mut dyn EvaderPolicy,
    settings: &SimulationSettings,
    state: V::State,
    evader: Point,
    recorder: &mut dyn Recorder<V::Record>,
) -> RunResult<V::State> {
    let players = Pair { pursuer, evader: evader_policy };
    Simulation::new(vehicle, players, *settings, state, evader).run(recorder)
}
