//! The Stage 1 pursuer (Section II): the classical game's kinematic pursuer, steering by the
//! curvature `u/R` of the game's optimal play.

use crate::frame::{Point, Pose};
use crate::guidance::{Advice, Guidance, GuidedPursuer, OptimalPlay, impl_pursuer_by_guidance};
use crate::sim::{Action, Measurement, Pursuer};

/// The kinematic pursuer of Stage 1: curvature `u/R` from the game's optimal play.
#[derive(Debug, Clone)]
pub struct ClassicalPursuer(pub Guidance);

impl GuidedPursuer<f64> for ClassicalPursuer {
    fn guidance(&self) -> &Guidance {
        &self.0
    }

    fn act_advised(&mut self, _m: &Measurement, _evader: Point, a: &Advice) -> Action<f64> {
        Action {
            input: a.play.turn / self.0.game().turn_radius,
            segment: Some(a.segment),
            diagnostics: Default::default(),
        }
    }
}

impl_pursuer_by_guidance!(ClassicalPursuer, f64);

/// One closed-loop play of the classical game from reduced state `z0`: the kinematic pursuer
/// and the evader both with the optimal strategies, sampled every `control_period`.
#[derive(Debug, Clone, PartialEq)]
pub struct PlayOut {
    /// Times of the samples, s.
    pub t: Vec<f64>,
    /// Reduced states at the samples, m.
    pub reduced: Vec<[f64; 2]>,
    /// Capture time, s, if captured within the time limit.
    pub capture_time: Option<f64>,
}

/// Plays the game out from reduced state `z0` (pursuer at the origin heading +x).
pub fn play_out(guidance: &Guidance, z0: [f64; 2], control_period: f64, time_limit: f64) -> PlayOut {
    use crate::sim::{Simulation, SimulationSettings, Unicycle};
    let g = *guidance.game();
    let body = Unicycle { speed: g.pursuer_speed, min_radius: g.turn_radius };
    let settings = SimulationSettings {
        control_period,
        plant_step: control_period,
        capture_radius: g.capture_radius,
        time_limit,
        evader_speed: g.evader_speed,
        integrator: Default::default(),
    };
    let mut rows = Vec::new();
    let players = OptimalPlay::new(ClassicalPursuer(guidance.clone()));
    let r = Simulation::new(body, players, settings, [0.0, 0.0, 0.0], Point::new(z0[0], z0[1])).run(&mut rows);
    let reduced = rows
        .iter()
        .map(|s| {
            let pose = Pose { position: Point::new(s.px, s.py), heading: s.phi };
            crate::game::reduced(&pose, Point::new(s.ex, s.ey))
        })
        .collect();
    PlayOut { t: rows.iter().map(|s| s.t).collect(), reduced, capture_time: r.capture_time() }
}
