//! Evader policies: simple motion at constant speed `w2`, heading chosen freely each sample.
//!
//! The game's optimal evasion is [`crate::guidance::OptimalEvasion`]; here are the
//! elementary policies used to exercise the plant.

use crate::frame::{Point, Pose};
use crate::sim::EvaderPolicy;
use serde::{Deserialize, Serialize};

/// Keeps a fixed heading, rad.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct FixedHeading(pub f64);

impl EvaderPolicy for FixedHeading {
    fn heading(&mut self, _t: f64, _evader: Point, _pursuer: &Pose) -> f64 {
        self.0
    }
}

/// Runs directly away from the pursuer's reference point (pure flight).
#[derive(Debug, Clone, Copy, PartialEq, Default)]
pub struct Flee;

impl EvaderPolicy for Flee {
    fn heading(&mut self, _t: f64, evader: Point, pursuer: &Pose) -> f64 {
        line_of_sight(evader, pursuer)
    }
}

/// The direction from the pursuer's reference point to the evader (the line of sight), rad; the
/// pursuer's heading where the two coincide.
pub fn line_of_sight(evader: Point, pursuer: &Pose) -> f64 {
    let dx = evader.x - pursuer.position.x;
    let dy = evader.y - pursuer.position.y;
    if dx == 0.0 && dy == 0.0 { pursuer.heading } else { dy.atan2(dx) }
}

/// An open-loop evader: its heading relative to the line of sight ([`line_of_sight`]) as a
/// piecewise-linear function of time, `headings[k]` at `t = k·step`, held after the last knot.
///
/// A relative heading of 0 runs straight away from the pursuer (as [`Flee`]); ±π/2 runs across
/// the line of sight (positive: counter-clockwise of it). The knots are not wrapped, so a schedule
/// turning through π interpolates through it. The evader still sees where the pursuer is (the
/// line of sight), so this is a feedback on the pursuer's position with an open-loop shape: what
/// [`crate::adversary`] optimises.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct HeadingSchedule {
    /// Time between knots, s (> 0).
    pub step: f64,
    /// Heading relative to the line of sight at each knot, rad (at least one).
    pub headings: Vec<f64>,
}

impl HeadingSchedule {
    /// The relative heading at time `t`, rad: linear between knots, the first before 0, the
    /// last after the end. An empty schedule flees (0).
    pub fn relative_heading(&self, t: f64) -> f64 {
        let h = &self.headings;
        let Some(&last) = h.last() else { return 0.0 };
        let u = t / self.step;
        if u.is_nan() || u <= 0.0 {
            return h[0];
        }
        let k = u.floor();
        if k >= (h.len() - 1) as f64 {
            return last;
        }
        let i = k as usize;
        let f = u - k;
        h[i] + f * (h[i + 1] - h[i])
    }

    /// The time the last knot is reached, s.
    pub fn duration(&self) -> f64 {
        self.step * self.headings.len().saturating_sub(1) as f64
    }
}

impl EvaderPolicy for HeadingSchedule {
    fn heading(&mut self, t: f64, evader: Point, pursuer: &Pose) -> f64 {
        line_of_sight(evader, pursuer) + self.relative_heading(t)
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn a_schedule_interpolates_its_knots_and_holds_the_last() {
        let s = HeadingSchedule { step: 0.5, headings: vec![0.0, 1.0, -1.0] };
        assert_eq!(s.relative_heading(-1.0), 0.0);
        assert_eq!(s.relative_heading(0.25), 0.5);
        assert_eq!(s.relative_heading(0.75), 0.0);
        assert_eq!(s.relative_heading(1.0), -1.0);
        assert_eq!(s.relative_heading(7.0), -1.0);
        assert_eq!(s.duration(), 1.0);
        assert_eq!(HeadingSchedule { step: 1.0, headings: vec![] }.relative_heading(3.0), 0.0);
    }

    #[test]
    fn a_zero_schedule_flees_and_a_quarter_turn_crosses_the_line_of_sight() {
        let pursuer = Pose { position: Point::new(1.0, 2.0), heading: 0.3 };
        let e = Point::new(-2.0, 5.0);
        let mut zero = HeadingSchedule { step: 1.0, headings: vec![0.0] };
        assert_eq!(zero.heading(0.4, e, &pursuer), Flee.heading(0.4, e, &pursuer));
        let mut left = HeadingSchedule { step: 1.0, headings: vec![std::f64::consts::FRAC_PI_2] };
        let (sin, cos) = left.heading(0.0, e, &pursuer).sin_cos();
        // Perpendicular to the line of sight (−3, 3), counter-clockwise of it.
        assert!((cos * -3.0 + sin * 3.0).abs() < 1e-12);
        assert!(-3.0 * sin - 3.0 * cos > 0.0);
    }
}
