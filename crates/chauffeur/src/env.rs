//! The reinforcement-learning environment's step: what the slipping pursuer observes, how it is
//! rewarded and when an episode ends, defined once for the single environment (Python's
//! `SlipPursuit-v0`) and for the batched one ([`Envs`], Python's `SlipPursuitVector`), so that
//! the two agree bit for bit.
//!
//! * **Action**: the two wheel torques over their bound, `a = [τ1/τmax, τ2/τmax]`, clipped to
//!   `[−1, 1]²` (a non-finite action is refused: it would act as a torque nobody chose).
//! * **One step**: `action_repeat` control periods of the scenario's slip plant with the torques
//!   `a·τmax` and the scenario's evader; a run within half a control period of its time limit
//!   takes the engine's last, motionless period, so that the step that reaches the limit ends
//!   the episode.
//! * **Observation** ([`OBSERVATION_LEN`] numbers): the pursuer's measurement
//!   `[t, x, y, φ, forward speed, lateral speed, yaw rate, θ̇1, θ̇2]` and the evader in the
//!   pursuer's body frame (ahead, to the left), `[c·dx + s·dy, −s·dx + c·dy]` with
//!   `(c, s) = (cos φ, sin φ)`.
//! * **Reward**: minus the simulated time the step took (to the capture within it, or to the
//!   run's end), plus `capture_bonus` at capture: an episode's return is `capture_bonus − T`.
//! * **Ends**: terminated at capture or divergence, truncated at the time limit.

use crate::game::solver::ValueFunction;
use crate::plan::{ExternalControl, ScenarioSimulation};
use crate::robot::Torques;
use crate::run::build_simulation;
use crate::scenario::{Scenario, ScenarioError};
use crate::sim::{Ending, RunSummary};
use rayon::prelude::*;
use std::sync::Arc;

/// The length of the pursuer's observation.
pub const OBSERVATION_LEN: usize = 11;

/// The environment's own settings (the rest is the scenario's).
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct EnvOptions {
    /// The reward at capture.
    pub capture_bonus: f64,
    /// Control periods per step (at least 1).
    pub action_repeat: usize,
}

impl Default for EnvOptions {
    fn default() -> Self {
        Self { capture_bonus: 10.0, action_repeat: 1 }
    }
}

/// What one step gives the agent.
#[derive(Debug, Clone, PartialEq)]
pub struct EnvStep {
    /// The observation after the step.
    pub observation: [f64; OBSERVATION_LEN],
    /// The step's reward.
    pub reward: f64,
    /// Ended by capture or divergence.
    pub terminated: bool,
    /// Ended by the time limit.
    pub truncated: bool,
    /// The distance between the players after the step, m.
    pub distance: f64,
    /// The run's summary once the episode has ended.
    pub summary: Option<RunSummary>,
}

/// An action the environment refuses: not finite, or a simulation that is not the slip model's.
#[derive(Debug, Clone, PartialEq, thiserror::Error)]
pub enum EnvError {
    /// A NaN or infinite action component.
    #[error("action[{index}] must be finite, got {value}")]
    NotFinite {
        /// Which component.
        index: usize,
        /// Its value.
        value: f64,
    },
    /// A NaN or infinite component of one environment's action in a batch.
    #[error("actions[{env}][{index}] must be finite, got {value}")]
    NotFiniteIn {
        /// Which environment.
        env: usize,
        /// Which component.
        index: usize,
        /// Its value.
        value: f64,
    },
    /// A NaN or infinite heading of the evader.
    #[error("the evader's heading must be finite, got {0}")]
    HeadingNotFinite(f64),
    /// The environments drive the slip-model pursuer.
    #[error("the environments drive the slip-model pursuer: use a scenario with a slip pursuer")]
    Kinematic,
}

/// The pursuer's observation of a simulation now.
pub fn observe(sim: &ScenarioSimulation) -> [f64; OBSERVATION_LEN] {
    let m = sim.measurement();
    let e = sim.evader();
    let w = m.wheel_spin.unwrap_or([0.0, 0.0]);
    let (x, y, phi) = (m.pose.position.x, m.pose.position.y, m.pose.heading);
    let (dx, dy) = (e.x - x, e.y - y);
    let (c, s) = (phi.cos(), phi.sin());
    [m.t, x, y, phi, m.forward_speed, m.lateral_speed, m.yaw_rate, w[0], w[1], c * dx + s * dy, -s * dx + c * dy]
}

/// One environment step of `sim` (a run of `scenario`) with the pursuer's `action` and, for the
/// two-player game, the evader's heading (rad, world frame); what is `None` is the scenario's
/// own player's.
pub fn step(
    sim: &mut ScenarioSimulation,
    scenario: &Scenario,
    action: Option<[f64; 2]>,
    evader_heading: Option<f64>,
    options: &EnvOptions,
) -> Result<EnvStep, EnvError> {
    if sim.is_kinematic() {
        return Err(EnvError::Kinematic);
    }
    for (index, value) in action.unwrap_or_default().into_iter().enumerate() {
        if !value.is_finite() {
            return Err(EnvError::NotFinite { index, value });
        }
    }
    if let Some(h) = evader_heading.filter(|h| !h.is_finite()) {
        return Err(EnvError::HeadingNotFinite(h));
    }
    let limit = scenario.pursuer.torque_limit;
    let torques = action.map(|a| Torques { tau1: a[0].clamp(-1.0, 1.0) * limit, tau2: a[1].clamp(-1.0, 1.0) * limit });
    let t0 = sim.time();
    let external = ExternalControl { torques, evader_heading, turn: None };
    let kinematic = "a slip simulation takes torques";
    for _ in 0..options.action_repeat.max(1) {
        if sim.step(external, &mut ()).expect(kinematic) {
            break;
        }
    }
    if sim.summary().is_none() && sim.time() + 0.5 * scenario.numerics.control_period >= scenario.game.time_limit {
        // The last period is done: this step ends the run at the time limit (no motion).
        sim.step(ExternalControl::default(), &mut ()).expect(kinematic);
    }
    let summary = sim.summary();
    let (elapsed, terminated, truncated, captured) = match &summary {
        Some(s) => match s.outcome {
            Ending::Captured => (s.capture_time.unwrap_or(s.end_time) - t0, true, false, true),
            Ending::Diverged => (s.end_time - t0, true, false, false),
            Ending::TimeLimit => (s.end_time - t0, false, true, false),
        },
        None => (sim.time() - t0, false, false, false),
    };
    let reward = -elapsed + if captured { options.capture_bonus } else { 0.0 };
    Ok(EnvStep { observation: observe(sim), reward, terminated, truncated, distance: sim.distance(), summary })
}

/// A batch of environments of one scenario, stepped together across threads: each its own run
/// (its own evader start), all sharing the scenario's classical game.
pub struct Envs {
    scenario: Scenario,
    game: Option<Arc<ValueFunction>>,
    options: EnvOptions,
    sims: Vec<ScenarioSimulation>,
}

impl Envs {
    /// `count` environments of `scenario`, each at the scenario's start (`game`: its classical
    /// game, solved here if it needs one and none is given).
    pub fn new(
        scenario: &Scenario,
        game: Option<Arc<ValueFunction>>,
        count: usize,
        options: EnvOptions,
    ) -> Result<Self, ScenarioError> {
        scenario.validate()?;
        let game = match game {
            Some(g) => Some(g),
            None if scenario.needs_game() => Some(crate::plan::solve_game(scenario)?),
            None => None,
        };
        let sims = (0..count).map(|_| build_simulation(scenario, game.clone())).collect::<Result<Vec<_>, _>>()?;
        if sims.first().is_some_and(ScenarioSimulation::is_kinematic) {
            return Err(ScenarioError {
                key: "pursuer.kind".into(),
                value: format!("{:?}", scenario.pursuer.kind),
                allowed: "a slip-model pursuer (the environments drive the wheel torques)".into(),
            });
        }
        Ok(Self { scenario: scenario.clone(), game, options, sims })
    }

    /// The number of environments.
    pub fn len(&self) -> usize {
        self.sims.len()
    }

    /// Whether there are none.
    pub fn is_empty(&self) -> bool {
        self.sims.is_empty()
    }

    /// The scenario every environment runs.
    pub fn scenario(&self) -> &Scenario {
        &self.scenario
    }

    /// Starts environment `index` afresh, its evader at `evader` (world frame, m) or at the
    /// scenario's start; returns its first observation and the players' distance (m).
    pub fn reset(
        &mut self,
        index: usize,
        evader: Option<[f64; 2]>,
    ) -> Result<([f64; OBSERVATION_LEN], f64), ScenarioError> {
        let mut s = self.scenario.clone();
        if let Some(e) = evader {
            s.start.evader = e;
        }
        let sim = build_simulation(&s, self.game.clone())?;
        let out = (observe(&sim), sim.distance());
        self.sims[index] = sim;
        Ok(out)
    }

    /// One step of every environment whose `active` entry is true, with its row of `actions`,
    /// in parallel; the inactive ones' entries of `out` are left as they are. Every action is
    /// checked before any environment moves.
    pub fn step(&mut self, actions: &[[f64; 2]], active: &[bool], out: &mut [Option<EnvStep>]) -> Result<(), EnvError> {
        for (env, (a, on)) in actions.iter().zip(active).enumerate() {
            if *on {
                for (index, value) in a.iter().enumerate() {
                    if !value.is_finite() {
                        return Err(EnvError::NotFiniteIn { env, index, value: *value });
                    }
                }
            }
        }
        let (scenario, options) = (&self.scenario, &self.options);
        self.sims.par_iter_mut().zip(actions.par_iter()).zip(active.par_iter()).zip(out.par_iter_mut()).try_for_each(
            |(((sim, a), on), o)| {
                if *on {
                    *o = Some(step(sim, scenario, Some(*a), None, options)?);
                }
                Ok(())
            },
        )
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::scenario::preset;

    fn quick() -> Scenario {
        let mut s = preset("near-optimal").unwrap();
        s.solver.nodes = 101;
        s.numerics.integrator = crate::sim::Integrator::Etdrk4;
        s.numerics.plant_step = s.numerics.control_period;
        s.game.time_limit = 0.05;
        s
    }

    #[test]
    fn a_batch_steps_as_single_runs_do_and_ends_at_the_time_limit() {
        let s = quick();
        let mut envs = Envs::new(&s, None, 3, EnvOptions::default()).unwrap();
        let game = envs.game.clone();
        let starts = [[-1.0, 0.0], [2.0, 1.0], [0.5, -3.0]];
        for (i, e) in starts.iter().enumerate() {
            envs.reset(i, Some(*e)).unwrap();
        }
        let mut singles: Vec<ScenarioSimulation> = starts
            .iter()
            .map(|e| {
                let mut si = s.clone();
                si.start.evader = *e;
                build_simulation(&si, game.clone()).unwrap()
            })
            .collect();
        let mut out = vec![None; 3];
        let mut steps = 0;
        loop {
            let actions: Vec<[f64; 2]> = (0..3).map(|i| [0.3 * i as f64 - 0.2, 0.5 - 0.1 * steps as f64]).collect();
            envs.step(&actions, &[true; 3], &mut out).unwrap();
            steps += 1;
            for (i, single) in singles.iter_mut().enumerate() {
                let one = step(single, &s, Some(actions[i]), None, &EnvOptions::default()).unwrap();
                assert_eq!(out[i].as_ref(), Some(&one), "env {i} at step {steps}");
            }
            // Each step is one 1-ms period: the reward is −1 ms until the limit ends it.
            let o = out[0].as_ref().unwrap();
            if o.truncated {
                break;
            }
            assert!((o.reward + 1e-3).abs() < 1e-12, "{}", o.reward);
            assert!(steps < 100, "no end");
        }
        // 0.05 s of 1-ms periods.
        assert_eq!(steps, 50);
        assert!(out.iter().all(|o| o.as_ref().is_some_and(|o| o.truncated && !o.terminated)));
    }

    #[test]
    fn a_non_finite_action_is_refused_before_any_environment_moves() {
        let s = quick();
        let mut envs = Envs::new(&s, None, 2, EnvOptions::default()).unwrap();
        let mut out = vec![None; 2];
        let e = envs.step(&[[0.0, 0.0], [f64::NAN, 0.0]], &[true, true], &mut out).unwrap_err();
        assert!(matches!(e, EnvError::NotFiniteIn { env: 1, index: 0, value } if value.is_nan()), "{e}");
        assert_eq!(e.to_string(), "actions[1][0] must be finite, got NaN");
        assert!(out.iter().all(Option::is_none));
        assert_eq!(envs.sims[0].time(), 0.0);
    }
}
