//! The kinematic pursuer of the classical game (Section II): a unicycle at constant speed `w1`
//! steering by its curvature `κ`, `|κ| ≤ 1/R`. State `(x, y, φ)`; `ẋ = w1 cos φ`,
//! `ẏ = w1 sin φ`, `φ̇ = w1 κ`. Positive curvature turns left (see [`crate::frame`]).

use super::interface::{Measurement, Vehicle};
use crate::frame::{Point, Pose};
use serde::Serialize;

/// What the unicycle records at a control sample.
#[derive(Debug, Clone, Copy, PartialEq, Default, Serialize)]
pub struct UnicycleRecord {
    /// Velocity, world x, m/s.
    pub vx: f64,
    /// Velocity, world y, m/s.
    pub vy: f64,
    /// Yaw rate, rad/s.
    pub phidot: f64,
    /// Speed, m/s.
    pub v: f64,
    /// Lateral slip velocity (0: no slip), m/s.
    pub eta_dot: f64,
    /// The curvature applied, 1/m.
    pub curvature: f64,
}

/// A constant-speed unicycle with bounded curvature.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Unicycle {
    /// Speed `w1`, m/s.
    pub speed: f64,
    /// Minimum turning radius `R`, m.
    pub min_radius: f64,
}

impl Vehicle for Unicycle {
    type State = [f64; 3];
    /// Curvature, 1/m (clamped to `±1/R` by [`Vehicle::actuate`]).
    type Input = f64;

    #[inline]
    fn derivative(&self, s: &[f64; 3], kappa: &f64) -> [f64; 3] {
        let (sin, cos) = s[2].sin_cos();
        [self.speed * cos, self.speed * sin, self.speed * kappa]
    }

    fn pose(&self, s: &[f64; 3]) -> Pose {
        Pose { position: Point::new(s[0], s[1]), heading: s[2] }
    }

    fn measure(&self, t: f64, s: &[f64; 3]) -> Measurement {
        Measurement {
            t,
            pose: self.pose(s),
            forward_speed: self.speed,
            lateral_speed: 0.0,
            yaw_rate: 0.0,
            wheel_spin: None,
            period: 0.0,
            heading_sin_cos: None,
        }
    }

    fn actuate(&self, kappa: f64) -> f64 {
        let k = 1.0 / self.min_radius;
        if kappa.is_nan() { 0.0 } else { kappa.clamp(-k, k) }
    }

    type Record = UnicycleRecord;

    fn record(&self, s: &[f64; 3], kappa: &f64) -> UnicycleRecord {
        let (sin, cos) = s[2].sin_cos();
        UnicycleRecord {
            vx: self.speed * cos,
            vy: self.speed * sin,
            phidot: self.speed * kappa,
            v: self.speed,
            eta_dot: 0.0,
            curvature: *kappa,
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::evader::{FixedHeading, Flee};
    use crate::sim::{Action, Pursuer, SimulationSettings, simulate};

    struct Straight;
    impl Pursuer<f64> for Straight {
        fn act(&mut self, _m: &Measurement, _e: Point) -> Action<f64> {
            Action::input(0.0)
        }
    }

    fn settings(evader_speed: f64) -> SimulationSettings {
        SimulationSettings {
            control_period: 1e-3,
            plant_step: 1e-3,
            capture_radius: 0.5,
            time_limit: 20.0,
            evader_speed,
            integrator: Default::default(),
        }
    }

    #[test]
    fn capture_time_is_located_inside_the_step() {
        let u = Unicycle { speed: 2.0, min_radius: 2.0 };
        // Evader 7.3217 m straight ahead: capture at (7.3217 − 0.5)/2 = 3.41085 s, not on the 1 ms grid.
        let r = simulate(
            &u,
            &mut Straight,
            &mut FixedHeading(0.0),
            &settings(0.0),
            [0.0, 0.0, 0.0],
            Point::new(7.3217, 0.0),
            &mut (),
        );
        let t = r.capture_time().unwrap();
        assert!((t - 3.41085).abs() < 1e-9, "{t}");
        // Fleeing straight ahead at 0.5 m/s: (x − l)/(w1 − w2).
        let r =
            simulate(&u, &mut Straight, &mut Flee, &settings(0.5), [0.0, 0.0, 0.0], Point::new(7.3217, 0.0), &mut ());
        let t = r.capture_time().unwrap();
        assert!((t - 6.8217 / 1.5).abs() < 1e-9, "{t}");
    }

    #[test]
    fn full_curvature_traces_a_circle_of_radius_r() {
        let u = Unicycle { speed: 2.0, min_radius: 2.0 };
        struct Left;
        impl Pursuer<f64> for Left {
            fn act(&mut self, _m: &Measurement, _e: Point) -> Action<f64> {
                Action::input(10.0)
            }
        }
        let mut rows = Vec::new();
        let mut s = settings(0.0);
        s.time_limit = 2.0 * std::f64::consts::PI;
        simulate(&u, &mut Left, &mut FixedHeading(0.0), &s, [0.0, 0.0, 0.0], Point::new(100.0, 100.0), &mut rows);
        for r in &rows {
            // Centre of the left circle is (0, R).
            assert!((r.px.hypot(r.py - 2.0) - 2.0).abs() < 1e-9);
        }
    }
}
