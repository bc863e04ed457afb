//! The Stage 1 pursuer (Section II): the classical game's kinematic pursuer, steering by the
//! curvature `u/R` of the game's optimal play.

use crate::frame::Point;
use crate::guidance::{Advice, Guidance, GuidedPursuer, impl_pursuer_by_guidance};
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
