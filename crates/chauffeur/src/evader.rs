//! Evader policies: simple motion at constant speed `w2`, heading chosen freely each sample.
//!
//! The game's optimal evasion is [`crate::guidance::OptimalEvasion`]; here are the
//! elementary policies used to exercise the plant.

use crate::frame::{Point, Pose};
use crate::sim::EvaderPolicy;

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
        let dx = evader.x - pursuer.position.x;
        let dy = evader.y - pursuer.position.y;
        if dx == 0.0 && dy == 0.0 { pursuer.heading } else { dy.atan2(dx) }
    }
}
