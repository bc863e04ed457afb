//! A pursuer written outside the library: pure pursuit on the slip plant, against the classical
//! game's optimal evader, through the public API only.
//!
//! The law turns the robot's heading toward the evader (the line of sight), slowing down to turn
//! (the traction bounds the yaw rate by `a_max/v`): the yaw rate wanted is proportional to the
//! heading error, the torque difference `τ1 − τ2`
//! (wheel 1 is the right wheel: a positive difference turns left) tracks it, and the common
//! torque holds the speed. Like every controller of the library it sees a [`Measurement`] and
//! the evader's position, never the plant's true forces.
//!
//! It captures at 2.84 s from the paper's start on μ = 0.3, well before Stage 3's 7.58 s. That
//! says more about the evader than about the law: the classical game's evader plays against a
//! pursuer that never turns tighter than R = 2 m, and this one slows down to turn tighter. A
//! capture time against one evader is not a worst case.
//!
//! `cargo run --release -p chauffeur --example pure_pursuit` (a few seconds: most of it solves
//! the classical game the evader plays). `cargo test` runs it too.

use chauffeur::frame::Point;
use chauffeur::game::strategy::StrategySettings;
use chauffeur::guidance::{Guidance, OptimalEvasion};
use chauffeur::plan::{settings, slip_plant, solve_game};
use chauffeur::robot::Torques;
use chauffeur::scenario::preset;
use chauffeur::sim::{Action, Ending, Measurement, Pair, Pursuer, RunResult, Sample, Simulation, SlipRecord};

/// Pure pursuit with a speed hold, in torques.
struct PurePursuit {
    /// Top speed, m/s.
    speed: f64,
    /// Yaw rate wanted per radian of heading error, s⁻¹.
    heading_gain: f64,
    /// The lateral acceleration the traction allows, `a_max`, m/s² (the yaw rate asked is at
    /// most `a_max/v`).
    traction_accel: f64,
    /// Torque difference per rad/s of yaw-rate error, N·m·s.
    yaw_gain: f64,
    /// Common torque per m/s of speed error, N·s.
    speed_gain: f64,
    /// The actuators' bound, N·m.
    torque_limit: f64,
}

impl Pursuer<Torques> for PurePursuit {
    fn act(&mut self, m: &Measurement, evader: Point) -> Action<Torques> {
        let p = m.pose.position;
        let line_of_sight = (evader.y - p.y).atan2(evader.x - p.x);
        // The heading error wrapped into (−π, π].
        let e = (line_of_sight - m.pose.heading + std::f64::consts::PI).rem_euclid(std::f64::consts::TAU)
            - std::f64::consts::PI;
        // Slow down to turn: the traction bounds the yaw rate by a_max/v, so a large heading error
        // is turned out of at a lower speed (down to a quarter of the top speed).
        let speed = self.speed * (0.25 + 0.75 * e.cos().max(0.0));
        let max_yaw_rate = self.traction_accel / m.forward_speed.abs().max(0.1);
        let yaw_wanted = (self.heading_gain * e).clamp(-max_yaw_rate, max_yaw_rate);
        let lim = self.torque_limit;
        // The difference first (it steers), the common part in what is left.
        let diff = (self.yaw_gain * (yaw_wanted - m.yaw_rate)).clamp(-2.0 * lim, 2.0 * lim);
        let room = lim - 0.5 * diff.abs();
        let common = (self.speed_gain * (speed - m.forward_speed)).clamp(-room, room);
        Action {
            input: Torques { tau1: common + 0.5 * diff, tau2: common - 0.5 * diff },
            segment: None,
            diagnostics: Default::default(),
        }
    }
}

/// Runs pure pursuit from the Stage 3 preset's start on μ = 0.3 against the classical game's
/// optimal evader (the evader of the paper's runs).
fn chase() -> (RunResult<[f64; 8]>, Vec<Sample<SlipRecord>>, f64, f64) {
    let s = preset("near-optimal").expect("a preset");
    let value = solve_game(&s).expect("the preset's game is valid");
    let evader = OptimalEvasion(Guidance::new(value, StrategySettings::default()));
    let (plant, x0) = slip_plant(&s);
    let model = plant.model();
    let pursuer = PurePursuit {
        speed: s.game.pursuer_speed,
        heading_gain: 4.0,
        traction_accel: model.lateral_peak() / model.params.mass,
        yaw_gain: 0.5,
        speed_gain: 2.0,
        torque_limit: s.pursuer.torque_limit,
    };
    let start = Point::new(s.start.evader[0], s.start.evader[1]);
    let mut rows = Vec::new();
    let r = Simulation::new(plant, Pair { pursuer, evader }, settings(&s), x0.to_array(), start).run(&mut rows);
    (r, rows, s.game.capture_radius, s.evader.speed)
}

fn main() {
    let (r, ..) = chase();
    match r.outcome.ending() {
        Ending::Captured => println!("pure pursuit captures the optimal evader at {:.4} s", r.capture_time().unwrap()),
        e => println!("pure pursuit does not capture: {e:?}, final distance {:.3} m", r.final_distance),
    }
}

#[cfg(test)]
mod tests {
    #[test]
    fn pure_pursuit_captures_on_the_slip_plant_and_no_sooner_than_the_evader_allows() {
        let (r, rows, l, evader_speed) = super::chase();
        let t = r.capture_time().expect("pure pursuit captures within the preset's time limit");
        assert!(r.final_state.iter().all(|x| x.is_finite()));
        // The capture is located inside the last substep: the distance there is at most l, and
        // no more than one control period's closing below it.
        let first = &rows[0];
        let fastest = rows.iter().map(|s| s.body.vx.hypot(s.body.vy)).fold(0.0, f64::max);
        let closing = fastest + evader_speed;
        assert!(r.final_distance <= l && r.final_distance > l - closing * 1e-3, "{}", r.final_distance);
        // The distance closes no faster than the two speeds together: no capture before the gap
        // over the fastest closing.
        let d0 = (first.ex - first.px).hypot(first.ey - first.py);
        assert!(t >= (d0 - l) / closing, "{t} s from {d0} m closing at most at {closing} m/s");
    }
}
